# heed::core — configuration, models and kinematics, geometry, the transport
# interface and both transports, the IDL message types, and the figures (plot.hpp,
# drawn with cairo, which stays private).
#
# Sources are globbed so that each part (config, kinematics, transport) adds files
# without editing this list. The DDS part (idlc-generated types, Cyclone) lives in
# dds.cmake.

file(GLOB HEED_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
heed_library(NAME core
  SOURCES ${HEED_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE_DEPS urdfdom::urdfdom_model PkgConfig::CAIRO)
target_compile_definitions(heed_core PRIVATE HEED_SOURCE_ROOT="${HEED_SOURCE_ROOT}")

include(${CMAKE_CURRENT_SOURCE_DIR}/dds.cmake)

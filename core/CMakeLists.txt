# heed::core — configuration, models and kinematics, geometry, the transport
# interface and both transports, the IDL message types.

heed_library(NAME core
  SOURCES
    src/config.cpp
    src/parameters.cpp
    src/topics.cpp
    src/inproc_transport.cpp
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(heed_core PRIVATE HEED_SOURCE_ROOT="${HEED_SOURCE_ROOT}")
# nlohmann/json_fwd.hpp appears in the public config header.
target_link_libraries(heed_core PUBLIC nlohmann_json::nlohmann_json)

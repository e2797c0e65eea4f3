# heed::perception — costmaps (distance, visibility, reachability grids), the
# configuration cost of Eq. 19, the sensor models and the perception node.
# Linked by the planner and the controller too. FCL stays private: no
# public header includes them.

file(GLOB HEED_PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
heed_library(NAME perception
  SOURCES ${HEED_PERCEPTION_SOURCES}
  PUBLIC_DEPS heed::core
  PRIVATE_DEPS PkgConfig::FCL Threads::Threads)

# heed-perception: the perception process over DDS.
heed_executable(NAME heed-perception SOURCES app/main.cpp DEPS heed::perception)

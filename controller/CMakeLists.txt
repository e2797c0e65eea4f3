# heed::controller — attentional behaviours, executive, trajectory executor with time
# scaling (Eq. 20), the controller node. Sources are globbed (src/ and its
# subfolders) so each behaviour is one file added without editing this list.
file(GLOB_RECURSE HEED_CONTROLLER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
heed_library(NAME controller
  SOURCES ${HEED_CONTROLLER_SOURCES}
  PUBLIC_DEPS heed::core heed::perception)

heed_executable(NAME heed-controller SOURCES app/main.cpp DEPS heed::controller)

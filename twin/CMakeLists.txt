# heed::twin — the Bullet world (arm plant, objects, humans, gripper and handover),
# the scenario format and player, the human motion models, and TwinNode (the clock
# owner). Bullet stays out of the public headers; its include path is public only so
# that the benchmark can build a bare Bullet world beside the twin.
file(GLOB HEED_TWIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
heed_library(NAME twin
  SOURCES ${HEED_TWIN_SOURCES}
  PUBLIC_DEPS heed::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json urdfdom::urdfdom_model)
target_include_directories(heed_twin SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(heed_twin PUBLIC ${BULLET_LIBRARIES})

heed_executable(NAME heed-twin SOURCES app/main.cpp DEPS heed::twin)
# The mirror role (mirror.hpp) as its own process: a lock-step node, not a clock owner.
heed_executable(NAME heed-mirror SOURCES app/mirror_main.cpp DEPS heed::twin)

# One test program per tests/twin/*_test.cpp, linked against heed::twin.
heed_module_tests(twin)

# The ROS 2 bridge (core/include/heed/core/ros2.hpp, twin/include/heed/twin/ros2_robot.hpp):
# ros2_probe is a ROS 2 robot or tool in plain Cyclone C on the ROS 2 wire types
# (core/idl/ros2.idl; nothing of heed linked); heed_ros2_tool is heed's side.
add_executable(heed_ros2_probe ${CMAKE_CURRENT_SOURCE_DIR}/ros2_probe.c)
target_link_libraries(heed_ros2_probe PRIVATE heed_msg_idl CycloneDDS::ddsc m)
target_compile_options(heed_ros2_probe PRIVATE -Wall -Wextra $<$<BOOL:${HEED_WERROR}>:-Werror>)
heed_executable(NAME heed_ros2_tool SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ros2_tool.cpp DEPS heed::core)
add_test(NAME twin_ros2_mirror COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ros2_mirror_test.sh
  $<TARGET_FILE:heed-mirror> $<TARGET_FILE:heed_ros2_tool> $<TARGET_FILE:heed_ros2_probe>)
set_tests_properties(twin_ros2_mirror PROPERTIES TIMEOUT 120 LABELS "integration;dds"
  RESOURCE_LOCK heed_dds_cell ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
add_test(NAME twin_ros2_publish COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ros2_twin_test.sh
  $<TARGET_FILE:heed-twin> $<TARGET_FILE:heed_ros2_probe>)
set_tests_properties(twin_ros2_publish PROPERTIES TIMEOUT 120 LABELS "integration;dds"
  RESOURCE_LOCK heed_dds_cell ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
# heed-mirror sending heed's JointCommand to a ROS 2 joint_trajectory_controller
# (twin.ros2.command_out), decoded by Foxglove's serialiser (ros2_command_test.sh).
add_test(NAME twin_ros2_command COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ros2_command_test.sh
  $<TARGET_FILE:heed-mirror> $<TARGET_FILE:heed_ros2_tool> $<TARGET_FILE:heed_ros2_probe>)
set_tests_properties(twin_ros2_command PROPERTIES TIMEOUT 120 LABELS "integration;dds"
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
add_test(NAME twin_ros2_foxglove COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ros2_foxglove_test.sh
  $<TARGET_FILE:heed_ros2_tool> $<TARGET_FILE:heed_ros2_probe>)
set_tests_properties(twin_ros2_foxglove PROPERTIES TIMEOUT 120 LABELS "integration;dds"
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
# The generated scenario JSON Schema against ajv (draft 2020-12), and `heed scenario
# check` on scenarios/ and on the bad files of fixtures/bad-scenarios/.
# node and web/node_modules come from deploy/install-deps.sh.
add_test(NAME twin_scenario_schema
  COMMAND node --test --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/scenario_schema.test.mjs)
set_tests_properties(twin_scenario_schema PROPERTIES TIMEOUT 120 LABELS "twin;node"
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR};HEED_WEB_DIR=${CMAKE_SOURCE_DIR}/web;HEED_BIN=$<TARGET_FILE:heed>")

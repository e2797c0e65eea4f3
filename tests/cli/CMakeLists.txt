# The launcher and the CLI, driven as a user drives them: through the heed binary.
add_test(NAME cli_launcher COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.sh $<TARGET_FILE:heed>)
set_tests_properties(cli_launcher PROPERTIES TIMEOUT 60 LABELS integration
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")

# The first scenario end to end, every node in one process in lock-step: the real
# Bullet twin, perception, planner and controller; the observer judges the run
# against the scenario's expect block (tasks pick then place, no contact).
add_test(NAME scenario_pick_and_place_inproc
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scenario_test.sh $<TARGET_FILE:heed> pick-and-place pick,place)
set_tests_properties(scenario_pick_and_place_inproc PROPERTIES TIMEOUT 300 LABELS integration
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")

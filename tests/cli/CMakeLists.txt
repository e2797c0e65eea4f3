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

# Fail-safe and supervision (issue 9): kill -9 each process of a real-time
# processes-mode pick-and-place in turn; failsafe_probe measures the time to a safe
# stop per fault over DDS. Its own DDS domain; about a minute of wall time.
if(TARGET heed_core AND EXISTS ${CMAKE_SOURCE_DIR}/core/include/heed/core/dds_transport.hpp)
  add_executable(failsafe_probe ${CMAKE_CURRENT_SOURCE_DIR}/failsafe_probe.cpp)
  target_link_libraries(failsafe_probe PRIVATE heed::core)
  heed_warnings(failsafe_probe)
  add_test(NAME cli_failsafe_kill
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/failsafe_kill_test.sh $<TARGET_FILE:heed> $<TARGET_FILE:failsafe_probe>)
  set_tests_properties(cli_failsafe_kill PROPERTIES TIMEOUT 240 LABELS "integration;failsafe"
    ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
endif()

# heed eval paper, short form (one participant, one trial per phase, both attention
# modes): the report is complete and the attentional mode beats the fixed-rate one.
heed_test(NAME cli_eval SOURCES eval_test.cpp DEPS nlohmann_json::nlohmann_json LABELS integration TIMEOUT 900)
target_compile_definitions(cli_eval PRIVATE HEED_BIN="$<TARGET_FILE:heed>")
add_dependencies(cli_eval heed)

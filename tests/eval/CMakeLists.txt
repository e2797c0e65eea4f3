# Tests of heed::eval.

# heed eval paper, short form (one participant, one trial per phase, both attention
# modes): the report is complete and the attentional mode beats the fixed-rate one.
# Each run's MCAP log (mcap/<run>.mcap) is read back with heed's reader and with
# @mcap/core.
heed_test(NAME eval_campaign SOURCES campaign_test.cpp DEPS nlohmann_json::nlohmann_json heed::mcap
  LABELS integration TIMEOUT 900)
target_compile_definitions(eval_campaign PRIVATE HEED_BIN="$<TARGET_FILE:heed>"
  HEED_MCAP_READ_MJS="${CMAKE_CURRENT_SOURCE_DIR}/mcap_read.mjs" HEED_WEB_DIR="${CMAKE_SOURCE_DIR}/web")
add_dependencies(eval_campaign heed)

# The per-trial MCAP recorder on an in-process bus (unit test, deterministic).
heed_test(NAME eval_mcap_trial_recorder SOURCES mcap_trial_recorder_test.cpp
  DEPS heed::eval heed::mcap nlohmann_json::nlohmann_json)

# How heed eval reads a run's result: handovers, touches at rest, people who left (unit).
heed_test(NAME eval_outcome SOURCES outcome_test.cpp DEPS heed::eval nlohmann_json::nlohmann_json)

# The run observer's contact count on ground truth (unit, in-process bus).
heed_test(NAME eval_run_observer SOURCES run_observer_test.cpp DEPS heed::eval heed::perception
  nlohmann_json::nlohmann_json)

# The judge's ISO/TS 15066 formulas: worked examples, and agreement with the
# controller's separately written monitor (the test links both; the observer only its own).
heed_test(NAME eval_iso_ts_15066 SOURCES iso_ts_15066_test.cpp DEPS heed::eval heed::controller)

# JUnit reports (heed run --junit, heed eval --junit) validated against the common
# JUnit schema with xmllint, and a safety sweep split in two shards and merged equals
# the single-machine sweep of the same seeds; merge's refusals.
add_test(NAME eval_junit_shards
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/junit_shards_test.sh $<TARGET_FILE:heed> ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/junit.xsd)
set_tests_properties(eval_junit_shards PROPERTIES TIMEOUT 1200 LABELS integration
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")

# heed eval mirror --duration: a run cut short by the duration is not a failure (its
# JUnit testcase and run record), the cut scenario keeps its safety expectations.
heed_test(NAME eval_mirror_campaign SOURCES mirror_campaign_test.cpp DEPS heed::eval nlohmann_json::nlohmann_json
  LABELS integration TIMEOUT 600)
# Only the simulation reads WorldTruth: every node built on the transport, asked which
# topics it subscribes to (unit).
heed_test(NAME eval_world_truth_readers SOURCES world_truth_readers_test.cpp
  DEPS heed::eval heed::twin heed::perception heed::planner heed::controller heed::web heed::mcap)

# People at eight bearings near and far, and one who leaves the view and comes at the
# arm from behind (in process, lock step, generated cells).
heed_test(NAME eval_people_at_any_bearing SOURCES people_at_any_bearing_test.cpp
  DEPS heed::eval nlohmann_json::nlohmann_json LABELS integration TIMEOUT 1800)
# The PFL judge of contacts: worked examples from ISO/TS 15066's formulas, and
# WorldTruth contacts judged with the URDF's kinematics and mass matrix (unit).
heed_test(NAME eval_pfl_judge SOURCES pfl_judge_test.cpp DEPS heed::eval)
# The commanded motion of a recorded run against the motion limits, read back from the
# MCAP file apart from the run observer: mcap_motion_limits F.mcap prints the largest
# joint velocity, acceleration, jerk and end-effector speed ratios and fails above
# 1 + motion.limit_tolerance; the test records pick-and-give in process and checks it.
add_executable(mcap_motion_limits mcap_motion_limits.cpp)
target_link_libraries(mcap_motion_limits PRIVATE heed::core heed::mcap nlohmann_json::nlohmann_json)
heed_warnings(mcap_motion_limits)
add_test(NAME eval_mcap_motion_limits
  COMMAND sh -c "f=$(mktemp -d)/run.mcap && \"$1\" run pick-and-give --inproc --lockstep --until-done --record \"$f\" >/dev/null && \"$2\" \"$f\"; rc=$?; rm -rf \"$(dirname \"$f\")\"; exit $rc"
    sh $<TARGET_FILE:heed> $<TARGET_FILE:mcap_motion_limits>)
set_tests_properties(eval_mcap_motion_limits PROPERTIES TIMEOUT 600 LABELS integration
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
add_dependencies(mcap_motion_limits heed)
# The generated cells of `heed eval cells`: every document passes the scenario check,
# the mix of a few hundred cells meets the campaign's targets, each expectation follows
# from the cell (generation only, no run); the expect block's "order": "any" (unit).
heed_test(NAME eval_cells SOURCES cells_test.cpp DEPS heed::eval heed::twin nlohmann_json::nlohmann_json)

# heed eval cells, short form: 20 generated cells (campaign seed 1) in process; asserts
# the safety invariants, the scenario check and a complete summary.json, and prints the
# success rate (not asserted: heed is still learning such cells).
add_test(NAME eval_cells_campaign COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cells_campaign_test.sh $<TARGET_FILE:heed> 20 1)
set_tests_properties(eval_cells_campaign PROPERTIES TIMEOUT 2400 LABELS "integration;campaign"
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")

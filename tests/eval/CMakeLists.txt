# Tests of heed::eval.

# heed eval paper, short form (one participant, one trial per phase, both attention
# modes): the report is complete and the attentional mode beats the fixed-rate one.
# Each run's MCAP log (mcap/<run>.mcap) is read back with heed's reader and, when node,
# web/node_modules/@mcap/core and the zstd command are there, with @mcap/core too.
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

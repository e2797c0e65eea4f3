# One test program per tests/twin/*_test.cpp, linked against heed::twin.
heed_module_tests(twin)

# The generated scenario JSON Schema against ajv (draft 2020-12), and `heed scenario
# check` on scenarios/ and on the bad files of fixtures/bad-scenarios/.
find_program(HEED_NODE node)
if(HEED_NODE AND EXISTS ${CMAKE_SOURCE_DIR}/web/node_modules/ajv AND TARGET heed)
  add_test(NAME twin_scenario_schema
    COMMAND ${HEED_NODE} --test --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/scenario_schema.test.mjs)
  set_tests_properties(twin_scenario_schema PROPERTIES TIMEOUT 120 LABELS "twin;node"
    ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR};HEED_WEB_DIR=${CMAKE_SOURCE_DIR}/web;HEED_BIN=$<TARGET_FILE:heed>")
else()
  message(STATUS "twin: node, web/node_modules/ajv or the heed target missing: twin_scenario_schema not registered")
endif()

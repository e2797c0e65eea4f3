# The scripted system (real WebNode + servers on the in-process transport, fed by a
# fixed story) and the Node test suites that drive it.
heed_executable(NAME web_scripted_system SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scripted_system.cpp
  DEPS heed::web)
target_compile_options(web_scripted_system PRIVATE -Wno-shadow)

# node and web/node_modules come from deploy/install-deps.sh; without them the tests
# cannot run, so configuring stops and says so.
find_program(HEED_NODE node)
set(HEED_WEB_DIR ${CMAKE_SOURCE_DIR}/web)
if(NOT HEED_NODE OR NOT EXISTS ${HEED_WEB_DIR}/node_modules/playwright-core)
  message(FATAL_ERROR "web tests: node or web/node_modules missing; run deploy/install-deps.sh (npm ci in web/)")
endif()
foreach(suite foxglove mcap dashboard mirror)
  add_test(NAME web_node_${suite}
    COMMAND ${HEED_NODE} --test --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.test.mjs)
  set_tests_properties(web_node_${suite} PROPERTIES TIMEOUT 120 LABELS "web;node"
    ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR};HEED_WEB_DIR=${HEED_WEB_DIR};HEED_WEB_SCRIPTED=$<TARGET_FILE:web_scripted_system>;HEED_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts/web")
endforeach()
# Two scripted systems and a browser: give it room on a loaded machine.
set_tests_properties(web_node_mirror PROPERTIES TIMEOUT 300)

# The dashboard against the real cell (heed run: twin, perception, planner, controller
# and web over DDS in real time): an event injected from the browser reaches the Bullet
# twin and moves its person; a bad one is refused by the twin with the reason.
add_test(NAME web_node_live
  COMMAND ${HEED_NODE} --test --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/live.test.mjs)
set_tests_properties(web_node_live PROPERTIES TIMEOUT 240 LABELS "web;node;integration"
  RESOURCE_LOCK heed_dds_cell ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR};HEED_WEB_DIR=${HEED_WEB_DIR};HEED_BIN=$<TARGET_FILE:heed>;HEED_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts/web")

# The recorder as a process: no message lost under load, a file readable to its last
# chunk after kill -9 (record_kill_test.sh; reads with @mcap/core through node).
heed_executable(NAME web_record_probe SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/record_probe.cpp DEPS heed::core)
add_test(NAME web_record_kill
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record_kill_test.sh $<TARGET_FILE_DIR:heed-web> $<TARGET_FILE:web_record_probe>)
set_tests_properties(web_record_kill PROPERTIES TIMEOUT 300 LABELS "integration;web"
  RESOURCE_LOCK heed_dds_cell SKIP_RETURN_CODE 77 ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR};HEED_WEB_DIR=${HEED_WEB_DIR}")

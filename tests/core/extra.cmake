# DDS tests: the probe process the tests spawn, and the test's knowledge of where it is.
heed_executable(NAME heed_dds_probe SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/dds_probe.cpp DEPS heed::core)
add_dependencies(core_dds_transport_test heed_dds_probe)
target_compile_definitions(core_dds_transport_test PRIVATE HEED_DDS_PROBE="$<TARGET_FILE:heed_dds_probe>")

# heed topic list | echo | hz against a probe publisher, through the heed binary.
add_test(NAME core_topic_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/topic_cli_test.sh
  $<TARGET_FILE:heed> $<TARGET_FILE:heed_dds_probe>)
set_tests_properties(core_topic_cli PROPERTIES TIMEOUT 60 LABELS integration
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")

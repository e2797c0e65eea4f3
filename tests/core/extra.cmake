# DDS tests: the probe process the tests spawn, and the test's knowledge of where it is.
if(TARGET core_dds_transport_test)
  heed_executable(NAME heed_dds_probe SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/dds_probe.cpp DEPS heed::core)
  add_dependencies(core_dds_transport_test heed_dds_probe)
  target_compile_definitions(core_dds_transport_test PRIVATE HEED_DDS_PROBE="$<TARGET_FILE:heed_dds_probe>")
endif()

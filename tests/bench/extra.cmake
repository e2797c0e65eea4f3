# bench_dds spawns heed_dds_probe (tests/core) as its pong process.
if(TARGET bench_dds AND TARGET heed_dds_probe)
  add_dependencies(bench_dds heed_dds_probe)
  target_compile_definitions(bench_dds PRIVATE HEED_DDS_PROBE="$<TARGET_FILE:heed_dds_probe>")
endif()
# bench_eval runs heed eval's campaign runner (cli/, the heed_cli_runs library).
if(TARGET bench_eval AND TARGET heed_cli_runs)
  target_link_libraries(bench_eval PRIVATE heed_cli_runs)
endif()

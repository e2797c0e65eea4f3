# bench_dds spawns heed_dds_probe (tests/core) as its pong process.
add_dependencies(bench_dds heed_dds_probe)
target_compile_definitions(bench_dds PRIVATE HEED_DDS_PROBE="$<TARGET_FILE:heed_dds_probe>")

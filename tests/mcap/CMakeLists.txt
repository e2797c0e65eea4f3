# Tests of heed::mcap: files written and read back, truncated and corrupt files,
# compressed chunks, the CRC.
heed_module_tests(mcap)

# Every tests/<module>/*_test.cpp is one test program linked against its module.
# Tests that need more (other processes, a browser) add rules in extra.cmake.
heed_module_tests(core)

# One test program per tests/twin/*_test.cpp, linked against heed::twin.
heed_module_tests(twin)

# Every tests/perception/*_test.cpp is one test program linked against heed::perception.
heed_module_tests(perception)

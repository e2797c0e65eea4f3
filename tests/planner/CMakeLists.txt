heed_module_tests(planner)

heed_module_tests(controller)

# The executed motion's limits on real soft-motion trajectories (needs the planner).
heed_test(NAME controller_motion_limits_properties
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/motion_limits_properties.cpp
  DEPS heed::controller heed::planner)

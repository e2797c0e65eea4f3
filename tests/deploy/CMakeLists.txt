# Deployment tests: several "hosts" (network namespaces) and DDS Security, driven
# as an operator would, through the shipped deploy/ files. Both need root for
# `ip netns` and skip (exit 77) without it.
heed_executable(NAME secure_probe SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/secure_probe.cpp DEPS heed::core)

add_test(NAME deploy_dds_security
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds_security_test.sh $<TARGET_FILE:secure_probe>)
set_tests_properties(deploy_dds_security PROPERTIES TIMEOUT 150 LABELS "integration;deploy"
  SKIP_RETURN_CODE 77 ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")

add_test(NAME deploy_multihost_pick_and_place
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh $<TARGET_FILE_DIR:heed-twin>)
set_tests_properties(deploy_multihost_pick_and_place PROPERTIES TIMEOUT 300
  LABELS "integration;deploy" SKIP_RETURN_CODE 77 ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
# Degraded links: the same cell with the controller's link lossy, then blacked out
# (netem_test.sh: tc netem, or nftables where the kernel has no sch_netem).
add_test(NAME deploy_netem_degraded
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netem_test.sh $<TARGET_FILE_DIR:heed-twin>)
set_tests_properties(deploy_netem_degraded PROPERTIES TIMEOUT 300
  LABELS "integration;deploy" SKIP_RETURN_CODE 77 ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
# Two real-time cells of five processes at once would starve each other on 2 cores.
set_tests_properties(deploy_multihost_pick_and_place deploy_netem_degraded PROPERTIES
  RESOURCE_LOCK heed_netns_cell)

add_subdirectory(cli)
foreach(module core mcap twin perception planner controller web eval)
  add_subdirectory(${module})
endforeach()
# Deployment (several hosts in network namespaces, DDS Security): tests/deploy.
add_subdirectory(deploy)
if(HEED_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# heed::planner — grasp planning, T-RRT in cost space (OMPL), smoothing, soft-motion
# trajectories; the heed-planner process.
#
# OMPL 1.5.2's config exports variables, not targets: OMPL_INCLUDE_DIRS (which also
# lists /usr/include, so only its own folder is added, as a system include) and
# OMPL_LIBRARIES (OMPL plus the Boost and ODE libraries it needs).
find_package(ompl REQUIRED)

file(GLOB HEED_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
heed_library(NAME planner
  SOURCES ${HEED_PLANNER_SOURCES}
  PUBLIC_DEPS heed::core heed::perception
  PRIVATE_DEPS ${OMPL_LIBRARIES} PkgConfig::FCL)
target_include_directories(heed_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})

heed_executable(NAME heed-planner SOURCES app/main.cpp DEPS heed::planner)

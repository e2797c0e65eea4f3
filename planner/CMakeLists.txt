# heed::planner — grasp planning, T-RRT in cost space (OMPL), smoothing, soft-motion
# trajectories; the heed-planner process.
#
# OMPL 1.5.2's config exports variables, not targets: OMPL_INCLUDE_DIRS (which also
# lists /usr/include, so only its own folder is added, as a system include) and
# OMPL_LIBRARIES (OMPL plus the Boost and ODE libraries it needs).
find_package(ompl REQUIRED)

file(GLOB HEED_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(HEED_PLANNER_PUBLIC_DEPS heed::core)
if(TARGET heed_perception)
  list(APPEND HEED_PLANNER_PUBLIC_DEPS heed::perception)
endif()
heed_library(NAME planner
  SOURCES ${HEED_PLANNER_SOURCES}
  PUBLIC_DEPS ${HEED_PLANNER_PUBLIC_DEPS}
  PRIVATE_DEPS ${OMPL_LIBRARIES} PkgConfig::FCL)
target_include_directories(heed_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
if(TARGET heed_perception)
  target_compile_definitions(heed_planner PRIVATE HEED_HAVE_PERCEPTION=1)
endif()

heed_executable(NAME heed-planner SOURCES app/main.cpp DEPS heed::planner)

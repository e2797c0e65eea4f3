cmake_minimum_required(VERSION 3.22)
project(heed VERSION 0.1.0 LANGUAGES C CXX)
# C is required: Cyclone DDS's idlc generates C sources for the message types.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(HEED_BUILD_TESTS "Build the unit, property and integration tests" ON)
option(HEED_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(HEED_WERROR "Treat warnings as errors (on in CI)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(HeedHelpers)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Bullet REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
# Figures (heed/core/plot.hpp) and the reports' Markdown → HTML (eval).
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(MD4C_HTML REQUIRED IMPORTED_TARGET md4c-html)
find_package(Boost 1.74 REQUIRED)
# Every executable's and subcommand's arguments (heed/core/command_line.hpp); header-only.
find_package(CLI11 CONFIG REQUIRED)

# Where the project's data lives; compiled into the binaries as the default search
# root, overridable at run time with HEED_ROOT or --root.
set(HEED_SOURCE_ROOT ${CMAKE_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(mcap)
add_subdirectory(twin)
add_subdirectory(perception)
add_subdirectory(planner)
add_subdirectory(controller)
add_subdirectory(web)
add_subdirectory(eval)
add_subdirectory(cli)

if(HEED_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# Fuzz targets (fuzz/): corpus replays as tests; libFuzzer binaries with HEED_FUZZ.
add_subdirectory(fuzz)

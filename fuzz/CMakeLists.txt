# Fuzz targets for the inputs heed takes from outside (fuzz/README.md):
#   scenario  twin::parse_scenario          scenario files
#   config    config::Config::parse / set   the parameter file, live edits
#   command   web::validate_request         dashboard WebSocket text frames
#   mcap      mcap::Reader + web::replay recordings given to `heed replay`
# Two builds of each target:
#   - fuzz_regression_<t> (every build with tests, any compiler): replays the seed
#     corpus fuzz/corpus/<t>/ and every saved crash fuzz/regressions/<t>/ as a ctest;
#   - fuzz_<t> (HEED_FUZZ=ON, clang only): the libFuzzer binary. fuzz/run.sh makes
#     such a build (build-fuzz, ASan + UBSan) and runs each target for a bounded time.
#     The libFuzzer binaries link only what they fuzz: heed::core and the four input
#     sources (heed_fuzz_inputs below), not the whole twin (Bullet) and web (Beast)
#     libraries, so that the sanitized build is a few minutes, not ~40 (CI runs it).
option(HEED_FUZZ "Build the libFuzzer targets (needs clang; see fuzz/run.sh)" OFF)

set(HEED_FUZZ_DEPS_scenario heed::twin)
set(HEED_FUZZ_DEPS_config heed::core)
set(HEED_FUZZ_DEPS_command heed::web nlohmann_json::nlohmann_json)
set(HEED_FUZZ_DEPS_mcap heed::web)

if(HEED_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HEED_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "-DCMAKE_C_COMPILER=clang, or use fuzz/run.sh")
endif()

if(HEED_FUZZ)
  add_library(heed_fuzz_inputs STATIC
    ${CMAKE_SOURCE_DIR}/twin/src/scenario.cpp
    ${CMAKE_SOURCE_DIR}/web/src/commands.cpp
    ${CMAKE_SOURCE_DIR}/mcap/src/mcap.cpp
    ${CMAKE_SOURCE_DIR}/web/src/replay.cpp)
  target_include_directories(heed_fuzz_inputs PUBLIC ${CMAKE_SOURCE_DIR}/twin/include ${CMAKE_SOURCE_DIR}/web/include
    ${CMAKE_SOURCE_DIR}/mcap/include)
  find_library(HEED_ZSTD_LIBRARY zstd REQUIRED)  # mcap/src/mcap.cpp's compressed chunks
  target_link_libraries(heed_fuzz_inputs PUBLIC heed::core PRIVATE nlohmann_json::nlohmann_json Threads::Threads
    ${HEED_ZSTD_LIBRARY})
  foreach(t scenario command mcap)
    set(HEED_FUZZ_LINK_${t} heed_fuzz_inputs nlohmann_json::nlohmann_json)
  endforeach()
  set(HEED_FUZZ_LINK_config heed::core)
endif()

foreach(t scenario config command mcap)
  set(deps ${HEED_FUZZ_DEPS_${t}})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${t}_fuzzer.cpp)
  if(HEED_BUILD_TESTS)
    heed_executable(NAME fuzz_regression_${t} SOURCES ${src} ${CMAKE_CURRENT_SOURCE_DIR}/regression_main.cpp
      DEPS ${deps})
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    endif()
    add_test(NAME fuzz_regression_${t} COMMAND fuzz_regression_${t} ${inputs})
    set_tests_properties(fuzz_regression_${t} PROPERTIES TIMEOUT 60 LABELS "unit;fuzz"
      ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
  endif()
  if(HEED_FUZZ)
    heed_executable(NAME fuzz_${t} SOURCES ${src} DEPS ${HEED_FUZZ_LINK_${t}})
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

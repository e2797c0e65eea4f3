# `heed`: the one command-line entry point. Each subcommand lives in the module that
# owns it; a module that is not built yet leaves its subcommand out.
set(cli_sources main.cpp config_command.cpp launcher.cpp)
# The in-process run, its observer and heed eval (issue 8) form a library, so that
# the evaluation's benchmark (tests/bench/eval_bench.cpp) and tests run them too.
set(cli_run_sources inproc_run.cpp run_observer.cpp eval.cpp eval_report.cpp eval_trace.cpp eval_mirror.cpp)
set(cli_deps heed::core nlohmann_json::nlohmann_json)
set(cli_defs)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/topic.cpp AND TARGET heed_core)
  list(APPEND cli_sources topic.cpp)
  list(APPEND cli_defs HEED_HAVE_TOPIC=1)
endif()
foreach(module twin perception planner controller web)
  if(TARGET heed_${module})
    list(APPEND cli_deps heed::${module})
    string(TOUPPER ${module} up)
    list(APPEND cli_defs HEED_HAVE_${up}=1)
  endif()
endforeach()
# Per-trial MCAP logs of heed eval (eval_mcap.cpp) use the web module's MCAP writer
# (web/src/mcap.cpp: plain C++, no Beast in its header).
if(TARGET heed_web)
  list(APPEND cli_run_sources eval_mcap.cpp)
endif()
find_package(PNG REQUIRED)
add_library(heed_cli_runs STATIC ${cli_run_sources})
target_include_directories(heed_cli_runs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(heed_cli_runs PUBLIC ${cli_deps} PRIVATE PNG::PNG)
target_compile_definitions(heed_cli_runs PUBLIC ${cli_defs})
heed_warnings(heed_cli_runs)
heed_executable(NAME heed SOURCES ${cli_sources} DEPS heed_cli_runs ${cli_deps})
target_compile_definitions(heed PRIVATE ${cli_defs}
  HEED_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

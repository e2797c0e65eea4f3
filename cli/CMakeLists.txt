# `heed`: the one command-line entry point. Each subcommand lives in the module that
# owns it; a module that is not built yet leaves its subcommand out.
set(cli_sources main.cpp config_command.cpp launcher.cpp inproc_run.cpp run_observer.cpp)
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
heed_executable(NAME heed SOURCES ${cli_sources} DEPS ${cli_deps})
target_compile_definitions(heed PRIVATE ${cli_defs}
  HEED_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

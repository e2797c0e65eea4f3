# `heed`: the one command-line entry point: argument handling and dispatch to the
# modules (the evaluation in heed::eval, the processes' nodes in their modules).
heed_executable(NAME heed
  SOURCES main.cpp config_command.cpp launcher.cpp topic.cpp eval_command.cpp
  DEPS heed::eval heed::core heed::twin heed::perception heed::planner heed::controller heed::web
    nlohmann_json::nlohmann_json)
target_compile_definitions(heed PRIVATE HEED_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

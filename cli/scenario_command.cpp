// heed scenario schema | check FILE...
#include <cstdio>
#include <string>
#include <string_view>

#include "cli.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::cli {

int scenario_main(int argc, char** argv) {
  const std::string_view sub = argc > 1 ? argv[1] : "";
  if (sub == "--help" || sub == "-h" || sub.empty()) {
    std::fprintf(sub.empty() ? stderr : stdout,
                 "usage: heed scenario schema          the scenario format's JSON Schema (draft 2020-12)\n"
                 "       heed scenario check FILE...   validate scenario files: every error with file and\n"
                 "                                     JSON path; exit 0 if all are valid, 1 if not\n");
    return sub.empty() ? 2 : 0;
  }
  if (sub == "schema") {
    if (argc > 2) {
      std::fprintf(stderr, "heed scenario schema: takes no arguments\n");
      return 2;
    }
    std::printf("%s\n", twin::scenario_schema().c_str());
    return 0;
  }
  if (sub == "check") {
    if (argc < 3) {
      std::fprintf(stderr, "heed scenario check: needs at least one FILE\n");
      return 2;
    }
    int invalid = 0;
    for (int i = 2; i < argc; ++i) {
      const auto errors = twin::check_scenario_file(argv[i]);
      for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
      if (errors.empty()) std::printf("%s: valid\n", argv[i]);
      else ++invalid;
    }
    if (invalid > 0) std::fprintf(stderr, "heed scenario check: %d of %d files invalid\n", invalid, argc - 2);
    return invalid > 0 ? 1 : 0;
  }
  std::fprintf(stderr, "heed scenario: unknown subcommand '%.*s' (schema | check FILE...)\n",
               static_cast<int>(sub.size()), sub.data());
  return 2;
}

}  // namespace heed::cli

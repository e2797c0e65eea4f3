// `heed`: one executable with subcommands, so that a person, CI and scripts drive
// the system the same way (ARCHITECTURE.md, "The command line").
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "cli.hpp"
#include "heed/perception/commands.hpp"
#include "heed/planner/commands.hpp"
#include "heed/web/replay.hpp"

namespace {

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  // argv[0] is the subcommand's name
};


const Subcommand kSubcommands[] = {
    {"run", "run a scenario: starts every process, the dashboard, supervises them", heed::cli::run_main},
    {"topic", "look at a running system: list | echo NAME | hz NAME", heed::cli::topic_main},
    {"config", "the parameter file: show | schema | check FILE", heed::cli::config_main},
    {"costmaps", "build the costmap grids, write PNG slices: build | show", heed::perception::costmaps_main},
    {"trajectory", "the soft-motion trajectory generator on its own", heed::planner::trajectory_main},
    {"eval", "evaluation campaigns: paper | safety | mirror", heed::cli::eval_main},
    {"replay", "play an MCAP recording back", heed::web::replay_main},
};

void usage(std::FILE* out) {
  std::fprintf(out, "usage: heed <command> [options]   (heed <command> --help for more)\n\ncommands:\n");
  for (const auto& s : kSubcommands) std::fprintf(out, "  %-11s %s\n", s.name, s.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    usage(stdout);
    return 0;
  }
  for (const auto& s : kSubcommands)
    if (command == s.name) return s.run(argc - 1, argv + 1);
  std::fprintf(stderr, "heed: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}

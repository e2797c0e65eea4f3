// `heed`: one executable with subcommands, so that a person, CI and scripts drive
// the system the same way (ARCHITECTURE.md, "The command line").
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "cli.hpp"
#include "eval.hpp"
#ifdef HEED_HAVE_TOPIC
#include "commands.hpp"
#endif
#ifdef HEED_HAVE_PLANNER
#include "heed/planner/commands.hpp"
#endif
#ifdef HEED_HAVE_PERCEPTION
#include "heed/perception/commands.hpp"
#endif
#ifdef HEED_HAVE_WEB
#include "heed/web/replay.hpp"
#endif

namespace {

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  // argv[0] is the subcommand's name
};

[[maybe_unused]] int not_built(const char* what, const char* issue) {
  std::fprintf(stderr, "heed %s: not available in this build yet (%s)\n", what, issue);
  return 2;
}

#ifdef HEED_HAVE_TOPIC
int topic(int argc, char** argv) { return topic_main(argc, argv); }
#else
int topic(int, char**) { return not_built("topic", "the DDS transport is not built"); }
#endif
#ifdef HEED_HAVE_PLANNER
int trajectory(int argc, char** argv) { return heed::planner::trajectory_main(argc, argv); }
#else
int trajectory(int, char**) { return not_built("trajectory", "planner, issue 5"); }
#endif
#ifdef HEED_HAVE_PERCEPTION
int costmaps(int argc, char** argv) { return heed::perception::costmaps_main(argc, argv); }
#else
int costmaps(int, char**) { return not_built("costmaps", "perception, issue 3"); }
#endif
#ifdef HEED_HAVE_WEB
int replay(int argc, char** argv) { return heed::web::replay_main(argc, argv); }
#else
int replay(int, char**) { return not_built("replay", "web, issue 7"); }
#endif
int eval(int argc, char** argv) { return heed::cli::eval_main(argc, argv); }

const Subcommand kSubcommands[] = {
    {"run", "run a scenario: starts every process, the dashboard, supervises them", heed::cli::run_main},
    {"topic", "look at a running system: list | echo NAME | hz NAME", topic},
    {"config", "the parameter file: show | schema | check FILE", heed::cli::config_main},
    {"costmaps", "build the costmap grids, write PNG slices: build | show", costmaps},
    {"trajectory", "the soft-motion trajectory generator on its own", trajectory},
    {"eval", "evaluation campaigns: paper | safety | mirror", eval},
    {"replay", "play an MCAP recording back", replay},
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

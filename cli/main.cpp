// `heed`: one executable with subcommands, so that a person, CI and scripts drive
// the system the same way (ARCHITECTURE.md, "The command line").
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "cli.hpp"
#include "heed/core/command_line.hpp"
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
    {"scenario", "scenario files: schema | check FILE...", heed::cli::scenario_main},
    {"config", "the parameter file: show | schema | check FILE", heed::cli::config_main},
    {"costmaps", "build the costmap grids, write PNG slices: build | show", heed::perception::costmaps_main},
    {"trajectory", "the soft-motion trajectory generator on its own", heed::planner::trajectory_main},
    {"eval", "evaluation campaigns: paper | safety | mirror", heed::cli::eval_main},
    {"replay", "play an MCAP recording back", heed::web::replay_main},
};

}  // namespace

// The subcommand's own arguments go to its main untouched (argv[0] its name); each
// parses them with CLI11 itself. Here CLI11 only picks the subcommand and answers
// `heed --help` with the list.
int main(int argc, char** argv) {
  CLI::App app("heed: the attentional HRI executive as a multi-process digital twin. `heed COMMAND --help` "
               "describes each command's options.",
               "heed");
  heed::command_line::format_commands(app);
  for (const auto& s : kSubcommands) {
    auto* sub = app.add_subcommand(s.name, s.summary);
    sub->set_help_flag();     // --help is the subcommand's own
    sub->prefix_command();    // everything after the name is its arguments
    sub->allow_extras();
  }
  if (auto exit = heed::command_line::parse(app, argc, argv)) return *exit;
  const CLI::App* chosen = app.get_subcommands().front();
  std::vector<std::string> rest = chosen->remaining();
  std::vector<char*> sub_argv{argv[0]};
  std::string name = chosen->get_name();
  sub_argv[0] = name.data();
  for (auto& r : rest) sub_argv.push_back(r.data());
  sub_argv.push_back(nullptr);
  for (const auto& s : kSubcommands)
    if (name == s.name) return s.run(static_cast<int>(sub_argv.size()) - 1, sub_argv.data());
  return heed::command_line::usage_error(app, "unknown command '" + name + "'");
}

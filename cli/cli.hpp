// The lead's subcommands of `heed` (run, config); other modules declare theirs in
// their own headers (cli/commands.hpp for topic, heed/planner/commands.hpp, ...).
#pragma once

namespace heed::cli {
int run_main(int argc, char** argv);     // heed run: the launcher
int config_main(int argc, char** argv);  // heed config show | schema | check FILE
}  // namespace heed::cli

// The subcommands of `heed` implemented in cli/; the other modules declare theirs in
// their own headers (heed/planner/commands.hpp, heed/perception/commands.hpp, ...).
#pragma once

namespace heed::cli {
int run_main(int argc, char** argv);     // heed run: the launcher
int config_main(int argc, char** argv);  // heed config show | schema | check FILE
int eval_main(int argc, char** argv);    // heed eval paper | safety | mirror
int topic_main(int argc, char** argv);   // heed topic list | echo NAME | hz NAME
}  // namespace heed::cli

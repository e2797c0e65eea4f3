// Command-line entry points of the planner module, wired into the `heed` CLI.
//
//   heed trajectory --from Q --to Q [--via Q ...] [--vmax V --amax A --jmax J]
//                   [--period S] [--json | --csv]
//
// Q is a comma-separated joint vector (rad); V, A, J a single value for every joint
// or one per joint. Without --json/--csv it prints the duration; with them, the
// trajectory sampled every S s (default 0.01). Exit code 0 on success, 1 when no
// trajectory can be generated, 2 on bad arguments (the message names the argument).
#pragma once

namespace heed::planner {

int trajectory_main(int argc, char** argv);

}  // namespace heed::planner

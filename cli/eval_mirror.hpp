// heed eval mirror: side-by-side runs (issue 8, twin/mirror.hpp).
//
//   heed eval mirror [--levels 0,0.5,1,2] [--scenario NAME] [--seed N] [--duration S]
//                    [--out DIR] [--config FILE] [--set KEY=VALUE] [--quiet]
//
// For each perturbation level, one run of the scenario in process, in lock step
// (cli/inproc_run.cpp: twin, perception, planner, controller, observer), whose sim
// twin plays "the robot" with twin.perturbation.level = L, beside a mirror twin
// (MirrorNode, the unperturbed model, following the tracked humans). Writes
// mirror.md (the divergence statistics per level: mean / p95 / max joint error,
// end-effector error, separation prediction error), mirror.csv (the same table) and
// divergence.csv (every 100 ms window of every level) into --out, and prints the
// Markdown table.
#pragma once

namespace heed::cli {

int eval_mirror_main(int argc, char** argv);  // argv[0] is "eval", argv[1] "mirror"

}  // namespace heed::cli

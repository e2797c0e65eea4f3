// heed eval mirror: side-by-side runs (twin/mirror.hpp).
//
//   heed eval mirror [--levels 0,0.5,1,2] [--scenario NAME] [--seed N] [--duration S]
//                    [--out DIR] [--config FILE] [--set KEY=VALUE] [--quiet]
//
// For each perturbation level, one run of the scenario in process, in lock step
// (eval/src/inproc_run.cpp: twin, perception, planner, controller, observer), whose sim
// twin plays "the robot" with twin.perturbation.level = L, beside a mirror twin
// (MirrorNode, the unperturbed model, following the tracked humans). Writes
// mirror.md (the divergence statistics per level: mean / p95 / max joint error,
// end-effector error, separation prediction error), mirror.csv (the same table) and
// divergence.csv (every 100 ms window of every level) into --out, and prints the
// Markdown table.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace heed::config {
class Config;
}

namespace heed::eval {

struct MirrorCampaignOptions {
  std::vector<double> levels{0.0, 0.5, 1.0, 2.0};  // perturbation levels, one run each
  std::string scenario = "pick-and-give";           // name or file
  std::optional<long> seed;                         // default: the scenario's
  std::optional<double> duration_s;                 // default: the scenario's limit
  std::string out = "eval-mirror";
  bool quiet = false;                               // no line per run on stderr
  std::string command;                              // how it was started, for the report
};

// Runs the levels and writes the report; the exit code of `heed eval mirror`.
int run_mirror_campaign(const MirrorCampaignOptions& options, const config::Config& config);

}  // namespace heed::eval

// heed eval paper | safety | cells | mirror | merge: the command line of the evaluation campaigns
// (heed::eval runs them and writes their reports).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/eval/campaign.hpp"
#include "heed/eval/cells.hpp"
#include "heed/eval/mirror_campaign.hpp"

namespace heed::cli {
namespace {

// The options of paper and safety (`paper`: the paper-only ones too).
void add_campaign_options(CLI::App& sub, eval::CampaignOptions& a, std::string& config_file,
                          std::vector<std::string>& sets, bool paper) {
  if (paper) {
    sub.add_option("--trials", a.trials, "trials per participant and phase (default: 4)")
        ->type_name("N")
        ->check(CLI::Range(1, 1000));
    sub.add_option("--participants", a.participants, "the first N of the five participants (default: 5)")
        ->type_name("N")
        ->check(CLI::Range(1, 5));
    sub.add_option("--phases", a.phases, "comma-separated subset of pick,give,place,receive (default: all)")
        ->type_name("LIST")
        ->delimiter(',')
        ->allow_extra_args(false)
        ->check(CLI::IsMember({"pick", "give", "place", "receive"}));
    sub.add_flag_callback("--no-baseline", [&a] { a.baseline = false; }, "skip the fixed-rate campaign");
  } else {
    sub.add_option("--seeds", a.seeds, "runs of the sweep (default: 1000)")
        ->type_name("N")
        ->check(CLI::Range(1, 1000000));
  }
  auto* mcap = sub.add_option("--mcap", a.mcap,
                              "an MCAP log per run in DIR/mcap/: all, failed (kept only for the runs that failed) "
                              "or none (default: paper all, safety failed)")
                   ->type_name("MODE")
                   ->check(CLI::IsMember({"all", "failed", "none"}));
  sub.add_flag_callback("--no-mcap", [&a] { a.mcap = "none"; }, "the same as --mcap none")->excludes(mcap);
  sub.add_option("--mcap-rate", a.mcap_rate_hz,
                 "the 1 kHz topics (joint state, commands) thinned to this rate in the MCAP logs, Hz; 0: every "
                 "sample (default: 100)")
      ->type_name("HZ")
      ->check(CLI::Range(0.0, 1000.0));
  sub.add_option("--seed", a.seed, "the campaign's seed (default: 1)")->type_name("N")->check(CLI::Range(0L, 2147483647L));
  sub.add_option("--jobs", a.jobs, "runs at once, each in its own child process (default: 2)")
      ->type_name("N")
      ->check(CLI::Range(1, 64));
  sub.add_option("--out", a.out, "report directory (default: eval-paper / eval-safety)")->type_name("DIR");
  command_line::add_config_options(sub, config_file, sets, "override a parameter for every run (repeatable)");
  sub.add_option("--timeout", a.timeout_s, "wall-clock limit of one run, s (default: 900)")
      ->type_name("S")
      ->check(CLI::Range(1.0, 86400.0));
  sub.add_flag("--quiet", a.quiet, "no progress bar");
  // The check below refuses a bad K/N before the callback sees it.
  sub.add_option_function<std::string>(
         "--shard", [&a](const std::string& v) { (void)eval::parse_shard(v, a.shard, a.shards); },
         "run only the K-th of N disjoint parts of the job list (K in 1..N); `heed eval merge` joins the "
         "parts' --out directories")
      ->type_name("K/N")
      ->check(CLI::Validator(
          [](std::string& v) {
            int k = 0, n = 0;
            return eval::parse_shard(v, k, n).message();  // CLI11: "" accepts the value
          },
          "K/N", "shard"));
  sub.add_option("--junit", a.junit, "a JUnit XML report, one testcase per run")->type_name("FILE");
  command_line::format(sub);
}

void add_mirror_options(CLI::App& sub, eval::MirrorCampaignOptions& a, std::string& config_file,
                        std::vector<std::string>& sets) {
  sub.add_option("--levels", a.levels, "comma-separated perturbation levels, each in [0, 100] (default: 0,0.5,1,2)")
      ->type_name("LIST")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(CLI::Range(0.0, 100.0));
  sub.add_option("--scenario", a.scenario, "scenario name or file (default: pick-and-give)")->type_name("NAME|FILE");
  sub.add_option("--seed", a.seed, "the runs' seed (default: the scenario's)")
      ->type_name("N")
      ->check(CLI::Range(0L, 2147483647L));
  sub.add_option("--duration", a.duration_s, "end each run after this much simulated time, s (default: the "
                                             "scenario's limit)")
      ->type_name("S")
      ->check(command_line::above(0));
  sub.add_option("--out", a.out, "report directory (default: eval-mirror)")->type_name("DIR");
  command_line::add_config_options(sub, config_file, sets, "override a parameter (repeatable)");
  sub.add_flag("--quiet", a.quiet, "no line per run on stderr");
  sub.add_option("--junit", a.junit, "a JUnit XML report, one testcase per level")->type_name("FILE");
  sub.footer(
      "Writes DIR/mirror.md, DIR/mirror.csv (one row per level), DIR/divergence.csv (one row per window), "
      "DIR/runs/L.json (each run's observer result).");
  command_line::format(sub);
}

void add_cells_options(CLI::App& sub, eval::CellsCampaignOptions& a, std::string& config_file,
                       std::vector<std::string>& sets) {
  sub.add_option("--count", a.count, "cells to generate and run (default: 100)")
      ->type_name("N")
      ->check(CLI::Range(1, 1000000));
  sub.add_option("--seed", a.seed, "the campaign's seed: cell i of seed S is always the same cell (default: 1)")
      ->type_name("S")
      ->check(CLI::Range(0L, 2147483647L));
  sub.add_option("--cells", a.indices, "run only these cells (comma-separated 0-based indices) instead of 0..N-1")
      ->type_name("LIST")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(CLI::Range(0, 100000000));
  sub.add_option("--jobs", a.jobs, "runs at once, each in its own child process (default: 2)")
      ->type_name("J")
      ->check(CLI::Range(1, 64));
  sub.add_option("--out", a.out, "report directory (default: eval-cells)")->type_name("DIR");
  sub.add_option("--config", config_file, "parameter file (default: config/heed.json)")->type_name("FILE");
  sub.add_option("--set", sets, "override a parameter for every run (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sub.add_option("--timeout", a.timeout_s, "wall-clock limit of one run, s (default: 900)")
      ->type_name("S")
      ->check(CLI::Range(1.0, 86400.0));
  sub.add_option("--mcap", a.mcap, "an MCAP log per run in DIR/mcap/: all, failed or none (default: failed)")
      ->type_name("MODE")
      ->check(CLI::IsMember({"all", "failed", "none"}));
  sub.add_option("--mcap-rate", a.mcap_rate_hz, "the 1 kHz topics thinned to this rate in the MCAP logs, Hz (default: 100)")
      ->type_name("HZ")
      ->check(CLI::Range(0.0, 1000.0));
  sub.add_flag("--quiet", a.quiet, "no progress bar");
  sub.add_option_function<std::string>(
         "--shard", [&a](const std::string& v) { (void)eval::parse_shard(v, a.shard, a.shards); },
         "run only the K-th of N disjoint parts of the cell list (K in 1..N)")
      ->type_name("K/N")
      ->check(CLI::Validator(
          [](std::string& v) {
            int k = 0, n = 0;
            return eval::parse_shard(v, k, n).message();  // CLI11: "" accepts the value
          },
          "K/N", "shard"));
  sub.add_option("--junit", a.junit, "a JUnit XML report, one testcase per cell")->type_name("FILE");
  sub.footer(
      "Writes DIR/scenarios/ (the generated cells), DIR/summary.json (runs, succeeded, success_rate, "
      "contacts_with_arm_moving, failures with seed, scenario and replay command, the per-intent table, the mix), "
      "DIR/report.md and DIR/report.html. Exit code 1 only when a safety invariant failed or a cell is invalid.");
  command_line::format(sub);
}

// How the campaign was started, for its report.
std::string command_of(int argc, char** argv) {
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "heed ") + std::string(argv[i]);
  return command;
}

}  // namespace

int eval_main(int argc, char** argv) {
  CLI::App app("Evaluation campaigns. Every run is `heed run FILE --inproc --lockstep --until-done` in a child "
               "process (replayable with that command and its seed).",
               "heed eval");
  command_line::format_commands(app);
  eval::CampaignOptions campaign;
  eval::MirrorCampaignOptions mirror;
  std::string config_file;
  std::vector<std::string> sets;
  auto* paper = app.add_subcommand(
      "paper", "the paper's second experiment (sect. 3.2.2) with five simulated participants, N trials each per "
               "phase (pick, give, place, receive), attentional and fixed-rate; writes report.md, report.html, "
               "trials.csv, summary.json, PNG plots, per-run traces, logs and scenarios into --out");
  add_campaign_options(*paper, campaign, config_file, sets, true);
  auto* safety = app.add_subcommand(
      "safety", "N randomised seeds over every scenario (starter scenarios with jittered timelines, and "
                "participant trials): contacts, minimum separation, protective stops, success rate, the seeds of "
                "every failure with the command to replay it");
  add_campaign_options(*safety, campaign, config_file, sets, false);
  eval::CellsCampaignOptions cells;
  auto* generated = app.add_subcommand(
      "cells", "N generated cells (1-4 objects of many shapes and sizes, the basket anywhere reachable, 0-3 people "
               "from any bearing with random intents), each with the outcome derived from how it was built, run in "
               "process and in lock step: success rate, failures by class, per-intent table, the mix of cells");
  add_cells_options(*generated, cells, config_file, sets);
  auto* side_by_side = app.add_subcommand(
      "mirror", "side-by-side runs: for each perturbation level L, the scenario in process and in lock step, its "
                "sim twin playing the robot with twin.perturbation.level = L, beside a mirror twin with the "
                "unperturbed model that predicts each next twin.mirror.horizon_s open loop; the divergence per "
                "level (joint error, end-effector error, error of the predicted minimum separation)");
  add_mirror_options(*side_by_side, mirror, config_file, sets);
  std::vector<std::string> merge_dirs;
  std::string merge_out = "eval-merged", merge_junit;
  auto* merge = app.add_subcommand(
      "merge", "joins the --out directories of the shards of one campaign (--shard K/N) into the report of the "
               "whole, every figure recomputed from the runs' records");
  merge->add_option("DIR", merge_dirs, "the shards' report directories")->required();
  merge->add_option("--out", merge_out, "report directory of the whole (default: eval-merged)")->type_name("DIR");
  merge->add_option("--junit", merge_junit, "a JUnit XML report, one testcase per run")->type_name("FILE");
  command_line::format(*merge);
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  const std::string what = app.get_subcommands().front()->get_name();
  if (what == "merge") return eval::run_merge(merge_dirs, merge_out, merge_junit);
  const auto config = config::load_with_sets(config_file, sets);
  if (!config) {
    std::fprintf(stderr, "heed eval %s: %s\n", what.c_str(), config.message().c_str());
    return command_line::kUsageError;
  }
  if (what == "cells") {
    cells.command = command_of(argc, argv);
    return eval::run_cells_campaign(cells, *config);
  }
  if (what == "mirror") {
    mirror.command = command_of(argc, argv);
    return eval::run_mirror_campaign(mirror, *config);
  }
  campaign.command = command_of(argc, argv);
  if (campaign.out.empty()) campaign.out = "eval-" + what;
  if (what == "paper") return eval::run_paper_campaign(campaign, *config);
  return eval::run_safety_campaign(campaign, *config);
}

}  // namespace heed::cli

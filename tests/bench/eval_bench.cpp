// heed eval's figures: simulated seconds per wall second of one in-process
// lock-step trial (a child process of the campaign runner, as in a campaign: the
// time includes loading the costmaps and the robot model), and trials per minute of
// the paper's campaign with two runs at a time on this machine's two cores.
//
//   bench_eval --benchmark_filter=Trial      one trial (p1's pick trial 1), 3 times
//   bench_eval --benchmark_filter=Campaign   the 80-trial attentional campaign (slow)
// Baseline beside them: BM_TrialSerialCampaignPart runs 4 trials one at a time, so
// the two-job figure can be read against one job on the same machine.
// The /mcap:1 variants write each trial's MCAP log (heed eval paper's default, out/mcap/),
// the /mcap:0 ones do not (--no-mcap): the cost of the logs.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "heed/eval/campaign.hpp"

namespace {

namespace fs = std::filesystem;
using namespace heed;

fs::path scratch(const char* name) {
  const fs::path p = fs::temp_directory_path() / ("heed-bench-eval-" + std::to_string(::getpid()) + "-" + name);
  fs::create_directories(p);
  return p;
}

std::vector<eval::TrialOutcome> run(int participants, int trials, const std::vector<std::string>& phases, int jobs,
                                   const fs::path& out, bool mcap = false) {
  const auto todo = eval::paper_jobs(participants, trials, phases, 1, false, out);
  if (!todo) {
    std::fprintf(stderr, "%s\n", todo.message().c_str());
    return {};
  }
  eval::RunnerOptions o;
  o.out = out;
  o.config = config::Config::load_default();
  o.jobs = jobs;
  o.progress = false;
  o.mcap = mcap;
  return eval::run_trials(*todo, o);
}

void BM_InprocTrial(benchmark::State& state) {
  const auto out = scratch("trial");
  double sim = 0, wall = 0;
  for (auto _ : state) {
    const auto r = run(1, 1, {"pick"}, 1, out, state.range(0) != 0);
    sim += r.at(0).sim_s;
    wall += r.at(0).wall_s;
    if (!r.at(0).success) state.SkipWithError(("trial failed: " + r.at(0).failure).c_str());
  }
  state.counters["sim_s_per_wall_s"] = sim / wall;
  state.counters["sim_s"] = sim / static_cast<double>(state.iterations());
  fs::remove_all(out);
}
BENCHMARK(BM_InprocTrial)->ArgName("mcap")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

// `participants` × 4 phases × `trials` attentional trials, `jobs` at a time.
void campaign(benchmark::State& state, int participants, int trials, int jobs, bool mcap = false) {
  const auto out = scratch("campaign");
  std::size_t runs = 0, failed = 0;
  double sim = 0, child_wall = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const auto r = run(participants, trials, {"pick", "give", "place", "receive"}, jobs, out, mcap);
    std::uintmax_t bytes = 0;
    if (mcap)
      for (const auto& o : r) {
        std::error_code ec;
        const auto n = fs::file_size(o.mcap, ec);
        if (!ec) bytes += n;
      }
    state.counters["mcap_mb"] = static_cast<double>(bytes) / 1e6;
    runs += r.size();
    for (const auto& o : r) {
      failed += o.success ? 0 : 1;
      sim += o.sim_s;
      child_wall += o.wall_s;
    }
  }
  state.counters["trials"] = static_cast<double>(runs) / static_cast<double>(state.iterations());
  state.counters["failed"] = static_cast<double>(failed) / static_cast<double>(state.iterations());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state.counters["trials_per_minute"] = 60.0 * static_cast<double>(runs) / wall;
  state.counters["sim_s_per_wall_s_of_a_run"] = sim / child_wall;
  fs::remove_all(out);
}
void BM_PaperCampaign(benchmark::State& state) { campaign(state, 5, 4, 2); }
BENCHMARK(BM_PaperCampaign)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
void BM_CampaignPartTwoJobs(benchmark::State& state) { campaign(state, 1, 1, 2, state.range(0) != 0); }
BENCHMARK(BM_CampaignPartTwoJobs)->ArgName("mcap")->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
void BM_TrialSerialCampaignPart(benchmark::State& state) { campaign(state, 1, 1, 1); }
BENCHMARK(BM_TrialSerialCampaignPart)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

// Reaction of the speed and separation monitor (SPEC §7): over the
// fast-intrusion scenario's seeds, the simulated time from the WorldTruth sample where
// a human's true separation falls below the protective separation distance (true
// quantities, no sensor allowance; RunObserver) while the arm is commanded to move, to
// the first JointCommand with zero end-effector speed. Each seed is one
// `heed run fast-intrusion --inproc --lockstep --until-done --json --seed N` with the
// campaign's human jitter (twin.human.timing_jitter_s = 0.3, speed_jitter = 0.1), the
// heed binary next to this one.
//
//   BM_ReactionMonitorOn   the monitor on (the default)
//   BM_ReactionPaperMode   baseline: safety.ssm.enabled=false (the paper's AVOID only)
// Counters (simulated seconds): median_s, max_s over every measured stop of every
// seed; stops, crossings (stops + crossings cleared before a stop), seeds, failed_runs
// (runs not successful), contacts. HEED_TEST_COUNT (default 20) sets the count,
// seeds 1001.. as the campaign's.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include "../lib/test_seed.hpp"

namespace {

std::filesystem::path heed_binary() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path() / "heed";
}

int seed_count() { return heed::test::count(20); }

struct Figures {
  std::vector<double> reactions;
  long crossings = 0, failed = 0, contacts = 0, seeds = 0;
};

// One run; false if it produced no JSON.
bool run_seed(int seed, const std::string& extra, Figures& f) {
  const std::string cmd = heed_binary().string() +
                          " run fast-intrusion --inproc --lockstep --until-done --json --seed " + std::to_string(seed) +
                          " --set twin.human.timing_jitter_s=0.3 --set twin.human.speed_jitter=0.1 " + extra +
                          " 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return false;
  std::string out;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  pclose(pipe);
  const auto r = nlohmann::json::parse(out, nullptr, false);
  if (r.is_discarded() || !r.contains("safety")) return false;
  ++f.seeds;
  if (!r.value("success", false)) ++f.failed;
  f.contacts += r.value("contacts", 0L);
  const auto& reaction = r["safety"]["reaction"];
  f.crossings += reaction.value("crossings", 0L);
  for (const auto& x : reaction["reactions_s"]) f.reactions.push_back(x.get<double>());
  std::fprintf(stderr, "seed %d: success %d, crossings %ld, reactions %s\n", seed, r.value("success", false) ? 1 : 0,
               reaction.value("crossings", 0L), reaction["reactions_s"].dump().c_str());
  return true;
}

void report(benchmark::State& state, Figures& f) {
  std::sort(f.reactions.begin(), f.reactions.end());
  state.counters["seeds"] = static_cast<double>(f.seeds);
  state.counters["stops"] = static_cast<double>(f.reactions.size());
  state.counters["crossings"] = static_cast<double>(f.crossings);
  state.counters["failed_runs"] = static_cast<double>(f.failed);
  state.counters["contacts"] = static_cast<double>(f.contacts);
  state.counters["median_s"] = f.reactions.empty() ? -1.0 : f.reactions[f.reactions.size() / 2];
  state.counters["max_s"] = f.reactions.empty() ? -1.0 : f.reactions.back();
}

void campaign(benchmark::State& state, const std::string& extra) {
  Figures f;
  for (auto _ : state) {
    for (int i = 0; i < seed_count(); ++i)
      if (!run_seed(1001 + i, extra, f)) {
        state.SkipWithError("a run printed no JSON (is the heed binary built next to this bench?)");
        return;
      }
  }
  report(state, f);
}

void BM_ReactionMonitorOn(benchmark::State& state) { campaign(state, ""); }
void BM_ReactionPaperMode(benchmark::State& state) { campaign(state, "--set safety.ssm.enabled=false"); }

BENCHMARK(BM_ReactionMonitorOn)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_ReactionPaperMode)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();

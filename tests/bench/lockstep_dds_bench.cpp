// A lock-step run of pick-and-give as separate processes over DDS (twin,
// perception, planner, controller and the launcher's observer in the barrier) beside
// the same run in process, on the same machine in the same program: simulated seconds
// per wall second of each. Both drive `heed run` as a user does (beside this program
// in bin/), so the wall time includes starting the processes, loading the costmaps
// and (over DDS) discovery.
//
//   bench_lockstep_dds                                    both, once each
//   bench_lockstep_dds --benchmark_filter=Dds             only the DDS run
//   HEED_TEST_SEED=3 bench_lockstep_dds                   another seed (default 1)
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include "../lib/test_seed.hpp"

namespace {

namespace fs = std::filesystem;

std::string heed_binary() {
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::path("heed") : self.parent_path() / "heed").string();
}

std::string seed() {
  static const std::string s = std::to_string(heed::test::seed(1, "bench_lockstep_dds"));
  return s;
}

struct Run {
  bool ok = false;
  double sim_s = 0;
  double wall_s = 0;
  std::string failure;
};

// Runs `heed run pick-and-give ... --json` and reads the simulated duration.
Run run(const std::string& mode_args) {
  const std::string command = heed_binary() + " run pick-and-give --lockstep --until-done --json --seed " + seed() +
                              " " + mode_args + " 2>/dev/null";
  Run r;
  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) {
    r.failure = "cannot run " + command;
    return r;
  }
  std::string out;
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto report = nlohmann::json::parse(out, nullptr, false);
  if (!report.is_object()) {
    r.failure = "no JSON report from: " + command;
    return r;
  }
  r.sim_s = report.value("duration_s", 0.0);
  r.ok = status == 0 && report.value("success", false);
  if (!r.ok) r.failure = "run failed: " + report.value("failure", std::string("exit status ") + std::to_string(status));
  return r;
}

std::string dds_args() {
  // A DDS domain of its own (from the PID), so that nothing else on the machine meets it.
  const int domain = 1 + static_cast<int>((::getpid() * 5 + 17) % 230);
  return "--processes --headless --set transport.domain_id=" + std::to_string(domain);
}

void measure(benchmark::State& state, const std::string& mode_args) {
  double sim = 0, wall = 0;
  for (auto _ : state) {
    const Run r = run(mode_args);
    if (!r.ok) {
      state.SkipWithError(r.failure.c_str());
      return;
    }
    sim += r.sim_s;
    wall += r.wall_s;
  }
  const double iterations = static_cast<double>(state.iterations());
  state.counters["sim_s"] = sim / iterations;
  state.counters["wall_s"] = wall / iterations;
  state.counters["sim_s_per_wall_s"] = sim / wall;
}

void BM_PickAndGiveInproc(benchmark::State& state) { measure(state, "--inproc"); }
void BM_PickAndGiveDds(benchmark::State& state) { measure(state, dds_args()); }
BENCHMARK(BM_PickAndGiveInproc)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PickAndGiveDds)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

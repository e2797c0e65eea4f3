// Planner benchmarks: soft-motion trajectory generation, and (further down) plan time
// of the human-aware T-RRT beside OMPL's cost-free RRTConnect on the same scene.
//
//   ninja -C build bench_planner && build/bin/bench_planner
//
// Baselines in the same run: SoftMotionSample (evaluating one state, the executor's
// per-cycle cost) beside the generation figures; OMPL's cost-free RRTConnect beside
// the cost-space BiTRRT and TRRT on the same query (a wall between start and goal, a
// human beside the table), with counters: success rate, median and p95 plan time
// (ms, smoothing included), minimum human clearance and peak configuration cost.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include <algorithm>

#include "../planner/planner_scene.hpp"
#include "heed/planner/path_planner.hpp"
#include "heed/planner/soft_motion.hpp"

namespace {

using heed::planner::SoftMotionInput;
using heed::planner::SoftMotionOutput;

SoftMotionInput make_input(int vias, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-2.0, 2.0);
  auto config = [&] {
    std::vector<double> q(7);
    for (double& x : q) x = pos(rng);
    return q;
  };
  SoftMotionInput in;
  in.start = config();
  in.goal = config();
  for (int i = 0; i < vias; ++i) in.via.push_back(config());
  // LWR-like velocity limits × motion.velocity_scale 0.5; motion.acceleration_max 2,
  // motion.jerk_max 10 (config/heed.json).
  const std::vector<double> limits{1.92, 1.92, 2.23, 2.23, 3.56, 3.21, 3.21};
  heed::planner::set_limits(in, limits, 0.5, 2.0, 10.0);
  return in;
}

void SoftMotionGenerate(benchmark::State& state) {
  const int vias = static_cast<int>(state.range(0));
  std::vector<SoftMotionInput> inputs;
  for (unsigned s = 0; s < 16; ++s) inputs.push_back(make_input(vias, s));
  SoftMotionOutput out;
  std::size_t i = 0;
  for (auto _ : state) {
    auto status = heed::planner::generate(inputs[i++ % inputs.size()], out);
    benchmark::DoNotOptimize(status);
  }
  state.SetLabel(std::to_string(vias) + " via points, 7 joints");
}
BENCHMARK(SoftMotionGenerate)->Arg(0)->Arg(5)->Arg(10);

void SoftMotionSample(benchmark::State& state) {
  SoftMotionOutput out;
  (void)heed::planner::generate(make_input(5, 1), out);
  std::vector<double> q(7), v(7), a(7);
  double t = 0.0;
  for (auto _ : state) {
    out.trajectory.at(t, q, v, a);
    benchmark::DoNotOptimize(q.data());
    t += 1e-3;
    if (t > out.trajectory.duration()) t = 0.0;
  }
  state.SetLabel("one state (q, v, a) of a 5-via trajectory");
}
BENCHMARK(SoftMotionSample);

struct PlanBenchScene {
  heed::model::RobotModel model = heed::model::RobotModel::load_default();
  heed::model::ArmKinematics kin{model};
};

PlanBenchScene& bench_scene() {
  static PlanBenchScene scene;
  return scene;
}

// arg 0: 0 = RRTConnect (cost-free), 1 = BiTRRT, 2 = TRRT; arg 1: cluttered.
void PlanWallAndHuman(benchmark::State& state) {
  using namespace heed::planner;
  auto& b = bench_scene();
  const int variant = static_cast<int>(state.range(0));
  const bool cluttered = state.range(1) != 0;
  const auto scene = testing::default_scene(true, true, cluttered);
  std::vector<double> times;
  int solved = 0;
  double clearance_sum = 0, peak_cost_sum = 0;
  unsigned seed = 1;
  for (auto _ : state) {
    PathPlannerOptions options;
    options.seed = seed++;
    options.cost_planner = variant == 2 ? CostPlanner::TRRT : CostPlanner::BiTRRT;
    PathPlanner planner(b.model, b.kin, options);
    planner.set_scene(scene);
    PathQuery q;
    q.start = testing::side_posture(b.kin, 1.2);
    q.goals = {testing::side_posture(b.kin, -1.2)};
    q.use_cost = variant != 0;
    const auto r = planner.plan(q);
    times.push_back(r.planning_time_s * 1e3);
    if (r.status != heed::msg::PlanStatus::Ok) continue;
    ++solved;
    state.PauseTiming();
    double clearance = 1e9, peak = 0;
    for (std::size_t i = 0; i + 1 < r.path.size(); ++i)
      for (int k = 0; k <= 20; ++k) {
        const auto qk = r.path[i] + (r.path[i + 1] - r.path[i]) * (k / 20.0);
        clearance = std::min(clearance, planner.collision().clearance(qk, true));
        peak = std::max(peak, planner.configuration_cost(qk));
      }
    clearance_sum += clearance;
    peak_cost_sum += peak;
    state.ResumeTiming();
  }
  std::sort(times.begin(), times.end());
  auto quantile = [&](double p) { return times.empty() ? 0.0 : times[std::min(times.size() - 1, static_cast<std::size_t>(p * static_cast<double>(times.size())))]; };
  state.counters["success"] = static_cast<double>(solved) / static_cast<double>(std::max<std::size_t>(1, times.size()));
  state.counters["median_ms"] = quantile(0.5);
  state.counters["p95_ms"] = quantile(0.95);
  state.counters["min_human_clearance_m"] = solved ? clearance_sum / solved : 0.0;
  state.counters["peak_cost"] = solved ? peak_cost_sum / solved : 0.0;
  state.SetLabel(std::string(variant == 0 ? "RRTConnect (cost-free)" : variant == 1 ? "BiTRRT (cost space)" : "TRRT (cost space)") +
                 (cluttered ? ", cluttered" : ", default scene"));
}
BENCHMARK(PlanWallAndHuman)
    ->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({0, 1})->Args({1, 1})
    ->Iterations(30)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

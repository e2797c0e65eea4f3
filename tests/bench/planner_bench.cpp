// Planner benchmarks: soft-motion trajectory generation, and (further down) the
// human-aware path planner beside OMPL's own planners on the same queries.
//
//   ninja -C build bench_planner && build/bin/bench_planner
//   build/bin/bench_planner --benchmark_filter=Plan     # the planning cases only
//
// Baselines in the same run: SoftMotionSample (evaluating one state, the executor's
// per-cycle cost) beside the generation figures. For planning, one query (start and
// goal on either side of a wall, a human beside the table in the interaction space),
// 200 seeds per case (one OMPL/heed seed each), every case with the same scene and the
// same cost (Eq. 19 from perception's costmaps, loaded or built like `heed run` does):
//   RRTConnect, OMPL defaults, raw path           cost-free baseline
//   RRTConnect, OMPL defaults + simplifyMax       the "shortened path" of the length goal
//   BiTRRT, OMPL defaults, raw path               cost-space baseline
//   heed (PathPlannerOptions defaults)            the human-aware planner, smoothed
// and the heed planner on the cluttered scene (p95 goal 300 ms). Counters: success,
// median / p95 wall time and thread CPU time per plan (ms; the machine is shared, so
// CPU time is the figure a loaded run cannot inflate), mean path cost (∫(1 + c) ds,
// c of Eq. 19), mean of each path's minimum human clearance (m, FCL, every 0.02 rad),
// mean visibility cost of the tcp along the path (θ/π), mean length (rad). For heed
// also the smoothing goal: smoothed / raw minimum clearance and visibility (1 − mean
// visibility cost), the worst seed and the mean, and smoothed length / RRTConnect's
// simplified length (means over the seeds of the same query).
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "../planner/planner_scene.hpp"
#include "heed/core/config.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/human_view.hpp"
#include "heed/perception/visibility.hpp"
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

// --- planning ----------------------------------------------------------------------

using heed::model::JointVector;
using Path = std::vector<JointVector>;

struct PlanBenchScene {
  heed::model::RobotModel model = heed::model::RobotModel::load_default();
  heed::model::ArmKinematics kin{model};
  std::shared_ptr<const heed::perception::Costmaps> costmaps;
  PlanBenchScene() {
    auto loaded = heed::perception::Costmaps::load(heed::config::Config::load_default(), {});
    if (!loaded.costmaps) std::fprintf(stderr, "costmaps: %s\n", loaded.message.c_str());
    costmaps = std::move(loaded.costmaps);
  }
};

PlanBenchScene& bench_scene() {
  static PlanBenchScene scene;
  return scene;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double length(const Path& path) {
  double total = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) total += (path[i + 1] - path[i]).norm();
  return total;
}

// Every point of the path every `step` rad (max-norm), ends included.
template <class Fn>
void along(const Path& path, double step, Fn&& fn) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).cwiseAbs().maxCoeff() / step)));
    for (int k = i == 0 ? 0 : 1; k <= n; ++k) fn(JointVector(path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n)));
  }
}

struct PathFigures {
  double clearance = 1e9;   // minimum human clearance, m
  double visibility = 0.0;  // mean visibility cost of the tcp, θ/π
};

PathFigures measure(heed::planner::PathPlanner& planner, const heed::perception::HumanView& human,
                    const heed::model::ArmKinematics& kin, const Path& path) {
  PathFigures f;
  int n = 0;
  along(path, 0.02, [&](const JointVector& q) {
    f.clearance = std::min(f.clearance, planner.collision().clearance(q, true));
    f.visibility += heed::perception::visibility_cost(human.eyes, human.gaze, kin.tcp_pose(q).translation());
    ++n;
  });
  f.visibility /= std::max(1, n);
  return f;
}

enum Variant { kRrtConnect = 0, kRrtConnectSimplified = 1, kBiTrrtDefaults = 2, kHeed = 3, kHeedTrrt = 4 };

const char* variant_name(int v) {
  switch (v) {
    case kRrtConnect: return "RRTConnect, OMPL defaults, raw (cost-free baseline)";
    case kRrtConnectSimplified: return "RRTConnect, OMPL defaults + simplifyMax (cost-free)";
    case kBiTrrtDefaults: return "BiTRRT, OMPL defaults, raw (cost-space baseline)";
    case kHeed: return "heed human-aware (BiTRRT tuned + heed smoothing)";
    case kHeedTrrt: return "heed settings with TRRT instead of BiTRRT";
  }
  return "?";
}

// Means of the RRTConnect + simplifyMax length per scene, for the length goal (the
// case runs before heed's, in registration order).
double g_simplified_length[2] = {0, 0};

// arg 0: Variant; arg 1: cluttered.
void PlanWallAndHuman(benchmark::State& state) {
  using namespace heed::planner;
  auto& b = bench_scene();
  if (!b.costmaps) {
    state.SkipWithError("no costmaps");
    return;
  }
  const int variant = static_cast<int>(state.range(0));
  const bool cluttered = state.range(1) != 0;
  const auto scene = testing::default_scene(true, true, cluttered);
  heed::perception::HumanView human;
  heed::perception::view_from_facts(scene.humans.front().facts, human);
  std::vector<double> wall, cpu;
  int solved = 0;
  double cost_sum = 0, clearance_sum = 0, visibility_sum = 0, length_sum = 0;
  double clearance_ratio_sum = 0, clearance_ratio_min = 1e9, visible_ratio_sum = 0, visible_ratio_min = 1e9;
  unsigned seed = 1;
  for (auto _ : state) {
    PathPlannerOptions options;
    options.seed = seed++;
    if (variant == kRrtConnect || variant == kRrtConnectSimplified || variant == kBiTrrtDefaults) {
      options.ompl_defaults = true;
      options.smoother = variant == kRrtConnectSimplified ? Smoother::Ompl : Smoother::None;
    }
    if (variant == kHeedTrrt) options.cost_planner = CostPlanner::TRRT;
    PathPlanner planner(b.model, b.kin, options);
    planner.set_costmaps(b.costmaps);
    planner.set_scene(scene);
    PathQuery q;
    q.start = testing::side_posture(b.kin, 1.2);
    q.goals = {testing::side_posture(b.kin, -1.2)};
    q.use_cost = variant == kBiTrrtDefaults || variant == kHeed || variant == kHeedTrrt;
    const double cpu0 = thread_cpu_s();
    const auto r = planner.plan(q);
    cpu.push_back((thread_cpu_s() - cpu0) * 1e3);
    wall.push_back(r.planning_time_s * 1e3);
    if (r.status != heed::msg::PlanStatus::Ok) continue;
    ++solved;
    state.PauseTiming();
    const PathFigures f = measure(planner, human, b.kin, r.path);
    cost_sum += planner.path_cost(r.path, true);
    clearance_sum += f.clearance;
    visibility_sum += f.visibility;
    length_sum += length(r.path);
    if (variant == kHeed || variant == kHeedTrrt) {
      const PathFigures raw = measure(planner, human, b.kin, r.raw_path);
      const double c = f.clearance / raw.clearance;
      const double v = (1.0 - f.visibility) / (1.0 - raw.visibility);
      clearance_ratio_sum += c;
      visible_ratio_sum += v;
      clearance_ratio_min = std::min(clearance_ratio_min, c);
      visible_ratio_min = std::min(visible_ratio_min, v);
    }
    state.ResumeTiming();
  }
  auto quantile = [](std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
  };
  const double n = std::max(1, solved);
  state.counters["success"] = static_cast<double>(solved) / static_cast<double>(std::max<std::size_t>(1, wall.size()));
  state.counters["median_ms"] = quantile(wall, 0.5);
  state.counters["p95_ms"] = quantile(wall, 0.95);
  state.counters["cpu_median_ms"] = quantile(cpu, 0.5);
  state.counters["cpu_p95_ms"] = quantile(cpu, 0.95);
  state.counters["path_cost"] = cost_sum / n;
  state.counters["min_clearance_m"] = clearance_sum / n;
  state.counters["visib_cost"] = visibility_sum / n;
  state.counters["length_rad"] = length_sum / n;
  if (variant == kRrtConnectSimplified) g_simplified_length[cluttered ? 1 : 0] = length_sum / n;
  if (variant == kHeed || variant == kHeedTrrt) {
    state.counters["clear_kept_mean"] = clearance_ratio_sum / n;
    state.counters["clear_kept_worst"] = clearance_ratio_min;
    state.counters["visible_kept_mean"] = visible_ratio_sum / n;
    state.counters["visible_kept_worst"] = visible_ratio_min;
    if (g_simplified_length[cluttered ? 1 : 0] > 0)
      state.counters["len_vs_simplified"] = (length_sum / n) / g_simplified_length[cluttered ? 1 : 0];
  }
  state.SetLabel(std::string(variant_name(variant)) + (cluttered ? ", cluttered" : ", default scene"));
}
BENCHMARK(PlanWallAndHuman)
    ->Args({kRrtConnect, 0})->Args({kRrtConnectSimplified, 0})->Args({kBiTrrtDefaults, 0})->Args({kHeed, 0})
    ->Args({kRrtConnectSimplified, 1})->Args({kHeed, 1})
    ->Iterations(200)->Unit(benchmark::kMillisecond);
// T-RRT (unidirectional) with heed's settings, for the choice of BiTRRT: fewer seeds,
// it often runs into the 2 s budget.
BENCHMARK(PlanWallAndHuman)->Args({kHeedTrrt, 0})->Iterations(30)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// The 1 ms loop: one trajectory-executor step (Eq. 20 time scaling, the speed law and
// its shield on the joints' limits, quintic evaluation of 7 joints), beside the bare
// trajectory evaluation it wraps; the separation monitor's update with and without
// the executor's stop. Real soft-motion trajectories with the cell's motion limits
// (config/heed.json), sampled every 10 ms as the planner publishes them.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "heed/controller/separation_monitor.hpp"
#include "heed/controller/trajectory_executor.hpp"
#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/planner/soft_motion.hpp"

namespace {
namespace ctl = heed::controller;

struct Cell {
  heed::config::Config config = heed::config::Config::load_default();
  heed::model::RobotModel robot = heed::model::RobotModel::load_default();
  heed::model::ArmKinematics kinematics{robot};
  ctl::MotionLimits limits = ctl::MotionLimits::from_config(config, robot);
};

Cell& cell() {
  static Cell c;
  return c;
}

// A long move of every joint through two via points (it reaches the velocity bound).
ctl::SampledTrajectory long_move() {
  Cell& c = cell();
  heed::planner::SoftMotionInput in;
  in.start = {0, 0, 0, 0, 0, 0, 0};
  in.via = {{0.8, 0.6, -0.5, -1.0, 0.6, 0.5, -0.8}, {1.2, 0.2, -0.9, -0.4, 1.0, -0.3, 0.2}};
  in.goal = {1.6, 0.7, -1.2, -1.2, 1.4, 0.6, 1.2};
  const heed::model::JointVector v = c.robot.velocity_limits();
  heed::planner::set_limits(in, std::span<const double>(v.data(), static_cast<std::size_t>(v.size())),
                            c.config.number("motion.velocity_scale"), c.config.number("motion.acceleration_max"),
                            c.config.number("motion.jerk_max"));
  heed::planner::SoftMotionOutput out;
  (void)heed::planner::generate(in, out);
  return *ctl::SampledTrajectory::from_points(out.trajectory.sample(0.01));
}

// Baseline: evaluating the sampled trajectory at a time, no time scaling.
void BM_TrajectoryEvaluate(benchmark::State& state) {
  const auto traj = long_move();
  heed::msg::ArmVector q{}, qd{}, qdd{};
  double t = 0;
  for (auto _ : state) {
    traj.evaluate(t, q, qd, qdd);
    benchmark::DoNotOptimize(q);
    t += 0.001;
    if (t > traj.duration()) t = 0;
  }
}
BENCHMARK(BM_TrajectoryEvaluate);

// α = 1 throughout, the trajectory loaded again at its end: the cruising arm.
void BM_ExecutorStepCruise(benchmark::State& state) {
  const auto traj = long_move();
  ctl::TrajectoryExecutor ex(cell().limits, &cell().kinematics);
  ex.load(traj);
  for (auto _ : state) {
    auto out = ex.step(1.0, false, 0.001);
    benchmark::DoNotOptimize(out);
    if (out.finished) ex.load(traj);
  }
  state.counters["simulations/step"] =
      benchmark::Counter(static_cast<double>(ex.counters().simulations), benchmark::Counter::kAvgIterations);
  state.counters["simulated steps/step"] =
      benchmark::Counter(static_cast<double>(ex.counters().simulated_steps), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ExecutorStepCruise);

// α jumps in [−1, 1] every 200 ms.
void BM_ExecutorStepRandomAlpha(benchmark::State& state) {
  const auto traj = long_move();
  ctl::TrajectoryExecutor ex(cell().limits, &cell().kinematics);
  ex.load(traj);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> alpha(-1, 1);
  int i = 0;
  double a = 1;
  for (auto _ : state) {
    if (++i % 200 == 0) a = alpha(rng);
    auto out = ex.step(a, false, 0.001);
    benchmark::DoNotOptimize(out);
    if (out.finished) ex.load(traj);
  }
  state.counters["simulations/step"] =
      benchmark::Counter(static_cast<double>(ex.counters().simulations), benchmark::Counter::kAvgIterations);
  state.counters["simulated steps/step"] =
      benchmark::Counter(static_cast<double>(ex.counters().simulated_steps), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ExecutorStepRandomAlpha);

// The monitor on the α law's closed-form stop (no executor).
void BM_SeparationMonitor(benchmark::State& state) {
  ctl::SeparationMonitor m({});
  double s = 0.3;
  for (auto _ : state) {
    auto out = m.update({s, 1.0, 1.0, 0.8});
    benchmark::DoNotOptimize(out);
    s = s > 1.5 ? 0.3 : s + 0.001;
  }
}
BENCHMARK(BM_SeparationMonitor);

// The monitor given the executor's stop, as in the controller: one update per 10 ms
// attention tick, ten executor steps between (the time of both is counted).
void BM_SeparationMonitorWithExecutorPerTick(benchmark::State& state) {
  const auto traj = long_move();
  ctl::TrajectoryExecutor ex(cell().limits, &cell().kinematics);
  ex.load(traj);
  ctl::SeparationMonitor m({});
  double s = 0.3;
  for (auto _ : state) {
    for (int k = 0; k < 10; ++k)
      if (ex.step(1.0, false, 0.001).finished) ex.load(traj);
    ctl::SeparationInput in{s, 1.0, 1.0, ex.alpha_s(), &ex};
    auto out = m.update(in);
    benchmark::DoNotOptimize(out);
    s = s > 1.5 ? 0.3 : s + 0.001;
  }
}
BENCHMARK(BM_SeparationMonitorWithExecutorPerTick);
}  // namespace

BENCHMARK_MAIN();

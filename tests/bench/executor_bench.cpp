// The 1 ms loop: one trajectory-executor step (Eq. 20 time scaling, α_s filter,
// quintic evaluation of 7 joints), beside the bare trajectory evaluation it wraps.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "heed/controller/separation_monitor.hpp"
#include "heed/controller/trajectory_executor.hpp"

namespace {
heed::controller::SampledTrajectory make(double T) {
  std::vector<heed::msg::TrajectoryPoint> pts;
  for (int i = 0; i <= static_cast<int>(T / 0.01); ++i) {
    heed::msg::TrajectoryPoint p;
    p.time = i * 0.01;
    const double w = M_PI / T;
    for (int j = 0; j < 7; ++j) {
      p.position[j] = (1 - std::cos(w * p.time)) / 2;
      p.velocity[j] = w * std::sin(w * p.time) / 2;
      p.acceleration[j] = w * w * std::cos(w * p.time) / 2;
    }
    pts.push_back(p);
  }
  return *heed::controller::SampledTrajectory::from_points(std::move(pts));
}

// Baseline: evaluating the sampled trajectory at a time, no time scaling.
void BM_TrajectoryEvaluate(benchmark::State& state) {
  const auto traj = make(5.0);
  heed::msg::ArmVector q{}, qd{}, qdd{};
  double t = 0;
  for (auto _ : state) {
    traj.evaluate(t, q, qd, qdd);
    benchmark::DoNotOptimize(q);
    t += 0.001;
    if (t > 5.0) t = 0;
  }
}
BENCHMARK(BM_TrajectoryEvaluate);

void BM_ExecutorStep(benchmark::State& state) {
  heed::controller::TrajectoryExecutor ex({4.0, 40.0});
  ex.load(make(5.0));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> alpha(-1, 1);
  int i = 0;
  double a = 1;
  for (auto _ : state) {
    if (++i % 200 == 0) a = alpha(rng);
    auto out = ex.step(a, false, 0.001);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_ExecutorStep);

void BM_SeparationMonitor(benchmark::State& state) {
  heed::controller::SeparationMonitor m({});
  double s = 0.3;
  for (auto _ : state) {
    auto out = m.update({s, 1.0, 1.0, 0.8});
    benchmark::DoNotOptimize(out);
    s = s > 1.5 ? 0.3 : s + 0.001;
  }
}
BENCHMARK(BM_SeparationMonitor);
}  // namespace

BENCHMARK_MAIN();

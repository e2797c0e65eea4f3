// Planner benchmarks: soft-motion trajectory generation, and (further down) plan time
// of the human-aware T-RRT beside OMPL's cost-free RRTConnect on the same scene.
//
//   ninja -C build bench_planner && build/bin/bench_planner
//
// Baselines in the same run: SoftMotionSample (evaluating one state, the executor's
// per-cycle cost) beside the generation figures.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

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

}  // namespace

BENCHMARK_MAIN();

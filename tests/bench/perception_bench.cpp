// Perception benchmarks: each costmap query beside its baseline.
//
//   grid lookup (transform + trilinear)      vs  the direct computation (GIK / IK)
//   c_dist(h, r) with FCL, culled             vs  every link × capsule pair
//   Eq. 19 configuration cost (FK, 5 points × 3 maps)
//   one SpatialFacts update (2 humans + 10 objects; 4 + 20)
//   human reachability grid build at 2.5 cm (2 threads) and file load
//
// Run: build/bin/bench_perception [--benchmark_filter=...]
// The grids come from the cache (built on first use at the configured resolution).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>

#include "heed/core/config.hpp"
#include "heed/core/human_model.hpp"
#include "heed/perception/body_distance.hpp"
#include "heed/perception/configuration_cost.hpp"
#include "heed/perception/facts.hpp"
#include "heed/perception/grid_file.hpp"
#include "heed/perception/human_reach.hpp"
#include "heed/perception/skeleton_gate.hpp"

namespace hp = heed::perception;
using Eigen::Vector3d;

namespace {

const hp::Costmaps& maps() {
  static std::unique_ptr<hp::Costmaps> m = [] {
    auto loaded = hp::Costmaps::load(heed::config::Config::load_default(), {});
    if (!loaded.costmaps) {
      std::fprintf(stderr, "%s", loaded.message.c_str());
      std::abort();
    }
    return std::move(loaded.costmaps);
  }();
  return *m;
}

hp::HumanView human_at(double x, double y, double yaw) {
  static const heed::model::HumanModel model;
  const auto frames = model.compute(model.rest_posture({x, y, 0}, yaw));
  heed::msg::HumanSkeleton s;
  s.id = "h" + std::to_string(static_cast<int>(x * 10)) + std::to_string(static_cast<int>(y * 10));
  s.tracked = true;
  s.joints = heed::model::HumanModel::joints_message(frames);
  s.gaze = heed::geometry::to_msg(frames.gaze);
  hp::HumanView v;
  hp::view_from_skeleton(s, v);
  return v;
}

std::vector<Vector3d> random_points(int n, double extent, const Vector3d& centre) {
  std::mt19937 random(42);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Vector3d> p;
  for (int i = 0; i < n; ++i) p.push_back(centre + Vector3d(u(random), u(random), u(random)));
  return p;
}

// --- grid lookup vs direct --------------------------------------------------------

void BM_HumanReachGridLookup(benchmark::State& state) {
  const hp::Costmaps& m = maps();
  const hp::HumanView h = human_at(1.0, 0.0, M_PI);
  const auto points = random_points(4096, 0.8, h.shoulders[1].shoulder);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.human_reach_cost(h.shoulders[1], 1, points[i++ & 4095]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HumanReachGridLookup);

void BM_HumanReachDirectGik(benchmark::State& state) {  // the baseline the grid replaces
  const hp::Costmaps& m = maps();
  const auto points = random_points(256, 0.8, Vector3d::Zero());
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.human_reach().normalise(m.human_reach_sampler().sample(points[i++ & 255])));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HumanReachDirectGik);

void BM_RobotReachGridLookup(benchmark::State& state) {
  const hp::Costmaps& m = maps();
  const auto points = random_points(4096, 0.8, Vector3d(0, 0, 0.3));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(m.robot_reach_cost(points[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RobotReachGridLookup);

void BM_RobotReachDirectIk(benchmark::State& state) {
  const hp::Costmaps& m = maps();
  const auto points = random_points(256, 0.7, Vector3d(0, 0, 0.3));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(m.robot_reach().normalise(m.robot_reach_sampler().sample(points[i++ & 255])));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RobotReachDirectIk);

void BM_DistanceDirect(benchmark::State& state) {  // Eq. 1, computed: why there is no distance grid
  const hp::HumanView h = human_at(1.0, 0.0, M_PI);
  const hp::HumanSegment seg = h.segment(0.3);
  const auto points = random_points(4096, 1.5, h.pelvis);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(hp::human_distance(seg, points[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DistanceDirect);

void BM_VisibilityDirect(benchmark::State& state) {
  const hp::HumanView h = human_at(1.0, 0.0, M_PI);
  const auto points = random_points(4096, 1.5, h.pelvis);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(hp::visibility_cost(h.eyes, h.gaze, points[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VisibilityDirect);

// --- FCL ---------------------------------------------------------------------------

void fcl_distance(benchmark::State& state, bool cull) {
  const hp::Costmaps& m = maps();
  hp::BodyDistance distance(m.robot_model(), m.kinematics());
  std::vector<hp::HumanView> humans;
  std::mt19937 random(1);
  std::uniform_real_distribution<double> x(0.5, 1.5), y(-0.8, 0.8), yaw(-3.1, 3.1);
  for (int i = 0; i < 16; ++i) humans.push_back(human_at(x(random), y(random), yaw(random)));
  const auto q = m.kinematics().rest_posture();
  std::size_t i = 0;
  int queries = 0;
  for (auto _ : state) {
    const auto& body = humans[i++ & 15].body;
    const auto r = cull ? distance.distance(q, body) : distance.distance_all_pairs(q, body);
    queries += r.narrow_phase_queries;
    benchmark::DoNotOptimize(r.distance);
  }
  state.counters["fcl_calls_per_query"] = static_cast<double>(queries) / static_cast<double>(state.iterations());
  state.counters["capsules"] = static_cast<double>(humans[0].body.size());
  state.counters["robot_shapes"] = distance.robot_shape_count();
}
void BM_FclRobotHumanDistance(benchmark::State& state) { fcl_distance(state, true); }
void BM_FclRobotHumanDistanceAllPairs(benchmark::State& state) { fcl_distance(state, false); }
BENCHMARK(BM_FclRobotHumanDistance);
BENCHMARK(BM_FclRobotHumanDistanceAllPairs);

// --- Eq. 19 -----------------------------------------------------------------------

void BM_ConfigurationCost(benchmark::State& state) {
  const hp::Costmaps& m = maps();
  const hp::ConfigurationCost cost(m, {});
  const hp::HumanView h = human_at(1.0, 0.2, M_PI);
  std::mt19937 random(2);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<heed::model::JointVector> qs;
  for (int i = 0; i < 256; ++i) {
    heed::model::JointVector q = m.kinematics().rest_posture();
    for (int j = 0; j < 7; ++j) q[j] += u(random);
    qs.push_back(m.kinematics().clamp(q));
  }
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(cost.cost(qs[i++ & 255], std::span<const hp::HumanView>(&h, 1)));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ConfigurationCost);

// --- SpatialFacts ---------------------------------------------------------------------

void BM_SpatialFactsUpdate(benchmark::State& state) {
  const hp::Costmaps& m = maps();
  hp::FactsBuilder builder(m);
  const int n_humans = static_cast<int>(state.range(0)), n_objects = static_cast<int>(state.range(1));
  std::vector<hp::HumanView> humans;
  for (int i = 0; i < n_humans; ++i) humans.push_back(human_at(1.0 + 0.6 * i, -0.8 + 0.5 * i, M_PI));
  std::vector<hp::ObjectView> objects;
  for (int i = 0; i < n_objects; ++i) {
    hp::ObjectView o;
    o.id = "object_" + std::to_string(i);
    o.visible = true;
    o.pose.position = {0.3 + 0.03 * i, -0.3 + 0.05 * i, 0.05};
    objects.push_back(o);
  }
  objects[0].holder = humans[0].id + "/right";
  std::vector<hp::TargetView> targets(1);
  targets[0].id = "basket";
  targets[0].point = {0.3, -0.5, 0.2};
  hp::RobotView robot;
  robot.q = m.kinematics().rest_posture();
  heed::msg::SpatialFacts facts;
  for (auto _ : state) {
    builder.build(0, robot, humans, objects, targets, facts);
    benchmark::DoNotOptimize(facts.humans.data());
  }
}
BENCHMARK(BM_SpatialFactsUpdate)->Args({2, 10})->Args({4, 20});

// --- the skeleton gate ------------------------------------------------------------

// A tracked skeleton walking at 1 m/s along y, one frame every 33 ms.
heed::msg::HumanSkeleton walking_skeleton() {
  static const heed::model::HumanModel model;
  heed::msg::HumanSkeleton s;
  s.id = "bob";
  s.tracked = true;
  s.joints = heed::model::HumanModel::joints_message(model.compute(model.rest_posture({1.5, -1.0, 0}, M_PI)));
  return s;
}

// Frame k of that walk: every joint 3.3 cm further along y than in frame k-1.
void next_frame(const heed::msg::HumanSkeleton& start, std::int64_t k, heed::msg::HumanSkeleton& frame) {
  frame = start;
  frame.stamp_ns = k * 33'000'000;
  for (auto& j : frame.joints) j.position[1] += 0.033 * static_cast<double>(k);
}

// The gate on every joint of one frame, as perception and the controller run it.
void BM_SkeletonGate(benchmark::State& state) {
  hp::SkeletonGate gate(hp::TrackFilterOptions::from_config(heed::config::Config::load_default()));
  const heed::msg::HumanSkeleton start = walking_skeleton();
  heed::msg::HumanSkeleton frame;
  for (std::int64_t k = 0; auto _ : state) {
    next_frame(start, k++, frame);
    benchmark::DoNotOptimize(gate.apply(frame));
  }
}
BENCHMARK(BM_SkeletonGate);

// Baseline: the same frame made without the gate (the copy and the motion).
void BM_SkeletonFrameOnly(benchmark::State& state) {
  const heed::msg::HumanSkeleton start = walking_skeleton();
  heed::msg::HumanSkeleton frame;
  for (std::int64_t k = 0; auto _ : state) {
    next_frame(start, k++, frame);
    benchmark::DoNotOptimize(frame.joints.data());
  }
}
BENCHMARK(BM_SkeletonFrameOnly);

// --- offline grid: build and load -------------------------------------------------------

void BM_HumanReachGridBuild(benchmark::State& state) {
  const double resolution = static_cast<double>(state.range(0)) / 1000.0;
  std::string fingerprint;
  const auto sampler = hp::make_human_reach({}, 0.02, fingerprint);
  hp::ReachGrid grid;
  for (auto _ : state) {
    grid = hp::build_reach_grid(*sampler, hp::GridSpec::centred({0, 0, 0}, 1.0, resolution), 2);
    benchmark::DoNotOptimize(grid.reachable_nodes);
  }
  state.counters["nodes"] = static_cast<double>(grid.grid.spec().node_count());
  state.counters["reachable"] = static_cast<double>(grid.reachable_nodes);
  const auto file = std::filesystem::temp_directory_path() / "heed_bench_human_reach.grid";
  if (!hp::write_grid_file(file, "human_reach", "bench\n", grid.grid, grid.metadata()).ok()) state.SkipWithError("write");
}
BENCHMARK(BM_HumanReachGridBuild)->Arg(25)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_HumanReachGridLoad(benchmark::State& state) {
  const auto file = std::filesystem::temp_directory_path() / "heed_bench_human_reach.grid";
  if (!std::filesystem::exists(file)) {
    state.SkipWithError("run BM_HumanReachGridBuild first");
    return;
  }
  for (auto _ : state) {
    hp::GridFileContents c;
    const auto r = hp::read_grid_file(file, "human_reach", "bench\n", c);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(c.grid.values().data());
  }
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(file));
}
BENCHMARK(BM_HumanReachGridLoad)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Arm kinematics timings: FK of the tcp, the Jacobian, one DLS IK solve to
// a random reachable target (position only and full pose), beside the baseline of a
// plain Eigen FK of 7 hand-written transforms in the same program.
//
//   build/bin/bench_kinematics
//
// Targets are FK images of postures drawn uniformly within the joint limits (a fixed
// seed), cycled through; every IK starts from the rest posture. The human model's
// full-skeleton FK and hand GIK (perception's reachability grid calls it per cell)
// are timed too.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"

namespace {

using heed::model::ArmKinematics;
using heed::model::JointVector;
using heed::model::RobotModel;

struct Fixture {
  RobotModel model = RobotModel::load_default();
  ArmKinematics kin{model};
  std::vector<JointVector> postures;
  std::vector<Eigen::Isometry3d> targets;
  Fixture() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int n = 0; n < 1024; ++n) {
      JointVector q;
      for (int i = 0; i < heed::model::kArmDof; ++i)
        q[i] = kin.lower_limits()[i] + (kin.upper_limits()[i] - kin.lower_limits()[i]) * u(rng);
      postures.push_back(q);
      targets.push_back(kin.tcp_pose(q));
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// The baseline: the same arm as 7 hand-written Eigen transforms (offset along z, then
// a rotation about z or y), flange and tcp, with no model behind it.
Eigen::Isometry3d baseline_fk(const JointVector& q) {
  static const double offsets[7] = {0.11, 0.20, 0.20, 0.20, 0.20, 0.19, 0.0};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    t = t * Eigen::Translation3d(0, 0, offsets[i]) *
        Eigen::AngleAxisd(q[i], i % 2 == 0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY());
  }
  return t * Eigen::Translation3d(0, 0, 0.078 + 0.100);
}

void BM_BaselineFk7Transforms(benchmark::State& state) {
  const auto& f = fixture();
  std::size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(baseline_fk(f.postures[n++ & 1023]));
  }
}
BENCHMARK(BM_BaselineFk7Transforms);

void BM_TcpFk(benchmark::State& state) {
  const auto& f = fixture();
  std::size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.kin.tcp_pose(f.postures[n++ & 1023]));
  }
}
BENCHMARK(BM_TcpFk);

void BM_TcpJacobian(benchmark::State& state) {
  const auto& f = fixture();
  std::size_t n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.kin.tcp_jacobian(f.postures[n++ & 1023]));
  }
}
BENCHMARK(BM_TcpJacobian);

void BM_IkPositionRandomTarget(benchmark::State& state) {
  const auto& f = fixture();
  std::size_t n = 0;
  double iterations = 0, failures = 0;
  for (auto _ : state) {
    const auto r = f.kin.solve_position(f.targets[n++ & 1023].translation(), f.model.rest_posture());
    iterations += r.iterations;
    failures += r.converged ? 0 : 1;
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["failed"] = benchmark::Counter(failures, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_IkPositionRandomTarget);

void BM_IkPoseRandomTarget(benchmark::State& state) {
  const auto& f = fixture();
  std::size_t n = 0;
  double iterations = 0, failures = 0;
  for (auto _ : state) {
    const auto r = f.kin.solve_pose(f.targets[n++ & 1023], f.model.rest_posture());
    iterations += r.iterations;
    failures += r.converged ? 0 : 1;
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["failed"] = benchmark::Counter(failures, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_IkPoseRandomTarget);

struct HumanFixture {
  heed::model::HumanModel model;
  std::vector<heed::model::HumanPosture> postures;
  std::vector<Eigen::Vector3d> targets;
  HumanFixture() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int n = 0; n < 1024; ++n) {
      heed::model::HumanArmVector q;
      for (int i = 0; i < heed::model::kHumanArmDof; ++i)
        q[i] = model.arm_lower()[i] + (0.05 + 0.9 * u(rng)) * (model.arm_upper()[i] - model.arm_lower()[i]);
      heed::model::HumanPosture p = model.rest_posture(Eigen::Vector3d(u(rng), u(rng), 0), u(rng));
      p.arms[1] = q;
      postures.push_back(p);
      targets.push_back(model.hand_from_pelvis(heed::model::Side::Right, Eigen::Vector3d(0.3 * u(rng), 0.1, 0.1), q));
    }
  }
};

const HumanFixture& human_fixture() {
  static const HumanFixture f;
  return f;
}

void BM_HumanSkeletonFk(benchmark::State& state) {
  const auto& f = human_fixture();
  std::size_t n = 0;
  heed::model::HumanFrames frames;
  for (auto _ : state) {
    f.model.compute(f.postures[n++ & 1023], frames);
    benchmark::DoNotOptimize(frames);
  }
}
BENCHMARK(BM_HumanSkeletonFk);

void BM_HumanHandGikRandomTarget(benchmark::State& state) {
  const auto& f = human_fixture();
  std::size_t n = 0;
  double iterations = 0, failures = 0;
  for (auto _ : state) {
    const auto r = f.model.reach(heed::model::Side::Right, f.targets[n++ & 1023]);
    iterations += r.iterations;
    failures += r.converged ? 0 : 1;
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["failed"] = benchmark::Counter(failures, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_HumanHandGikRandomTarget);

}  // namespace

BENCHMARK_MAIN();

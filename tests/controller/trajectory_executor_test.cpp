// Time scaling (Eq. 20): τ follows α_s, α_s follows α with bounded derivatives, and
// the executed motion stays within the trajectory's bounds whatever α does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "heed/controller/trajectory_executor.hpp"

using heed::controller::AlphaLimits;
using heed::controller::MotionLimits;
using heed::controller::SampledTrajectory;
using heed::controller::TrajectoryExecutor;
using heed::msg::ArmVector;
using heed::msg::TrajectoryPoint;

namespace {
constexpr double kDt = 0.001;

// A rest-to-rest trajectory: every joint follows q = A·(1 − cos(π t / T)) / 2 scaled
// per joint, sampled every 10 ms (as the planner publishes it).
SampledTrajectory make_trajectory(double T = 2.0, double amplitude = 1.0) {
  std::vector<TrajectoryPoint> points;
  const int n = static_cast<int>(T / 0.01);
  for (int i = 0; i <= n; ++i) {
    TrajectoryPoint p;
    p.time = i * 0.01;
    const double w = M_PI / T;
    for (int j = 0; j < 7; ++j) {
      const double a = amplitude * (j + 1) / 7.0;
      p.position[j] = a * (1 - std::cos(w * p.time)) / 2;
      p.velocity[j] = a * w * std::sin(w * p.time) / 2;
      p.acceleration[j] = a * w * w * std::cos(w * p.time) / 2;
    }
    points.push_back(p);
  }
  auto t = SampledTrajectory::from_points(std::move(points));
  EXPECT_TRUE(t.ok()) << t.message();
  return *t;
}

// Joint limits far above the test trajectories' own: the α law's bounds govern.
MotionLimits wide_limits() {
  MotionLimits m;
  m.velocity_max.fill(100.0);
  m.acceleration_max = 1000.0;
  m.jerk_max = 1e5;
  m.alpha = AlphaLimits{4.0, 40.0};
  return m;
}

// The cell's limits (config/heed.json: acceleration 2 rad/s², jerk 10 rad/s³) with a
// velocity bound that the trajectory of make_trajectory(T, 1) reaches at joint 7.
MotionLimits tight_limits(double T) {
  MotionLimits m;
  m.velocity_max.fill(M_PI / T / 2 * 1.0001);
  m.acceleration_max = 2.0;
  m.jerk_max = 10.0;
  m.alpha = AlphaLimits{4.0, 40.0};
  return m;
}

double max_abs(const ArmVector& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}
}  // namespace

TEST(SampledTrajectory, InterpolatesBetweenSamplesContinuously) {
  const auto traj = make_trajectory(2.0, 1.0);
  ArmVector q{}, qd{}, qdd{};
  traj.evaluate(1.005, q, qd, qdd);  // between two samples
  const double w = M_PI / 2.0;
  EXPECT_NEAR(q[6], (1 - std::cos(w * 1.005)) / 2, 1e-7);
  EXPECT_NEAR(qd[6], w * std::sin(w * 1.005) / 2, 1e-5);
  EXPECT_NEAR(qdd[6], w * w * std::cos(w * 1.005) / 2, 1e-3);
  traj.evaluate(-1.0, q, qd, qdd);
  EXPECT_DOUBLE_EQ(q[6], 0.0);
  traj.evaluate(99.0, q, qd, qdd);
  EXPECT_NEAR(q[6], 1.0, 1e-12);
}

TEST(SampledTrajectory, BadSamplesAreRefusedWithTheReason) {
  const auto none = SampledTrajectory::from_points({});
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.message().find("at least 2"), std::string::npos) << none.message();
  std::vector<TrajectoryPoint> pts(3);
  pts[1].time = 0.1;
  pts[2].time = 0.1;
  const auto same_time = SampledTrajectory::from_points(pts);
  EXPECT_FALSE(same_time.ok());
  EXPECT_NE(same_time.message().find("sample 2"), std::string::npos) << same_time.message();
  pts[2].time = 0.2;
  pts[1].position[3] = NAN;
  const auto not_finite = SampledTrajectory::from_points(pts);
  EXPECT_FALSE(not_finite.ok());
  EXPECT_NE(not_finite.message().find("joint 4"), std::string::npos) << not_finite.message();
}

TEST(TrajectoryExecutor, FullSpeedFollowsTheTrajectoryInRealTime) {
  TrajectoryExecutor ex(wide_limits());
  ex.load(make_trajectory());
  // Start with α_s already at 1 (no human around: α_s = 1, τ(t) = t).
  heed::controller::ExecutorOutput out;
  for (int i = 0; i < 1000; ++i) out = ex.step(1.0, false, kDt);
  // After ramp-up α_s = 1 and τ advances by exactly dt per step.
  EXPECT_DOUBLE_EQ(out.alpha_s, 1.0);
  const double tau = out.tau;
  out = ex.step(1.0, false, kDt);
  EXPECT_NEAR(out.tau - tau, kDt, 1e-12);
  ArmVector q{}, qd{}, qdd{};
  ex.trajectory().evaluate(out.tau, q, qd, qdd);
  EXPECT_NEAR(out.position[3], q[3], 1e-12);
  EXPECT_NEAR(out.velocity[3], qd[3], 1e-12);
}

TEST(TrajectoryExecutor, VelocityAloneMatchesTheFullEvaluation) {
  const auto traj = make_trajectory(2.0, 1.0);
  ArmVector q{}, qd{}, qdd{}, v{};
  std::size_t segment = 0;
  for (double t : {0.0, 0.0031, 0.5, 1.2345, 1.2346, 0.7, 1.999, 2.0, 2.5}) {
    traj.evaluate(t, q, qd, qdd);
    traj.velocity(t, v, segment);
    for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(v[j], qd[j]) << "t " << t << " joint " << j;
  }
}

TEST(TrajectoryExecutor, AlphaZeroStopsWithinTheRateAndAccelerationBounds) {
  const MotionLimits limits = wide_limits();
  TrajectoryExecutor ex(limits);
  ex.load(make_trajectory(4.0));
  for (int i = 0; i < 500; ++i) ex.step(1.0, false, kDt);
  ASSERT_DOUBLE_EQ(ex.alpha_s(), 1.0);
  const AlphaLimits law = ex.effective_alpha_limits();
  EXPECT_LE(law.rate_max, limits.alpha.rate_max);
  EXPECT_LE(law.accel_max, limits.alpha.accel_max);
  const auto predicted = ex.stop_profile(ex.alpha_s());
  double previous_alpha = ex.alpha_s(), previous_rate = 0, previous_tau = ex.tau();
  int steps_to_stop = -1;
  for (int i = 0; i < 1000; ++i) {
    const auto out = ex.step(0.0, false, kDt);
    const double rate = (out.alpha_s - previous_alpha) / kDt;
    EXPECT_LE(std::abs(rate), law.rate_max + 1e-9) << "step " << i;
    // The step that lands on 0 cancels a rate of at most U·dt at once: 2·U there.
    EXPECT_LE(std::abs(rate - previous_rate) / kDt, 2 * law.accel_max * (1 + 1e-6)) << "step " << i;
    EXPECT_GE(out.tau, previous_tau) << "stopping must never move backwards";
    EXPECT_GE(out.alpha_s, 0.0) << "no overshoot below 0";
    previous_alpha = out.alpha_s;
    previous_rate = rate;
    previous_tau = out.tau;
    if (out.at_rest && steps_to_stop < 0) steps_to_stop = i + 1;
  }
  // From α_s = 1 with rate ≤ 0.95·4/s and acceleration ≤ 0.95·40/s² (the law's 5 %
  // margin): 0.1 s to reach full rate, about 0.37 s in all; as predicted.
  ASSERT_GT(steps_to_stop, 0);
  EXPECT_NEAR(steps_to_stop * kDt, 0.37, 0.02);
  EXPECT_NEAR(predicted.time_s, steps_to_stop * kDt, 1.5 * kDt);
  EXPECT_EQ(max_abs(ex.step(0.0, false, kDt).velocity), 0.0);
}

TEST(TrajectoryExecutor, TheSpeedLawFollowsWhatTheJointsAllow) {
  // Joint 7 peaks at v = π/(2T) = 0.39 rad/s: the law's rate is a_max / v_peak, its
  // acceleration j_max / v_peak (both × 0.95), below the α bounds 4 and 40.
  const double T = 4.0;
  TrajectoryExecutor ex(tight_limits(T));
  ex.load(make_trajectory(T));
  const double v_peak = M_PI / T / 2;
  EXPECT_NEAR(ex.effective_alpha_limits().rate_max, 0.95 * std::min(4.0, 2.0 / v_peak), 1e-3);
  EXPECT_NEAR(ex.effective_alpha_limits().accel_max, 0.95 * std::min(40.0, 10.0 / v_peak), 1e-2);
}

TEST(TrajectoryExecutor, EmergencyStopOverridesAlphaInTheSameStep) {
  TrajectoryExecutor ex(wide_limits());
  ex.load(make_trajectory(4.0));
  for (int i = 0; i < 500; ++i) ex.step(1.0, false, kDt);
  const double before = ex.alpha_s();
  const auto out = ex.step(1.0, true, kDt);
  EXPECT_LT(out.alpha_s, before) << "AVOID's stop must act in the step it arrives";
}

TEST(TrajectoryExecutor, NegativeAlphaRunsBackButNeverBeforeTheStart) {
  TrajectoryExecutor ex(wide_limits());
  ex.load(make_trajectory(2.0));
  for (int i = 0; i < 600; ++i) ex.step(1.0, false, kDt);
  const double forward = ex.tau();
  double tau = forward;
  bool went_back = false;
  for (int i = 0; i < 3000; ++i) {
    const auto out = ex.step(-1.0, false, kDt);
    if (out.tau < tau) went_back = true;
    EXPECT_GE(out.tau, 0.0);
    tau = out.tau;
  }
  EXPECT_TRUE(went_back);
  EXPECT_DOUBLE_EQ(tau, 0.0);
  const auto out = ex.step(-1.0, false, kDt);
  EXPECT_EQ(max_abs(out.velocity), 0.0) << "clamped at the start: at rest";
  EXPECT_DOUBLE_EQ(out.position[6], 0.0);
}

TEST(TrajectoryExecutor, FinishesAtTheEndAtRest) {
  TrajectoryExecutor ex(wide_limits());
  ex.load(make_trajectory(1.0));
  heed::controller::ExecutorOutput out;
  for (int i = 0; i < 2000; ++i) out = ex.step(1.0, false, kDt);
  EXPECT_TRUE(out.finished);
  EXPECT_DOUBLE_EQ(out.progress, 1.0);
  EXPECT_EQ(max_abs(out.velocity), 0.0);
  EXPECT_NEAR(out.position[6], 1.0, 1e-12);
}

TEST(TrajectoryExecutor, StopSmoothlyDeceleratesThenHolds) {
  const double T = 4.0;
  const MotionLimits limits = tight_limits(T);
  TrajectoryExecutor ex(limits);
  ex.load(make_trajectory(T));
  for (int i = 0; i < 2000; ++i) ex.step(1.0, false, kDt);
  ArmVector previous = ex.step(1.0, false, kDt).velocity;
  ASSERT_GT(max_abs(previous), 0.35);
  ex.stop_smoothly();
  EXPECT_TRUE(ex.stopping());
  int steps = 0;
  heed::controller::ExecutorOutput out;
  while (!ex.trajectory().empty() && steps < 5000) {
    out = ex.step(1.0, false, kDt);  // α = 1 is ignored while stopping
    for (int j = 0; j < 7; ++j)
      ASSERT_LE(std::abs(out.velocity[j] - previous[j]), limits.acceleration_max * kDt * (1 + 1e-6)) << "step " << steps;
    previous = out.velocity;
    ++steps;
  }
  ASSERT_TRUE(ex.trajectory().empty());
  EXPECT_GT(steps, 50) << "a stop within the limits takes time, not one step";
  const auto held = ex.step(1.0, false, kDt);
  EXPECT_EQ(held.position, out.position) << "holds where it came to rest";
  EXPECT_EQ(max_abs(held.velocity), 0.0);
}

TEST(TrajectoryExecutor, ALoadWhileMovingWaitsForTheStop) {
  const double T = 4.0;
  TrajectoryExecutor ex(tight_limits(T));
  ex.load(make_trajectory(T));
  for (int i = 0; i < 2000; ++i) ex.step(1.0, false, kDt);
  const double tau_before = ex.tau();
  ex.load(make_trajectory(2.0, 0.5));
  EXPECT_DOUBLE_EQ(ex.trajectory().duration(), T) << "the moving trajectory stays until it has stopped";
  int steps = 0;
  while (ex.trajectory().duration() == T && steps < 5000) {
    ex.step(1.0, false, kDt);
    ++steps;
  }
  EXPECT_DOUBLE_EQ(ex.trajectory().duration(), 2.0);
  EXPECT_GT(steps, 50);
  EXPECT_GT(tau_before, 1.0);
  EXPECT_DOUBLE_EQ(ex.tau(), 0.0);
}

// Property: whatever α does (random jumps in [−1, 1], random stops), the command
// stream's finite differences stay within the joint limits. (Soft-motion trajectories:
// motion_limits_properties.cpp.)
TEST(TrajectoryExecutor, RandomAlphaKeepsTheCommandStreamWithinTheLimits) {
  const char* env = std::getenv("HEED_PROPERTY_SEED");
  const unsigned seed = env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : std::random_device{}();
  const char* count_env = std::getenv("HEED_PROPERTY_COUNT");
  const int runs = count_env ? std::atoi(count_env) : 6;
  std::printf("seed %u (HEED_PROPERTY_SEED to replay), %d runs\n", seed, runs);
  std::mt19937 rng(seed);
  const double T = 2.0;
  const MotionLimits limits = tight_limits(T);
  const double tolerance = 1 + 1e-6;
  for (int run = 0; run < runs; ++run) {
    TrajectoryExecutor ex(limits);
    ex.load(make_trajectory(T, 1.0));
    std::uniform_real_distribution<double> alpha_dist(-1.0, 1.0);
    std::uniform_int_distribution<int> hold(1, 300);
    double alpha = 1.0;
    int left = 0;
    ArmVector v1{}, v2{};
    for (int i = 0; i < 5000; ++i) {
      if (--left <= 0) {
        alpha = alpha_dist(rng);
        left = hold(rng);
      }
      const bool stop = (i % 997) < 20;
      const auto out = ex.step(alpha, stop, kDt);
      ASSERT_GE(out.tau, 0.0);
      ASSERT_LE(out.tau, T);
      for (int j = 0; j < 7; ++j) {
        ASSERT_LE(std::abs(out.velocity[j]), limits.velocity_max[j] * tolerance)
            << "seed " << seed << " run " << run << " step " << i << " joint " << j;
        ASSERT_LE(std::abs(out.velocity[j] - v1[j]) / kDt, limits.acceleration_max * tolerance)
            << "seed " << seed << " run " << run << " step " << i << " joint " << j;
        if (i >= 2) {
          ASSERT_LE(std::abs(out.velocity[j] - 2 * v1[j] + v2[j]) / (kDt * kDt), limits.jerk_max * tolerance)
              << "seed " << seed << " run " << run << " step " << i << " joint " << j;
        }
      }
      v2 = v1;
      v1 = out.velocity;
    }
  }
}

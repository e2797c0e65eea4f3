// Time scaling (Eq. 20): τ follows α_s, α_s follows α with bounded derivatives, and
// the executed motion stays within the trajectory's bounds whatever α does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "heed/controller/trajectory_executor.hpp"

using heed::controller::AlphaFilter;
using heed::controller::AlphaLimits;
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
  std::string error;
  auto t = SampledTrajectory::from_points(std::move(points), &error);
  EXPECT_TRUE(t.has_value()) << error;
  return *t;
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
  std::string error;
  EXPECT_FALSE(SampledTrajectory::from_points({}, &error));
  EXPECT_NE(error.find("at least 2"), std::string::npos);
  std::vector<TrajectoryPoint> pts(3);
  pts[1].time = 0.1;
  pts[2].time = 0.1;
  EXPECT_FALSE(SampledTrajectory::from_points(pts, &error));
  EXPECT_NE(error.find("sample 2"), std::string::npos) << error;
  pts[2].time = 0.2;
  pts[1].position[3] = NAN;
  EXPECT_FALSE(SampledTrajectory::from_points(pts, &error));
  EXPECT_NE(error.find("joint 4"), std::string::npos) << error;
}

TEST(TrajectoryExecutor, FullSpeedFollowsTheTrajectoryInRealTime) {
  TrajectoryExecutor ex(AlphaLimits{4.0, 40.0});
  ex.load(make_trajectory());
  // Start with α_s already at 1 (no human around: α_s = 1, τ(t) = t).
  heed::controller::ExecutorOutput out;
  AlphaFilter warm(AlphaLimits{4.0, 40.0}, 0.0);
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

TEST(TrajectoryExecutor, AlphaZeroStopsWithinTheRateAndAccelerationBounds) {
  const AlphaLimits limits{4.0, 40.0};
  TrajectoryExecutor ex(limits);
  ex.load(make_trajectory(4.0));
  for (int i = 0; i < 500; ++i) ex.step(1.0, false, kDt);
  ASSERT_DOUBLE_EQ(ex.alpha_s(), 1.0);
  double previous_alpha = ex.alpha_s(), previous_rate = 0, previous_tau = ex.tau();
  int steps_to_stop = -1;
  for (int i = 0; i < 1000; ++i) {
    const auto out = ex.step(0.0, false, kDt);
    const double rate = (out.alpha_s - previous_alpha) / kDt;
    EXPECT_LE(std::abs(rate), limits.rate_max + 1e-9) << "step " << i;
    EXPECT_LE(std::abs(rate - previous_rate) / kDt, 1.0 * limits.accel_max + 1e-6) << "step " << i;
    EXPECT_GE(out.tau, previous_tau) << "stopping must never move backwards";
    EXPECT_GE(out.alpha_s, 0.0) << "no overshoot below 0";
    previous_alpha = out.alpha_s;
    previous_rate = rate;
    previous_tau = out.tau;
    if (out.at_rest && steps_to_stop < 0) steps_to_stop = i + 1;
  }
  // From α_s = 1 with rate ≤ 4/s and acceleration ≤ 40/s²: 0.1 s to reach full rate,
  // about 0.35 s in all.
  ASSERT_GT(steps_to_stop, 0);
  EXPECT_NEAR(steps_to_stop * kDt, 0.35, 0.02);
  EXPECT_EQ(max_abs(ex.step(0.0, false, kDt).velocity), 0.0);
}

TEST(TrajectoryExecutor, EmergencyStopOverridesAlphaInTheSameStep) {
  TrajectoryExecutor ex(AlphaLimits{4.0, 40.0});
  ex.load(make_trajectory(4.0));
  for (int i = 0; i < 500; ++i) ex.step(1.0, false, kDt);
  const double before = ex.alpha_s();
  const auto out = ex.step(1.0, true, kDt);
  EXPECT_LT(out.alpha_s, before) << "AVOID's stop must act in the step it arrives";
}

TEST(TrajectoryExecutor, NegativeAlphaRunsBackButNeverBeforeTheStart) {
  TrajectoryExecutor ex(AlphaLimits{4.0, 40.0});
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
  TrajectoryExecutor ex(AlphaLimits{4.0, 40.0});
  ex.load(make_trajectory(1.0));
  heed::controller::ExecutorOutput out;
  for (int i = 0; i < 2000; ++i) out = ex.step(1.0, false, kDt);
  EXPECT_TRUE(out.finished);
  EXPECT_DOUBLE_EQ(out.progress, 1.0);
  EXPECT_EQ(max_abs(out.velocity), 0.0);
  EXPECT_NEAR(out.position[6], 1.0, 1e-12);
}

// Property: whatever α does (random jumps in [−1, 1], random stops), the executed
// velocity stays within the trajectory's own peak velocity, and the executed
// acceleration within |TR''|max + |TR'|max·rate_max.
TEST(TrajectoryExecutor, RandomAlphaKeepsExecutedMotionBounded) {
  const char* env = std::getenv("HEED_PROPERTY_SEED");
  const unsigned seed = env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : std::random_device{}();
  const char* count_env = std::getenv("HEED_PROPERTY_COUNT");
  const int runs = count_env ? std::atoi(count_env) : 20;
  std::printf("seed %u (HEED_PROPERTY_SEED to replay), %d runs\n", seed, runs);
  std::mt19937 rng(seed);
  const AlphaLimits limits{4.0, 40.0};
  const double T = 2.0, amplitude = 1.0, w = M_PI / T;
  const double v_peak = amplitude * w / 2, a_peak = amplitude * w * w / 2;
  for (int run = 0; run < runs; ++run) {
    TrajectoryExecutor ex(limits);
    ex.load(make_trajectory(T, amplitude));
    std::uniform_real_distribution<double> alpha_dist(-1.0, 1.0);
    std::uniform_int_distribution<int> hold(1, 300);
    double alpha = 1.0;
    int left = 0;
    ArmVector previous_velocity{};
    for (int i = 0; i < 5000; ++i) {
      if (--left <= 0) {
        alpha = alpha_dist(rng);
        left = hold(rng);
      }
      const bool stop = (i % 997) < 20;
      const auto out = ex.step(alpha, stop, kDt);
      ASSERT_LE(max_abs(out.velocity), v_peak + 1e-9) << "seed " << seed << " run " << run << " step " << i;
      ASSERT_LE(max_abs(out.acceleration), a_peak + v_peak * limits.rate_max + 1e-6)
          << "seed " << seed << " run " << run << " step " << i;
      ASSERT_GE(out.tau, 0.0);
      ASSERT_LE(out.tau, T);
      // Velocity continuity: the change per step is bounded by the acceleration bound.
      for (int j = 0; j < 7; ++j)
        ASSERT_LE(std::abs(out.velocity[j] - previous_velocity[j]),
                  (a_peak + v_peak * limits.rate_max) * kDt + 1e-9)
            << "seed " << seed << " run " << run << " step " << i << " joint " << j;
      previous_velocity = out.velocity;
    }
  }
}

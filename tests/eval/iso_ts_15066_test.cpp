// The judge's ISO/TS 15066 formulas (heed/eval/iso_ts_15066.hpp): worked examples
// computed by hand, the stop checked against a simulation of the bounded profile, and
// agreement with the controller's own, separately written, separation monitor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "heed/controller/separation_monitor.hpp"
#include "heed/eval/iso_ts_15066.hpp"

using namespace heed;

TEST(IsoTs15066, StopFromFullSpeedHoldsTheRateBound) {
  // rate 4 /s, acceleration 40 /s²: two ramps of 0.1 s lose 0.4, the rest at 4 /s.
  const auto s = eval::iso::stop(1.0, 4.0, 40.0);
  EXPECT_NEAR(s.time_s, 1.0 / 4.0 + 4.0 / 40.0, 1e-12);  // 0.35 s
  EXPECT_NEAR(s.travel, 0.5 * 1.0 * 0.35, 1e-12);
}

TEST(IsoTs15066, ShortStopNeverReachesTheRateBound) {
  // 0.1 < r²/a = 0.4: a triangle with peak rate √(a·s) = 2 /s.
  const auto s = eval::iso::stop(0.1, 4.0, 40.0);
  EXPECT_NEAR(s.time_s, 2.0 * std::sqrt(0.1 / 40.0), 1e-12);  // 0.1 s
  EXPECT_NEAR(s.travel, 0.005, 1e-12);
  EXPECT_EQ(eval::iso::stop(0.0, 4.0, 40.0).time_s, 0.0);
}

TEST(IsoTs15066, StopMatchesASimulatedBoundedProfile) {
  for (const double s0 : {0.05, 0.4, 0.7, 1.0}) {
    // Decelerate at the bounds, switching to braking the rate when it must.
    const double r = 3.0, a = 25.0, dt = 1e-6;
    double s = s0, rate = 0, t = 0, travel = 0;
    while (s > 0 && t < 5) {
      const double brake = rate * rate / (2 * a);  // scale lost bringing the rate back to 0
      const double accel = s <= brake ? a : (rate > -r ? -a : 0.0);
      rate = std::clamp(rate + accel * dt, -r, 0.0);
      travel += s * dt;
      s += rate * dt;
      t += dt;
    }
    const auto stop = eval::iso::stop(s0, r, a);
    EXPECT_NEAR(stop.time_s, t, 2e-3) << "from " << s0;
    EXPECT_NEAR(stop.travel, travel, 2e-3) << "from " << s0;
  }
}

TEST(IsoTs15066, ProtectiveSeparationWorkedExample) {
  eval::iso::SeparationTerms t;
  t.human_speed_mps = 1.6;          // ISO 13855's walking speed
  t.robot_full_speed_mps = 0.5;
  t.scale = 1.0;
  t.reaction_time_s = 0.11;
  t.rate_max = 4.0;
  t.accel_max = 40.0;               // T_s = 0.35 s, ∫s dt = 0.175 s
  t.intrusion_m = 0.1;
  t.sensor_uncertainty_m = 0.05;
  t.robot_uncertainty_m = 0.05;
  // S_h = 1.6·(0.11 + 0.35) = 0.736, S_r = 0.5·0.11 = 0.055, S_s = 0.5·0.175 = 0.0875.
  EXPECT_NEAR(eval::iso::protective_separation(t), 0.736 + 0.055 + 0.0875 + 0.2, 1e-12);
  // A stopped robot: the person's approach during the reaction, and the constants.
  t.scale = 0.0;
  EXPECT_NEAR(eval::iso::protective_separation(t), 1.6 * 0.11 + 0.2, 1e-12);
  // Half speed: S_r halves; the stop from 0.5 takes 0.5/4 + 0.1 = 0.225 s, covering 0.05625.
  t.scale = 0.5;
  EXPECT_NEAR(eval::iso::protective_separation(t), 1.6 * (0.11 + 0.225) + 0.5 * 0.5 * 0.11 + 0.5 * 0.05625 + 0.2, 1e-12);
}

TEST(IsoTs15066, SpeedTowardCountsOnlyTheApproach) {
  using V = Eigen::Vector3d;
  EXPECT_NEAR(eval::iso::speed_toward(V(0, 0, 0), V(1, 1, 0), V(2, 0, 0)), 1.0, 1e-12);
  EXPECT_EQ(eval::iso::speed_toward(V(0, 0, 0), V(-1, 0, 0), V(2, 0, 0)), 0.0);
  EXPECT_NEAR(eval::iso::speed_toward(V(1, 1, 1), V(0, 3, 4), V(1, 1, 1)), 5.0, 1e-12);
}

// The judge and the controller's monitor are written apart; they must agree on S_p.
TEST(IsoTs15066, AgreesWithTheControllerMonitor) {
  const char* env = std::getenv("HEED_TEST_SEED");
  const unsigned seed = env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : 20261218u;
  std::printf("HEED_TEST_SEED=%u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    controller::SeparationParameters p;
    p.reaction_time_s = 0.05 + 0.2 * u(rng);
    p.tick_s = 0.01;
    p.sensor_uncertainty_m = 0.1 * u(rng);
    p.intrusion_m = 0.2 * u(rng);
    p.min_separation_m = 0.1 * u(rng);
    p.alpha = controller::AlphaLimits{1.0 + 5.0 * u(rng), 10.0 + 50.0 * u(rng)};
    p.human_speed_min_mps = u(rng) < 0.5 ? 0.0 : 1.6;
    const controller::SeparationMonitor monitor(p);
    const controller::SeparationInput in{1.0, 2.0 * u(rng), 1.5 * u(rng), 0.0};
    const double scale = u(rng);
    eval::iso::SeparationTerms t;
    t.human_speed_mps = std::max(in.human_speed_toward, p.human_speed_min_mps);
    t.robot_full_speed_mps = in.robot_speed_full;
    t.scale = scale;
    t.reaction_time_s = p.reaction_time_s + p.tick_s;
    t.rate_max = p.alpha.rate_max;
    t.accel_max = p.alpha.accel_max;
    t.intrusion_m = p.intrusion_m;
    t.sensor_uncertainty_m = p.sensor_uncertainty_m;
    t.robot_uncertainty_m = p.min_separation_m;
    ASSERT_NEAR(eval::iso::protective_separation(t), monitor.protective_distance(in, scale), 1e-9)
        << "case " << i << " of seed " << seed;
  }
}

// SPEC §7: the arm must be able to stop before the separation falls below the
// protective separation distance.
#include <gtest/gtest.h>

#include <cmath>

#include "heed/controller/separation_monitor.hpp"
#include "heed/core/config.hpp"

using namespace heed::controller;

namespace {
SeparationParameters params() {
  SeparationParameters p;
  p.enabled = true;
  p.reaction_time_s = 0.1;
  p.tick_s = 0.01;
  p.sensor_uncertainty_m = 0.05;
  p.intrusion_m = 0.1;
  p.min_separation_m = 0.05;
  p.alpha = {4.0, 40.0};
  return p;
}

// The stop profile by brute force: the executor's own filter, stepped at 1 µs.
StopProfile simulated_stop(double alpha, AlphaLimits limits) {
  AlphaFilter f(limits, alpha);
  StopProfile s;
  const double dt = 1e-6;
  while (f.value() > 0.0 || f.rate() != 0.0) {
    s.tau_advance += f.value() * dt;
    f.update(0.0, dt);
    s.time_s += dt;
    if (s.time_s > 10) break;
  }
  return s;
}
}  // namespace

TEST(SeparationMonitor, StopProfileMatchesTheExecutorsFilter) {
  for (double alpha : {1.0, 0.5, 0.3, 0.1, 0.01}) {
    const auto closed = stop_profile(alpha, {4.0, 40.0});
    const auto sim = simulated_stop(alpha, {4.0, 40.0});
    EXPECT_NEAR(closed.time_s, sim.time_s, 2e-3) << "alpha " << alpha;
    EXPECT_NEAR(closed.tau_advance, sim.tau_advance, 1e-3) << "alpha " << alpha;
  }
  EXPECT_DOUBLE_EQ(stop_profile(0.0, {4.0, 40.0}).time_s, 0.0);
}

TEST(SeparationMonitor, StillHumanFarAwayAllowsFullSpeed) {
  SeparationMonitor m(params());
  const auto out = m.update({2.0, 0.0, 1.0, 1.0});
  EXPECT_DOUBLE_EQ(out.alpha_cap, 1.0);
  EXPECT_FALSE(out.protective_stop);
}

TEST(SeparationMonitor, ProtectiveDistanceAddsTheIsoTerms) {
  SeparationMonitor m(params());
  // Human approaching at 1.6 m/s, robot at 1 m/s: S_p = v_h(T_r + T_s) + v_r T_r + S_s + C + Z_d + min.
  const SeparationInput in{10.0, 1.6, 1.0, 1.0};
  const auto stop = stop_profile(1.0, {4.0, 40.0});
  const double expected = 1.6 * (0.11 + stop.time_s) + 1.0 * 0.11 + 1.0 * stop.tau_advance + 0.1 + 0.05 + 0.05;
  EXPECT_NEAR(m.protective_distance(in, 1.0), expected, 1e-12);
  // 0.35 s to stop from full speed under the default α bounds.
  EXPECT_NEAR(stop.time_s, 0.35, 1e-9);
}

TEST(SeparationMonitor, ApproachingHumanSlowsTheArmBeforeStoppingIt) {
  SeparationMonitor m(params());
  double previous = 1.0;
  bool slowed = false;
  for (double separation = 1.5; separation > 0.0; separation -= 0.05) {
    const auto out = m.update({separation, 1.0, 1.0, previous});
    EXPECT_LE(out.alpha_cap, previous + 1e-12) << "the cap must not rise as the human closes in";
    if (out.alpha_cap > 0 && out.alpha_cap < 1) slowed = true;
    previous = out.alpha_cap;
  }
  EXPECT_TRUE(slowed) << "expected a band of reduced speed before the stop";
  EXPECT_DOUBLE_EQ(previous, 0.0);
}

TEST(SeparationMonitor, StopsWhenTheSeparationIsBelowTheStillDistance) {
  SeparationMonitor m(params());
  // Below C + Z_d + min separation even a still robot is too close.
  const auto out = m.update({0.15, 0.0, 0.0, 0.0});
  EXPECT_TRUE(out.protective_stop);
  EXPECT_DOUBLE_EQ(out.alpha_cap, 0.0);
}

TEST(SeparationMonitor, TheCapIsTheLargestSafeSpeed) {
  SeparationMonitor m(params());
  const SeparationInput in{0.6, 0.8, 1.2, 1.0};
  const auto out = m.update(in);
  ASSERT_GT(out.alpha_cap, 0.0);
  ASSERT_LT(out.alpha_cap, 1.0);
  EXPECT_LE(m.protective_distance(in, out.alpha_cap), in.separation_m + 1e-9);
  EXPECT_GT(m.protective_distance(in, out.alpha_cap + 1e-3), in.separation_m);
}

TEST(SeparationMonitor, SwitchedOffReproducesThePaper) {
  auto p = params();
  p.enabled = false;
  SeparationMonitor m(p);
  EXPECT_DOUBLE_EQ(m.update({0.05, 3.0, 2.0, 1.0}).alpha_cap, 1.0);
}

TEST(SeparationMonitor, ParametersComeFromTheConfigurationFile) {
  const auto c = heed::config::Config::load_default();
  const auto p = SeparationParameters::from_config(c);
  EXPECT_TRUE(p.enabled);
  EXPECT_DOUBLE_EQ(p.tick_s, c.number("clock.attention_tick_s"));
  EXPECT_DOUBLE_EQ(p.alpha.rate_max, c.number("motion.alpha_rate_max"));
}

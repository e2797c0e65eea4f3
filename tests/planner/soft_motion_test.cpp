// Soft-motion trajectories: bounds, synchronisation, rest at both ends, via points,
// blending vs stopping, τ evaluation, optimality against the closed-form double-S,
// validation messages and the collision fallback.
//
// Randomised tests print their seed; HEED_TEST_SEED fixes it and HEED_TEST_COUNT sets
// how many random trajectories each property test draws (default 200).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>

#include "heed/planner/soft_motion.hpp"
#include "../lib/test_seed.hpp"

namespace heed::planner {
namespace {

// A new seed each run unless HEED_TEST_SEED replays one; the seed is printed.
unsigned test_seed(const char* who) {
  return static_cast<unsigned>(heed::test::seed(
      static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count() & 0x7fffffff), who));
}

int test_count() { return heed::test::count(200); }

struct RandomCase {
  SoftMotionInput input;
};

SoftMotionInput random_input(std::mt19937& rng, int dofs, int vias, bool uniform_limits) {
  std::uniform_real_distribution<double> pos(-2.5, 2.5);
  std::uniform_real_distribution<double> vel(0.2, 2.0);
  std::uniform_real_distribution<double> acc(0.5, 10.0);
  std::uniform_real_distribution<double> jrk(2.0, 200.0);
  SoftMotionInput in;
  auto config = [&] {
    std::vector<double> q(static_cast<std::size_t>(dofs));
    for (double& x : q) x = pos(rng);
    return q;
  };
  in.start = config();
  in.goal = config();
  for (int i = 0; i < vias; ++i) in.via.push_back(config());
  const double v0 = vel(rng), a0 = acc(rng), j0 = jrk(rng);
  for (int j = 0; j < dofs; ++j) {
    in.max_velocity.push_back(uniform_limits ? v0 : vel(rng));
    in.max_acceleration.push_back(uniform_limits ? a0 : acc(rng));
    in.max_jerk.push_back(uniform_limits ? j0 : jrk(rng));
  }
  return in;
}

// Time-optimal rest-to-rest duration of one axis under v, a, j bounds (the double-S
// of Biagiotti & Melchiorri, "Trajectory Planning for Automatic Machines", §3.4).
double double_s_duration(double distance, double v, double a, double j) {
  const double h = std::abs(distance);
  if (h == 0.0) return 0.0;
  const double ta = v * j >= a * a ? a / j + v / a : 2.0 * std::sqrt(v / j);
  if (h / v >= ta) return h / v + ta;  // the cruise velocity is reached
  if (h >= 2.0 * a * a * a / (j * j)) {
    const double tj = a / j;
    return 2.0 * (tj / 2.0 + std::sqrt(tj * tj / 4.0 + h / a));
  }
  return 4.0 * std::cbrt(h / (2.0 * j));
}

// Checks every bound at 1 ms sampling, both on the analytic derivatives and on the
// finite differences of consecutive samples (so the formulas cannot lie).
void expect_within_limits(const SoftMotionInput& in, const SoftMotionTrajectory& tr,
                          const std::string& label) {
  const std::size_t n = in.start.size();
  const double dt = 1e-3;
  std::vector<double> q(n), v(n), a(n), jk(n), q0(n), v0(n), a0(n);
  tr.at(0.0, q0, v0, a0);
  const auto steps = static_cast<long>(std::ceil(tr.duration() / dt));
  for (long s = 1; s <= steps; ++s) {
    const double t = std::min(tr.duration(), static_cast<double>(s) * dt);
    const double step = t - std::min(tr.duration(), static_cast<double>(s - 1) * dt);
    tr.at(t, q, v, a, jk);
    for (std::size_t j = 0; j < n; ++j) {
      const double slack = 1e-9;
      ASSERT_LE(std::abs(v[j]), in.max_velocity[j] * (1 + slack) + 1e-12)
          << label << " joint " << j << " t=" << t;
      ASSERT_LE(std::abs(a[j]), in.max_acceleration[j] * (1 + slack) + 1e-12)
          << label << " joint " << j << " t=" << t;
      ASSERT_LE(std::abs(jk[j]), in.max_jerk[j] * (1 + slack) + 1e-12)
          << label << " joint " << j << " t=" << t;
      ASSERT_LE(std::abs(q[j] - q0[j]), in.max_velocity[j] * step * (1 + 1e-6) + 1e-12)
          << label << " joint " << j << " t=" << t;
      ASSERT_LE(std::abs(v[j] - v0[j]), in.max_acceleration[j] * step * (1 + 1e-6) + 1e-12)
          << label << " joint " << j << " t=" << t;
      ASSERT_LE(std::abs(a[j] - a0[j]), in.max_jerk[j] * step * (1 + 1e-6) + 1e-12)
          << label << " joint " << j << " t=" << t;
    }
    q0 = q;
    v0 = v;
    a0 = a;
  }
}

TEST(SoftMotion, EveryRandomTrajectoryRespectsVelocityAccelerationAndJerkOnEveryJoint) {
  const unsigned seed = test_seed("SoftMotion.EveryRandomTrajectoryRespectsVelocityAccelerationAndJerkOnEveryJoint");
  const int count = test_count();
  std::printf("%d trajectories (HEED_TEST_COUNT)\n", count);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vias(0, 6);
  std::uniform_int_distribution<int> dofs(1, 7);
  for (int c = 0; c < count; ++c) {
    const auto in = random_input(rng, dofs(rng), vias(rng), c % 2 == 0);
    SoftMotionOutput out;
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok) << out.message;
    expect_within_limits(in, out.trajectory, "seed " + std::to_string(seed) + " case " + std::to_string(c));
    if (HasFatalFailure()) return;
  }
}

TEST(SoftMotion, StartsAndEndsAtRestExactlyAtTheRequestedStates) {
  const unsigned seed = test_seed("SoftMotion");
  std::mt19937 rng(seed);
  for (int c = 0; c < test_count(); ++c) {
    const auto in = random_input(rng, 7, c % 5, false);
    SoftMotionOutput out;
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok) << out.message;
    const auto begin = out.trajectory.at(0.0);
    const auto end = out.trajectory.at(out.trajectory.duration());
    for (std::size_t j = 0; j < 7; ++j) {
      EXPECT_DOUBLE_EQ(begin.position[j], in.start[j]) << "seed " << seed << " case " << c;
      EXPECT_NEAR(end.position[j], in.goal[j], 1e-9) << "seed " << seed << " case " << c;
      EXPECT_EQ(begin.velocity[j], 0.0);
      EXPECT_EQ(begin.acceleration[j], 0.0);
      EXPECT_NEAR(end.velocity[j], 0.0, 1e-12);
      EXPECT_NEAR(end.acceleration[j], 0.0, 1e-9);
    }
  }
}

TEST(SoftMotion, AllJointsStartTogetherAndReachTheGoalTogether) {
  const unsigned seed = test_seed("SoftMotion");
  std::mt19937 rng(seed);
  for (int c = 0; c < test_count(); ++c) {
    const auto in = random_input(rng, 7, 0, c % 2 == 0);
    SoftMotionOutput out;
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
    const double T = out.trajectory.duration();
    const auto early = out.trajectory.at(0.02 * T);
    const auto late = out.trajectory.at(0.98 * T);
    for (std::size_t j = 0; j < 7; ++j) {
      // Straight line in joint space: every joint is at the same fraction of its move.
      const double fraction_early = (early.position[j] - in.start[j]) / (in.goal[j] - in.start[j]);
      const double fraction_late = (late.position[j] - in.start[j]) / (in.goal[j] - in.start[j]);
      const double reference_early = (early.position[0] - in.start[0]) / (in.goal[0] - in.start[0]);
      const double reference_late = (late.position[0] - in.start[0]) / (in.goal[0] - in.start[0]);
      EXPECT_NEAR(fraction_early, reference_early, 1e-9) << "seed " << seed << " joint " << j;
      EXPECT_NEAR(fraction_late, reference_late, 1e-9) << "seed " << seed << " joint " << j;
      EXPECT_GT(fraction_early, 0.0);
      EXPECT_LT(fraction_late, 1.0);
    }
  }
}

TEST(SoftMotion, PassesNearEveryViaPointAndThroughTheOnesWhereItStops) {
  const unsigned seed = test_seed("SoftMotion");
  std::mt19937 rng(seed);
  for (int c = 0; c < test_count(); ++c) {
    auto in = random_input(rng, 7, 4, false);
    SoftMotionOutput out;
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
    const auto& tr = out.trajectory;
    ASSERT_EQ(tr.knot_count(), 6);
    for (int i = 1; i <= 4; ++i) {
      // At t_i the blend is at most h_i |Δv| / 2 from the via point (Ψ <= 1/2 there).
      const auto s = tr.at(tr.knot_time(i));
      const auto before = tr.at(tr.knot_time(i) - tr.blend_half_width(i));
      const auto after = tr.at(tr.knot_time(i) + tr.blend_half_width(i));
      for (std::size_t j = 0; j < 7; ++j) {
        const double dv = std::abs(after.velocity[j] - before.velocity[j]);
        EXPECT_LE(std::abs(s.position[j] - in.via[static_cast<std::size_t>(i - 1)][j]),
                  0.5 * tr.blend_half_width(i) * dv + 1e-9)
            << "seed " << seed << " via " << i - 1 << " joint " << j;
      }
    }
    in.stop_at_via.assign(4, true);
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
    for (int i = 0; i < 4; ++i) {
      // Doubled knots 1+2i, 2+2i: at rest at the via point once the first blend ends.
      const auto s = out.trajectory.at(out.trajectory.knot_time(1 + 2 * i) +
                                       out.trajectory.blend_half_width(1 + 2 * i));
      for (std::size_t j = 0; j < 7; ++j) {
        EXPECT_NEAR(s.position[j], in.via[static_cast<std::size_t>(i)][j], 1e-9);
        EXPECT_NEAR(s.velocity[j], 0.0, 1e-9);
      }
    }
  }
}

TEST(SoftMotion, BlendingIsFasterThanStoppingAtEveryViaPoint) {
  const unsigned seed = test_seed("SoftMotion");
  std::mt19937 rng(seed);
  double blended_total = 0.0;
  double stopped_total = 0.0;
  for (int c = 0; c < test_count(); ++c) {
    auto in = random_input(rng, 7, 5, c % 2 == 0);
    SoftMotionOutput blended, stopped;
    ASSERT_EQ(generate(in, blended), SoftMotionStatus::Ok);
    in.stop_at_via.assign(5, true);
    ASSERT_EQ(generate(in, stopped), SoftMotionStatus::Ok);
    EXPECT_LE(blended.trajectory.duration(), stopped.trajectory.duration() * (1 + 1e-9))
        << "seed " << seed << " case " << c;
    blended_total += blended.trajectory.duration();
    stopped_total += stopped.trajectory.duration();
  }
  EXPECT_LT(blended_total, 0.95 * stopped_total);
  std::printf("blended / stopped duration: %.3f\n", blended_total / stopped_total);
}

TEST(SoftMotion, BlendOfACollinearViaPointIsNoSlowerThanTheDirectMove) {
  SoftMotionInput in;
  in.start = {0.0, 0.0};
  in.via = {{0.5, 1.0}};
  in.goal = {1.0, 2.0};
  set_limits(in, std::vector<double>{1.0, 1.0}, 1.0, 2.0, 10.0);
  SoftMotionOutput with_via, direct;
  ASSERT_EQ(generate(in, with_via), SoftMotionStatus::Ok);
  in.via.clear();
  ASSERT_EQ(generate(in, direct), SoftMotionStatus::Ok);
  EXPECT_NEAR(with_via.trajectory.duration(), direct.trajectory.duration(), 1e-6);
}

TEST(SoftMotion, TimeScaledEvaluationEqualsPlainEvaluationForTauEqualT) {
  std::mt19937 rng(7);
  const auto in = random_input(rng, 7, 3, false);
  SoftMotionOutput out;
  ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
  std::vector<double> q(7), v(7), a(7), j(7), qs(7), vs(7), as(7), js(7);
  for (double t = 0.0; t <= out.trajectory.duration(); t += 0.0137) {
    out.trajectory.at(t, q, v, a, j);
    out.trajectory.at_scaled(t, 1.0, 0.0, 0.0, qs, vs, as, js);
    for (std::size_t k = 0; k < 7; ++k) {
      EXPECT_EQ(q[k], qs[k]);
      EXPECT_EQ(v[k], vs[k]);
      EXPECT_EQ(a[k], as[k]);
      EXPECT_EQ(j[k], js[k]);
    }
  }
}

TEST(SoftMotion, TimeScaledEvaluationAppliesTheChainRule) {
  std::mt19937 rng(11);
  const auto in = random_input(rng, 3, 2, true);
  SoftMotionOutput out;
  ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
  // τ(t) = 0.5 t: velocity halves, acceleration quarters, jerk an eighth.
  const double tau = 0.4 * out.trajectory.duration();
  std::vector<double> q(3), v(3), a(3), j(3), qs(3), vs(3), as(3), js(3);
  out.trajectory.at(tau, q, v, a, j);
  out.trajectory.at_scaled(tau, 0.5, 0.0, 0.0, qs, vs, as, js);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(qs[k], q[k]);
    EXPECT_DOUBLE_EQ(vs[k], 0.5 * v[k]);
    EXPECT_DOUBLE_EQ(as[k], 0.25 * a[k]);
    EXPECT_DOUBLE_EQ(js[k], 0.125 * j[k]);
  }
}

TEST(SoftMotion, SingleAxisRestToRestIsTheTimeOptimalDoubleS) {
  const unsigned seed = test_seed("SoftMotion");
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> distance(-3.0, 3.0);
  std::uniform_real_distribution<double> vel(0.1, 3.0), acc(0.2, 20.0), jrk(1.0, 500.0);
  for (int c = 0; c < test_count(); ++c) {
    SoftMotionInput in;
    in.start = {0.3};
    in.goal = {0.3 + distance(rng)};
    in.max_velocity = {vel(rng)};
    in.max_acceleration = {acc(rng)};
    in.max_jerk = {jrk(rng)};
    SoftMotionOutput out;
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
    const double optimum = double_s_duration(in.goal[0] - in.start[0], in.max_velocity[0],
                                             in.max_acceleration[0], in.max_jerk[0]);
    EXPECT_NEAR(out.trajectory.duration(), optimum, 1e-6 * optimum + 1e-9)
        << "seed " << seed << " case " << c;
  }
}

TEST(SoftMotion, SevenJointRestToRestIsWithinFivePercentOfTheSlowestJointsOptimum) {
  const unsigned seed = test_seed("SoftMotion");
  std::mt19937 rng(seed);
  double worst = 0.0;
  for (int c = 0; c < test_count(); ++c) {
    const auto in = random_input(rng, 7, 0, true);
    SoftMotionOutput out;
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
    double optimum = 0.0;
    for (std::size_t j = 0; j < 7; ++j)
      optimum = std::max(optimum, double_s_duration(in.goal[j] - in.start[j], in.max_velocity[j],
                                                    in.max_acceleration[j], in.max_jerk[j]));
    const double ratio = out.trajectory.duration() / optimum;
    worst = std::max(worst, ratio);
    EXPECT_LE(ratio, 1.05) << "seed " << seed << " case " << c;
    EXPECT_GE(ratio, 1.0 - 1e-9);
  }
  std::printf("worst duration / optimum: %.6f\n", worst);
}

TEST(SoftMotion, ValidatorNamesTheJointTheValueAndTheLimit) {
  SoftMotionInput in;
  in.start = {0, 0, 0, 0};
  in.goal = {1, 1, 1, 1};
  set_limits(in, std::vector<double>{1, 1, 1, 1}, 1.0, 1.0, 1.0);
  in.max_jerk[3] = 0.0;
  SoftMotionOutput out;
  EXPECT_EQ(generate(in, out), SoftMotionStatus::InvalidInput);
  EXPECT_EQ(out.message, "max_jerk[3] = 0: must be a finite number > 0");
  in.max_jerk[3] = 1.0;
  in.via = {{0, 0, 0}};
  EXPECT_EQ(generate(in, out), SoftMotionStatus::InvalidInput);
  EXPECT_EQ(out.message, "via[0] has 3 values, expected 4 (the size of start)");
  in.via = {{0, 0, NAN, 0}};
  EXPECT_EQ(generate(in, out), SoftMotionStatus::InvalidInput);
  EXPECT_EQ(out.message, "via[0][2] = nan: must be finite");
  in.via.clear();
  in.max_velocity[1] = -2.5;
  EXPECT_EQ(validate(in).message(), "max_velocity[1] = -2.5: must be a finite number > 0");
}

TEST(SoftMotion, StartEqualToGoalGivesAnEmptyMotion) {
  SoftMotionInput in;
  in.start = {0.5, -0.5};
  in.goal = {0.5, -0.5};
  set_limits(in, std::vector<double>{1, 1}, 1.0, 1.0, 1.0);
  SoftMotionOutput out;
  ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
  EXPECT_EQ(out.trajectory.duration(), 0.0);
  EXPECT_EQ(out.trajectory.at(1.0).position, in.start);
}

// Distance of q from the polyline start-vias-goal (∞-norm along the nearest segment).
double distance_to_path(std::span<const double> q, const SoftMotionInput& in) {
  std::vector<std::vector<double>> points{in.start};
  points.insert(points.end(), in.via.begin(), in.via.end());
  points.push_back(in.goal);
  double best = 1e9;
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const auto& a = points[k];
    const auto& b = points[k + 1];
    double num = 0, den = 0;
    for (std::size_t j = 0; j < q.size(); ++j) {
      num += (q[j] - a[j]) * (b[j] - a[j]);
      den += (b[j] - a[j]) * (b[j] - a[j]);
    }
    const double s = den > 0 ? std::clamp(num / den, 0.0, 1.0) : 0.0;
    double d = 0;
    for (std::size_t j = 0; j < q.size(); ++j) d = std::max(d, std::abs(a[j] + s * (b[j] - a[j]) - q[j]));
    best = std::min(best, d);
  }
  return best;
}

TEST(SoftMotion, AViaPointWhoseBlendCollidesBecomesAStop) {
  SoftMotionInput in;
  in.start = {0.0, 0.0};
  in.via = {{1.0, 0.0}, {1.0, 1.0}};
  in.goal = {2.0, 1.0};
  set_limits(in, std::vector<double>{1, 1}, 1.0, 2.0, 10.0);
  // An obstacle fills the inside of the first corner only: (x > 0.8, y < 0.2, x < 1).
  in.is_valid = [](std::span<const double> q) { return !(q[0] > 0.8 && q[0] < 1.0 - 1e-9 && q[1] > 1e-9 && q[1] < 0.2); };
  SoftMotionOutput out;
  ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok) << out.message;
  EXPECT_EQ(out.blend_collisions, 1);
  EXPECT_EQ(out.stopped_at_via, (std::vector<bool>{true, false}));
  EXPECT_GT(out.states_checked, 100);
  for (double t = 0; t <= out.trajectory.duration(); t += 1e-3)
    EXPECT_TRUE(in.is_valid(out.trajectory.at(t).position)) << "t=" << t;
  // The second corner still blends: the trajectory leaves the path there.
  double deviation = 0;
  for (double t = 0; t <= out.trajectory.duration(); t += 1e-3)
    deviation = std::max(deviation, distance_to_path(out.trajectory.at(t).position, in));
  EXPECT_GT(deviation, 1e-3);
}

TEST(SoftMotion, EveryBlendCollidingFollowsThePathExactly) {
  const unsigned seed = test_seed("SoftMotion");
  std::mt19937 rng(seed);
  for (int c = 0; c < std::max(1, test_count() / 10); ++c) {
    auto in = random_input(rng, 3, 3, true);
    const SoftMotionInput path = in;
    in.is_valid = [&path](std::span<const double> q) { return distance_to_path(q, path) < 1e-7; };
    SoftMotionOutput out;
    ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok) << out.message;
    EXPECT_EQ(out.stopped_at_via, (std::vector<bool>{true, true, true})) << "seed " << seed;
  }
}

TEST(SoftMotion, ACollisionOnTheStraightPathIsReportedNotRepaired) {
  SoftMotionInput in;
  in.start = {0.0, 0.0};
  in.goal = {2.0, 0.0};
  set_limits(in, std::vector<double>{1, 1}, 1.0, 2.0, 10.0);
  in.is_valid = [](std::span<const double> q) { return std::abs(q[0] - 1.0) > 0.05; };
  SoftMotionOutput out;
  EXPECT_EQ(generate(in, out), SoftMotionStatus::PathInCollision);
  EXPECT_NE(out.message.find("the path itself collides"), std::string::npos) << out.message;
}

TEST(SoftMotion, SamplesAtTheRequestedPeriodIncludingTheEnd) {
  SoftMotionInput in;
  in.start = {0, 0, 0, 0, 0, 0, 0};
  in.goal = {1, -1, 0.5, 0, 0.2, 0.1, -0.3};
  set_limits(in, std::vector<double>(7, 1.0), 0.5, 2.0, 10.0);
  SoftMotionOutput out;
  ASSERT_EQ(generate(in, out), SoftMotionStatus::Ok);
  const auto points = out.trajectory.sample(0.01);
  ASSERT_GE(points.size(), 2u);
  EXPECT_EQ(points.front().time, 0.0);
  EXPECT_DOUBLE_EQ(points.back().time, out.trajectory.duration());
  for (std::size_t j = 0; j < 7; ++j) EXPECT_NEAR(points.back().position[j], in.goal[j], 1e-9);
}

}  // namespace
}  // namespace heed::planner

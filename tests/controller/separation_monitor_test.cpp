// SPEC §7: the arm must be able to stop before the separation falls below the
// protective separation distance.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "heed/controller/separation_monitor.hpp"
#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/perception/body_distance.hpp"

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
  p.retreat_enabled = true;
  p.retreat_speed_mps = 0.25;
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

TEST(SeparationMonitor, AssumedHumanSpeedIsTheLeastApproachSpeed) {
  // With ISO/TS 15066's constant 1.6 m/s, a still human counts as approaching at it;
  // a faster measured approach still counts at its own speed.
  auto p = params();
  p.human_speed_min_mps = 1.6;
  SeparationMonitor iso(p), measured(params());
  const SeparationInput still{10.0, 0.0, 1.0, 1.0}, fast{10.0, 2.0, 1.0, 1.0};
  EXPECT_NEAR(iso.protective_distance(still, 1.0), measured.protective_distance({10.0, 1.6, 1.0, 1.0}, 1.0), 1e-12);
  EXPECT_NEAR(iso.protective_distance(fast, 1.0), measured.protective_distance(fast, 1.0), 1e-12);
  // Stopped, 0.3 m from a still person: measured speed lets it start, 1.6 m/s does not
  // (S_p at rest = 1.6 · 0.11 + 0.2 = 0.376 m).
  EXPECT_FALSE(measured.update({0.3, 0.0, 1.0, 0.0}).protective_stop);
  EXPECT_TRUE(iso.update({0.3, 0.0, 1.0, 0.0}).protective_stop);
  EXPECT_NEAR(iso.protective_distance({0.3, 0.0, 1.0, 0.0}, 0.0), 1.6 * 0.11 + 0.2, 1e-12);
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

// --- Motion away from a person inside S_p (the retreat rule) --------------------------

TEST(RetreatRule, APartInsideSpMayOnlyGetFarther) {
  const double z_d = 0.05, s_p = 0.2;
  // 0.15 m now, 0.16 m ahead after the tcp moved 0.05 m: the gain 0.01 must cover
  // (Z_d / d)·|Δtcp| = 0.05 / 0.15 · 0.05 = 0.0167: refused; 0.17 m ahead passes.
  const PartAhead slight[] = {{0.15, 0.16, 0.05}};
  EXPECT_LT(retreat_margin(slight, s_p, z_d), 0.0);
  const PartAhead away[] = {{0.15, 0.17, 0.05}};
  EXPECT_GE(retreat_margin(away, s_p, z_d), 0.0);
  const PartAhead nearer[] = {{0.15, 0.149, 0.01}};
  EXPECT_LT(retreat_margin(nearer, s_p, z_d), 0.0);
}

TEST(RetreatRule, APartBeyondSpMayComeNoNearerThanSp) {
  const double z_d = 0.05, s_p = 0.2;
  const PartAhead to_sp[] = {{0.15, 0.20, 0.05}, {0.40, 0.21, 0.2}};
  EXPECT_GE(retreat_margin(to_sp, s_p, z_d), 0.0);
  const PartAhead inside[] = {{0.15, 0.20, 0.05}, {0.40, 0.19, 0.2}};
  EXPECT_LT(retreat_margin(inside, s_p, z_d), 0.0);
}

TEST(RetreatRule, NoMotionWhileAPartIsWithinTheSensorUncertainty) {
  const PartAhead touching[] = {{0.04, 0.30, 0.2}};
  EXPECT_LT(retreat_margin(touching, 0.2, 0.05), 0.0);
}

namespace {
// The arm at the scenarios' start posture, a forearm-like capsule 0.15 m beyond the
// gripper, and straight tcp moves of 2 s from there (rest to rest).
struct RetreatScene {
  heed::model::RobotModel robot = heed::model::RobotModel::load_default();
  heed::model::ArmKinematics kinematics{robot};
  heed::model::JointVector q0;
  Eigen::Isometry3d tcp0;
  std::vector<heed::geometry::Capsule> human;

  RetreatScene() {
    q0 << 0.0, 0.5236, 0.0, 1.5708, 0.0, 1.0472, 0.0;
    tcp0 = kinematics.tcp_pose(q0);
    const Eigen::Vector3d radial = Eigen::Vector3d(tcp0.translation().x(), tcp0.translation().y(), 0).normalized();
    heed::geometry::Capsule c;
    c.radius = 0.04;
    const Eigen::Vector3d axis = tcp0.translation() + radial * 0.22;
    c.a = axis - Eigen::Vector3d(0, 0, 0.1);
    c.b = axis + Eigen::Vector3d(0, 0, 0.1);
    human.push_back(c);
  }
  Eigen::Vector3d radial() const {
    return Eigen::Vector3d(tcp0.translation().x(), tcp0.translation().y(), 0).normalized();
  }
  // A rest-to-rest trajectory moving the tcp by `shift` (orientation kept).
  SampledTrajectory move(const Eigen::Vector3d& shift) const {
    Eigen::Isometry3d goal = tcp0;
    goal.translation() += shift;
    heed::model::IkOptions options;
    options.position_tolerance = 1e-4;
    const auto ik = kinematics.solve_pose(goal, q0, options);
    EXPECT_TRUE(ik.converged);
    std::vector<heed::msg::TrajectoryPoint> points;
    const int n = 41;
    const double duration = 2.0;
    for (int i = 0; i < n; ++i) {
      const double s = static_cast<double>(i) / (n - 1);
      const double blend = s * s * s * (10 - 15 * s + 6 * s * s);  // min-jerk
      const double dblend = 30 * s * s * (1 - s) * (1 - s) / duration;
      const double ddblend = 60 * s * (1 - s) * (1 - 2 * s) / (duration * duration);
      heed::msg::TrajectoryPoint p;
      p.time = s * duration;
      for (int j = 0; j < heed::model::kArmDof; ++j) {
        const double dq = ik.q[j] - q0[j];
        p.position[static_cast<std::size_t>(j)] = q0[j] + blend * dq;
        p.velocity[static_cast<std::size_t>(j)] = dblend * dq;
        p.acceleration[static_cast<std::size_t>(j)] = ddblend * dq;
      }
      points.push_back(p);
    }
    return *SampledTrajectory::from_points(points);
  }
};
}  // namespace

TEST(RetreatCheck, AStoppedArmMayRetreatFromAPersonInsideSpButNotAdvance) {
  RetreatScene scene;
  RetreatCheck check(scene.robot, scene.kinematics, params());
  heed::perception::BodyDistance body(scene.robot, scene.kinematics);
  const double now = body.distance(scene.q0, scene.human).distance;
  const double s_p = 0.2;  // C + Z_d + min separation: the still arm's S_p
  ASSERT_GT(now, 0.05) << "the part must be clear of the sensor uncertainty";
  ASSERT_LT(now, s_p) << "the part must be inside S_p";

  // τ = 0: the arm stands where the stop left it (the trajectory starts at rest).
  const auto away = check.check(scene.move(-0.15 * scene.radial()), 0.0, 1.0, scene.human, nullptr, s_p);
  EXPECT_TRUE(away.allowed) << "gain " << away.worst_gain_m;
  const auto toward = check.check(scene.move(0.08 * scene.radial()), 0.0, 1.0, scene.human, nullptr, s_p);
  EXPECT_FALSE(toward.allowed) << "gain " << toward.worst_gain_m;
  // Half way along, moving at speed: the same.
  const auto away_mid = check.check(scene.move(-0.15 * scene.radial()), 0.3, 1.0, scene.human, nullptr, s_p);
  EXPECT_TRUE(away_mid.allowed);
  EXPECT_FALSE(check.check(scene.move(0.08 * scene.radial()), 0.3, 1.0, scene.human, nullptr, s_p).allowed);
  // Backing along a path that went toward the person is moving away.
  EXPECT_TRUE(check.check(scene.move(0.08 * scene.radial()), 1.0, -1.0, scene.human, nullptr, s_p).allowed);
  // Sideways (tangential) is not away: the part's direction is uncertain by asin(Z_d/d).
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(scene.radial());
  EXPECT_FALSE(check.check(scene.move(0.10 * side), 0.3, 1.0, scene.human, nullptr, s_p).allowed);
  // The speed bound: the α cap keeps the end effector at or below retreat_speed_mps.
  const auto traj = scene.move(-0.15 * scene.radial());
  heed::msg::ArmVector q{}, qd{}, qdd{};
  traj.evaluate(1.0, q, qd, qdd);  // the fastest point of a min-jerk move
  heed::model::JointVector qj, qdj;
  for (int j = 0; j < heed::model::kArmDof; ++j) {
    qj[j] = q[static_cast<std::size_t>(j)];
    qdj[j] = qd[static_cast<std::size_t>(j)];
  }
  const double full = (scene.kinematics.tcp_jacobian(qj).topRows<3>() * qdj).norm();
  const auto mid = check.check(traj, 1.0, 1.0, scene.human, nullptr, s_p);
  ASSERT_TRUE(mid.allowed);
  EXPECT_LE(mid.alpha_cap * full, params().retreat_speed_mps + 1e-6);
}

TEST(RetreatCheck, NoRetreatWhenSwitchedOffOrWithoutAPerson) {
  RetreatScene scene;
  auto p = params();
  p.retreat_enabled = false;
  RetreatCheck off(scene.robot, scene.kinematics, p);
  EXPECT_FALSE(off.check(scene.move(-0.15 * scene.radial()), 0.0, 1.0, scene.human, nullptr, 0.2).allowed);
  RetreatCheck on(scene.robot, scene.kinematics, params());
  EXPECT_FALSE(on.check(scene.move(-0.15 * scene.radial()), 0.0, 0.0, scene.human, nullptr, 0.2).allowed)
      << "α = 0: nothing to move";
}

TEST(RetreatCheck, TheHeldObjectMovesWithTheGripper) {
  // An object held 0.2 m beyond the tcp, toward the person, and within Z_d of them: no
  // motion even though the gripper itself is far.
  RetreatScene scene;
  RetreatCheck check(scene.robot, scene.kinematics, params());
  heed::perception::HeldObject held;
  held.size = Eigen::Vector3d(0.05, 0.05, 0.1);
  held.pose = Eigen::Isometry3d::Identity();
  held.pose.translation() = scene.tcp0.translation() + scene.radial() * 0.16;
  EXPECT_FALSE(check.check(scene.move(-0.15 * scene.radial()), 0.0, 1.0, scene.human, &held, 0.2).allowed);
}

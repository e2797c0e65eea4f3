// Properties of the executed motion (SPEC §5, §7): whatever α does, the 1 kHz command
// stream of the trajectory executor keeps every joint within the limits the
// trajectory was generated with (motion.velocity_scale × the robot's velocity limits,
// motion.acceleration_max, motion.jerk_max) and the end effector within
// motion.ee_speed_max. The stream is judged as the arm sees it: finite differences of
// the commanded velocities, q̈_k = (q̇_k − q̇_{k−1})/Δt and q⃛_k = (q̈_k − q̈_{k−1})/Δt.
// The trajectories are real soft-motion ones (heed::planner), sampled every 10 ms as
// the planner publishes them.
//
// HEED_PROPERTY_SEED replays a seed; HEED_PROPERTY_COUNT sets the number of random runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "heed/controller/trajectory_executor.hpp"
#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/planner/soft_motion.hpp"

namespace ctl = heed::controller;
using heed::msg::ArmVector;

namespace {
constexpr double kDt = 0.001;

struct Cell {
  heed::config::Config config = heed::config::Config::load_default();
  heed::model::RobotModel robot = heed::model::RobotModel::load_default();
  heed::model::ArmKinematics kinematics{robot};
  ctl::MotionLimits limits = ctl::MotionLimits::from_config(config, robot);
  // The rounding a ratio may exceed its limit by (the run judge's, at most 1e-6).
  double tolerance = config.number("motion.limit_tolerance");
};

Cell& cell() {
  static Cell c;
  return c;
}

// A soft-motion trajectory from `start` through `via` to `goal` with the configured limits.
ctl::SampledTrajectory soft_motion(const std::vector<double>& start, const std::vector<std::vector<double>>& via,
                                   const std::vector<double>& goal) {
  const Cell& c = cell();
  heed::planner::SoftMotionInput in;
  in.start = start;
  in.goal = goal;
  in.via = via;
  const heed::model::JointVector v = c.robot.velocity_limits();
  heed::planner::set_limits(in, std::span<const double>(v.data(), static_cast<std::size_t>(v.size())),
                            c.config.number("motion.velocity_scale"), c.config.number("motion.acceleration_max"),
                            c.config.number("motion.jerk_max"));
  heed::planner::SoftMotionOutput out;
  const auto status = heed::planner::generate(in, out);
  EXPECT_EQ(status, heed::planner::SoftMotionStatus::Ok) << out.message;
  auto t = ctl::SampledTrajectory::from_points(out.trajectory.sample(0.01));
  EXPECT_TRUE(t.ok()) << t.message();
  return *t;
}

// A long move of every joint through two via points: it reaches the velocity bound.
ctl::SampledTrajectory long_move() {
  return soft_motion({0, 0, 0, 0, 0, 0, 0}, {{0.8, 0.6, -0.5, -1.0, 0.6, 0.5, -0.8}, {1.2, 0.2, -0.9, -0.4, 1.0, -0.3, 0.2}},
                     {1.6, 0.7, -1.2, -1.2, 1.4, 0.6, 1.2});
}

ctl::SampledTrajectory random_move(std::mt19937& rng) {
  const Cell& c = cell();
  const heed::model::JointVector lo = c.robot.lower_limits(), hi = c.robot.upper_limits();
  const auto configuration = [&] {
    std::vector<double> q(7);
    for (int j = 0; j < 7; ++j) {
      std::uniform_real_distribution<double> d(0.8 * lo[j], 0.8 * hi[j]);
      q[static_cast<std::size_t>(j)] = d(rng);
    }
    return q;
  };
  std::uniform_int_distribution<int> vias(0, 3);
  std::vector<std::vector<double>> via(static_cast<std::size_t>(vias(rng)));
  for (auto& q : via) q = configuration();
  return soft_motion(configuration(), via, configuration());
}

// The τ at which the trajectory's fastest joint is fastest.
double peak_velocity_tau(const ctl::SampledTrajectory& t) {
  double best = 0, best_tau = 0;
  ArmVector q{}, qd{}, qdd{};
  for (double tau = 0; tau <= t.duration(); tau += 0.001) {
    t.evaluate(tau, q, qd, qdd);
    for (double x : qd)
      if (std::abs(x) > best) {
        best = std::abs(x);
        best_tau = tau;
      }
  }
  return best_tau;
}

// The command stream's worst ratios to the limits.
struct StreamCheck {
  double velocity = 0, acceleration = 0, jerk = 0, ee_speed = 0;  // max |x| / limit
  int samples = 0;
  ArmVector v1{}, v2{};  // the previous two commanded velocities
  double ee_max = 2.0;

  void add(const ctl::ExecutorOutput& out, const ctl::MotionLimits& m) {
    const Cell& c = cell();
    for (std::size_t j = 0; j < 7; ++j) {
      velocity = std::max(velocity, std::abs(out.velocity[j]) / m.velocity_max[j]);
      if (samples >= 1) acceleration = std::max(acceleration, std::abs(out.velocity[j] - v1[j]) / kDt / m.acceleration_max);
      if (samples >= 2)
        jerk = std::max(jerk, std::abs(out.velocity[j] - 2 * v1[j] + v2[j]) / (kDt * kDt) / m.jerk_max);
    }
    heed::model::JointVector q, qd;
    for (int j = 0; j < 7; ++j) {
      q[j] = out.position[static_cast<std::size_t>(j)];
      qd[j] = out.velocity[static_cast<std::size_t>(j)];
    }
    ee_speed = std::max(ee_speed, (c.kinematics.tcp_jacobian(q).topRows<3>() * qd).norm() / ee_max);
    v2 = v1;
    v1 = out.velocity;
    ++samples;
  }
  bool within() const {
    const double limit = 1 + cell().tolerance;
    return velocity <= limit && acceleration <= limit && jerk <= limit && ee_speed <= limit;
  }
};

std::string describe(const StreamCheck& s) {
  char text[200];
  std::snprintf(text, sizeof text, "max ratio to the limit: velocity %.4f, acceleration %.4f, jerk %.4f, ee speed %.4f",
                s.velocity, s.acceleration, s.jerk, s.ee_speed);
  return text;
}

unsigned seed_from_environment() {
  const char* env = std::getenv("HEED_PROPERTY_SEED");
  return env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : std::random_device{}();
}

int count_from_environment(int fallback) {
  const char* env = std::getenv("HEED_PROPERTY_COUNT");
  return env ? std::max(1, std::atoi(env)) : fallback;
}
}  // namespace

// The trajectory itself at α = 1 is within its limits (the premise of every test below).
TEST(MotionLimits, FullSpeedTrajectoryIsWithinItsLimits) {
  const auto& m = cell().limits;
  ctl::TrajectoryExecutor ex(m, &cell().kinematics);
  // As in the controller with no human around: α_s is 1 when the trajectory arrives.
  for (int i = 0; i < 1000; ++i) ex.step(1.0, false, kDt);
  ASSERT_DOUBLE_EQ(ex.alpha_s(), 1.0);
  ex.load(long_move());
  StreamCheck check;
  double alpha_min = 1.0;
  int steps = 0;
  for (int i = 0; i < 20000 && !(ex.tau() >= ex.trajectory().duration()); ++i, ++steps) {
    check.add(ex.step(1.0, false, kDt), m);
    alpha_min = std::min(alpha_min, ex.alpha_s());
  }
  EXPECT_TRUE(check.within()) << describe(check);
  // Its fastest joint reaches 0.86 of its bound at α = 1; α_s is capped at load
  // (measured 0.95 on this move: its interpolated jerk between the 10 ms samples).
  std::printf("alpha cap %.4f\n", ex.alpha_cap());
  EXPECT_GT(ex.alpha_cap(), 0.9);
  EXPECT_GT(check.velocity, 0.85 * ex.alpha_cap()) << "the move must come near a joint's velocity bound";
  EXPECT_GT(check.acceleration, 0.85) << "and near its acceleration bound";
  std::printf("%.3f s trajectory executed in %.3f s at alpha = 1, least alpha_s %.3f\n", ex.trajectory().duration(),
              steps * kDt, alpha_min);
  // α_s stays 1 except where a stop from full speed could not be made within the
  // limits (measured: 6 % longer on this move, α_s down to 0.49 in its final braking).
  EXPECT_LT(steps * kDt, 1.10 * ex.trajectory().duration()) << "at α = 1 the trajectory runs at nearly full speed";
  EXPECT_GT(alpha_min, 0.4);
}

// At the peak velocity: α 1 → 0 → −1 → 1 → emergency stop, each held for 0.8 s.
TEST(MotionLimits, AlphaStepsAtPeakVelocityStayWithinTheLimits) {
  const auto& m = cell().limits;
  const auto trajectory = long_move();
  const double tau_peak = peak_velocity_tau(trajectory);
  ctl::TrajectoryExecutor ex(m, &cell().kinematics);
  ex.load(trajectory);
  StreamCheck check;
  int i = 0;
  for (; i < 30000 && ex.tau() < tau_peak; ++i) check.add(ex.step(1.0, false, kDt), m);
  ASSERT_GE(ex.tau(), tau_peak);
  EXPECT_GT(ex.alpha_s(), 0.98 * ex.alpha_cap());
  // α = 0: a stop within the limits, to rest (measured 1.1 s from this peak velocity).
  bool rested = false;
  for (int k = 0; k < 1600; ++k) {
    const auto out = ex.step(0.0, false, kDt);
    check.add(out, m);
    rested = rested || out.at_rest;
  }
  EXPECT_TRUE(rested);
  EXPECT_EQ(ex.alpha_s(), 0.0);
  EXPECT_EQ(ex.step(0.0, false, kDt).velocity, ArmVector{}) << "a stop ends at exactly zero velocity";
  const double stopped_at = ex.tau();
  for (int k = 0; k < 800; ++k) check.add(ex.step(-1.0, false, kDt), m);
  EXPECT_LT(ex.tau(), stopped_at) << "α = −1 runs back";
  for (int k = 0; k < 800; ++k) check.add(ex.step(1.0, false, kDt), m);
  for (int k = 0; k < 800; ++k) check.add(ex.step(1.0, true, kDt), m);
  EXPECT_EQ(ex.alpha_s(), 0.0);
  EXPECT_TRUE(check.within()) << describe(check);
  std::printf("alpha steps at peak velocity: %s\n", describe(check).c_str());
}

// Random α sequences (jumps in [−1, 1], held 1–300 ms, random emergency stops) on
// random soft-motion trajectories, to the trajectory's end and past it.
TEST(MotionLimits, RandomAlphaSequencesStayWithinTheLimits) {
  const unsigned seed = seed_from_environment();
  const int runs = count_from_environment(4);
  std::printf("seed %u (HEED_PROPERTY_SEED to replay), %d runs (HEED_PROPERTY_COUNT)\n", seed, runs);
  std::mt19937 rng(seed);
  const auto& m = cell().limits;
  for (int run = 0; run < runs; ++run) {
    const auto trajectory = random_move(rng);
    ctl::TrajectoryExecutor ex(m, &cell().kinematics);
    ex.load(trajectory);
    StreamCheck check;
    std::uniform_real_distribution<double> alpha_dist(-1.0, 1.0);
    std::uniform_int_distribution<int> hold(1, 300), kind(0, 9);
    double alpha = 1.0;
    bool stop = false;
    int left = 0;
    const int steps = static_cast<int>(trajectory.duration() * 2500) + 2000;
    for (int i = 0; i < steps; ++i) {
      if (--left <= 0) {
        const int k = kind(rng);
        alpha = k < 2 ? 0.0 : k < 4 ? (k == 2 ? 1.0 : -1.0) : alpha_dist(rng);
        stop = k == 9;
        left = hold(rng);
      }
      const auto out = ex.step(alpha, stop, kDt);
      check.add(out, m);
      ASSERT_GE(out.tau, 0.0);
      ASSERT_LE(out.tau, trajectory.duration());
    }
    EXPECT_TRUE(check.within()) << "seed " << seed << " run " << run << ": " << describe(check);
  }
}

// A lower end-effector bound than the trajectory's full-speed one caps α_s.
TEST(MotionLimits, EndEffectorSpeedIsCapped) {
  ctl::MotionLimits m = cell().limits;
  const auto trajectory = long_move();
  ctl::TrajectoryExecutor probe(m, &cell().kinematics);
  probe.load(trajectory);
  const double full = probe.full_speed_ee_max();
  ASSERT_GT(full, 0.2);
  m.ee_speed_max = 0.5 * full;
  ctl::TrajectoryExecutor ex(m, &cell().kinematics);
  ex.load(trajectory);
  StreamCheck check;
  check.ee_max = m.ee_speed_max;
  for (int i = 0; i < 40000 && ex.tau() < trajectory.duration(); ++i) check.add(ex.step(1.0, false, kDt), m);
  EXPECT_TRUE(check.within()) << describe(check);
  EXPECT_GT(check.ee_speed, 0.9) << "the cap should not slow the arm much more than needed";
}

// stop_smoothly: from the peak velocity to rest within the limits, then holding there.
TEST(MotionLimits, StopSmoothlyComesToRestAndHolds) {
  const auto& m = cell().limits;
  const auto trajectory = long_move();
  const double tau_peak = peak_velocity_tau(trajectory);
  ctl::TrajectoryExecutor ex(m, &cell().kinematics);
  ex.load(trajectory);
  StreamCheck check;
  for (int i = 0; i < 30000 && ex.tau() < tau_peak; ++i) check.add(ex.step(1.0, false, kDt), m);
  ex.stop_smoothly();
  int steps = 0;
  while (!ex.trajectory().empty() && steps < 5000) {
    check.add(ex.step(1.0, false, kDt), m);
    ++steps;
  }
  ASSERT_TRUE(ex.trajectory().empty()) << "held after the stop";
  const auto held = ex.step(1.0, false, kDt);
  check.add(held, m);
  const auto again = ex.step(1.0, false, kDt);
  check.add(again, m);
  EXPECT_EQ(held.position, again.position);
  EXPECT_TRUE(check.within()) << describe(check);
  std::printf("stop from the peak velocity: %.3f s\n", steps * kDt);
  // A joint at about 1 rad/s needs 0.5 s at 2 rad/s² (plus the jerk ramps) to stop.
  EXPECT_GT(steps, 500);
  EXPECT_LT(steps, 1600);
}

// The stop the separation monitor is given is the stop the executor makes.
TEST(MotionLimits, StopProfileIsTheExecutedStop) {
  const auto& m = cell().limits;
  const auto trajectory = long_move();
  const double tau_peak = peak_velocity_tau(trajectory);
  ctl::TrajectoryExecutor ex(m, &cell().kinematics);
  ex.load(trajectory);
  for (int i = 0; i < 30000 && ex.tau() < tau_peak; ++i) ex.step(1.0, false, kDt);
  const auto predicted = ex.stop_profile(ex.alpha_s());
  const double tau0 = ex.tau();
  int steps = 0;
  while (!ex.step(0.0, false, kDt).at_rest && steps < 10000) ++steps;
  ++steps;
  EXPECT_NEAR(predicted.time_s, steps * kDt, 1.5 * kDt);
  EXPECT_NEAR(predicted.tau_advance, ex.tau() - tau0, 1e-9);
  // Slower than the α law alone would stop: the joints bound it.
  EXPECT_GT(predicted.time_s, 0.4);
}

// The check above can fail: the α filter alone (the bounds on α_s's own derivatives)
// breaks the joint limits on the same trajectory and α steps.
TEST(MotionLimits, TheAlphaFilterAloneBreaksTheLimits) {
  const auto& m = cell().limits;
  const auto trajectory = long_move();
  const double tau_peak = peak_velocity_tau(trajectory);
  ctl::AlphaFilter filter(m.alpha, 1.0);
  double tau = 0;
  StreamCheck check;
  ctl::ExecutorOutput out;
  ArmVector q{}, qd{}, qdd{};
  const auto run = [&](double alpha, int steps) {
    for (int k = 0; k < steps; ++k) {
      const double a = filter.update(alpha, kDt);
      tau = std::clamp(tau + a * kDt, 0.0, trajectory.duration());
      trajectory.evaluate(tau, q, qd, qdd);
      out.position = q;
      for (std::size_t j = 0; j < 7; ++j) out.velocity[j] = qd[j] * a;
      check.add(out, m);
    }
  };
  while (tau < tau_peak) run(1.0, 1);
  run(0.0, 800);
  run(-1.0, 800);
  std::printf("the alpha filter alone: %s\n", describe(check).c_str());
  EXPECT_FALSE(check.within()) << describe(check);
  EXPECT_GT(check.acceleration, 1.2) << describe(check);
}

// A trajectory started from rest with α_s already 1 (the controller keeps α_s between
// trajectories): its first second is within the limits. Sampled every 10 ms and
// interpolated, a soft-motion trajectory's own jerk at α_s = 1 can exceed j_max a
// little; the executor caps α_s at load so that it does not. The control: the same
// trajectories' interpolated TR' at α = 1, 1 ms apart, exceed the jerk limit.
TEST(MotionLimits, TrajectoriesStartedFromRestAreWithinTheLimits) {
  const unsigned seed = seed_from_environment();
  std::printf("seed %u (HEED_PROPERTY_SEED to replay)\n", seed);
  std::mt19937 rng(seed);
  const auto& m = cell().limits;
  double uncapped_jerk = 0.0;
  for (int run = 0; run < 6; ++run) {
    const auto trajectory = run == 0 ? long_move() : random_move(rng);
    ctl::TrajectoryExecutor ex(m, &cell().kinematics);
    for (int i = 0; i < 1000; ++i) ex.step(1.0, false, kDt);
    ex.load(trajectory);
    EXPECT_LE(ex.alpha_cap(), 1.0);
    std::printf("run %d: %.3f s, alpha cap %.4f\n", run, trajectory.duration(), ex.alpha_cap());
    StreamCheck check;
    for (int i = 0; i < 1000; ++i) check.add(ex.step(1.0, false, kDt), m);
    EXPECT_TRUE(check.within()) << "seed " << seed << " run " << run << ": " << describe(check);
    // The trajectory itself at α = 1.
    ArmVector v0{}, v1{}, v2{}, q{}, qdd{};
    for (int i = 0; i * kDt <= trajectory.duration(); ++i) {
      v2 = v1;
      v1 = v0;
      trajectory.evaluate(i * kDt, q, v0, qdd);
      if (i >= 2)
        for (std::size_t j = 0; j < 7; ++j)
          uncapped_jerk = std::max(uncapped_jerk, std::abs(v0[j] - 2 * v1[j] + v2[j]) / (kDt * kDt) / m.jerk_max);
    }
  }
  std::printf("the trajectories' own jerk at alpha = 1: %.4f of the limit\n", uncapped_jerk);
  EXPECT_GT(uncapped_jerk, 1.0 + cell().tolerance) << "the control: without the cap the limit is exceeded";
}

// The stop the separation monitor is given grows with α_s, and is the executed stop:
// from cruising at α at the peak velocity, the stop ends within 2 ms of stop_profile.
TEST(MotionLimits, StopTimeGrowsWithAlphaAndIsTheExecutedOne) {
  const auto& m = cell().limits;
  const auto trajectory = long_move();
  const double tau_peak = peak_velocity_tau(trajectory);
  double previous_predicted = 0.0, previous_executed = 0.0;
  for (double alpha : {0.2, 0.4, 0.6, 0.8, 1.0}) {
    ctl::TrajectoryExecutor ex(m, &cell().kinematics);
    ex.load(trajectory);
    for (int i = 0; i < 40000 && ex.tau() < tau_peak; ++i) ex.step(alpha, false, kDt);
    ASSERT_GE(ex.tau(), tau_peak);
    const double alpha_s = ex.alpha_s();
    const auto predicted = ex.stop_profile(alpha_s);
    // The model for other speeds: monotone in α.
    double last = 0.0;
    for (double a = 0.0; a <= 1.0; a += 0.05) {
      const double t = ex.stop_profile(a).time_s;
      EXPECT_GE(t, last) << "alpha " << a;
      last = t;
    }
    StreamCheck check;
    int steps = 0;
    ctl::ExecutorOutput out;
    do {
      out = ex.step(0.0, false, kDt);
      check.add(out, m);
      ++steps;
    } while (!(out.at_rest && out.velocity == ArmVector{}) && steps < 10000);
    const double executed = steps * kDt;
    std::printf("alpha %.1f (alpha_s %.3f): stop predicted %.3f s, executed %.3f s\n", alpha, alpha_s,
                predicted.time_s, executed);
    EXPECT_TRUE(check.within()) << describe(check);
    EXPECT_NEAR(predicted.time_s, executed, 2 * kDt) << "alpha " << alpha;
    EXPECT_GE(predicted.time_s, previous_predicted) << "alpha " << alpha;
    EXPECT_GE(executed, previous_executed - 2 * kDt) << "alpha " << alpha;
    previous_predicted = predicted.time_s;
    previous_executed = executed;
  }
}

// The 1 ms trajectory executor with time scaling (SPEC §5, the paper's Eq. 20).
//
// The executor follows a timed joint trajectory TR(t) at a variable speed: it
// executes TR(τ(t)) with τ(t) = τ(t − Δt) + α_s(t)·Δt, so the executed joint motion is
//   q̇ = TR'(τ)·α_s
//   q̈ = TR''(τ)·α_s² + TR'(τ)·α̇_s
//   q⃛ = TR'''(τ)·α_s³ + 3·TR''(τ)·α_s·α̇_s + TR'(τ)·α̈_s.
// A trajectory that keeps its joints within (v_max, a_max, j_max) at α_s = 1 keeps
// them there at any constant α_s in [−1, 1]; changing α_s adds the α̇_s and α̈_s
// terms. So α_s does not follow α through a fixed filter: every 1 ms step chooses
// α̈_s (held for the step) so that the commanded velocity stream — what the arm
// receives — stays within the motion limits (MotionLimits: the motion.* parameters
// the planner generated the trajectory with):
//   |q̇_k| ≤ v_max,  |q̇_k − q̇_{k−1}| ≤ a_max·Δt,  |q̇_k − 2·q̇_{k−1} + q̇_{k−2}| ≤ j_max·Δt²
// per joint, and the end effector within ee_speed_max (Table 1's 2 m/s).
//
// How α_s is chosen (a safety shield in the phase space (τ, α_s, α̇_s)):
//  - the speed law: α_s moves toward a target with |α̇_s| ≤ R and |α̈_s| ≤ U on a
//    braking curve that arrives without overshoot (AlphaFilter's law). R and U are the
//    α bounds (motion.alpha_rate_max, alpha_accel_max) reduced to what the fastest
//    joint of this trajectory can follow: R ≤ a_max / max|TR'|, U ≤ j_max / max|TR'|.
//    α̈_s is then clamped, joint by joint, to the interval that keeps the next
//    commanded velocity within the three bounds above;
//  - the stop law is the speed law toward 0;
//  - invariant: from the current state there is a verified plan — n ≥ 0 more steps of
//    the speed law toward a target, then the stop law to rest — whose every commanded
//    velocity is within the bounds (simulated step by step on the exact command
//    stream, from the last two commanded velocities; the steps are deterministic, so
//    what was simulated is what is executed). A step follows the executive's target
//    when a plan toward it verifies (tried with n = 64, then 8, then 1 steps; a plan
//    is refreshed only when half of it is used, so a cruising arm simulates a stop
//    about every 32 ms, not every ms); a stop (α = 0, AVOID's stop, stop_smoothly)
//    takes the stop law at once when it verifies from here, else follows the plan
//    (at most 64 ms) until it does. A stop is therefore always reachable and every
//    commanded velocity is within the bounds, whatever α does.
//  - α_s is capped at load so that the trajectory itself, at a constant α_s, is within
//    the bounds: |α| ≤ v_max/max|TR'|, and the command stream's own differences at
//    that α_s (averages of α_s²·TR″ and α_s³·TR‴ over 1–2 steps) within a_max and
//    j_max — the interpolated trajectory, sampled every 10 ms, exceeds the planner's
//    jerk a little between its samples — and the end-effector bound below.
// α = −1 runs the trajectory backwards (τ never below 0); α = 0 brings it to rest
// as fast as the bounds allow. AVOID's stop (`emergency_stop`) sets the target to 0
// in the same step, whatever the executive says. A trajectory starts and ends at
// rest (TR'(0) = TR'(T) = 0), so clamping τ to [0, T] never makes a jump.
// The end-effector bound: `load` computes the largest end-effector speed of the
// trajectory at α_s = 1 (|J(q)·TR'|, every 2 ms, with a 1 % margin for between the
// checks) and caps |α| so that it is at most ee_speed_max (at a constant α_s the
// speed is |α_s| times the full-speed one); a plan never takes |α_s| past the cap.
//
// Real-time safe: step() allocates nothing; load() copies the samples (call it
// outside the 1 ms loop, or accept one allocation per new trajectory).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/core/status.hpp"

namespace heed::config {
class Config;
}
namespace heed::model {
class RobotModel;
class ArmKinematics;
}  // namespace heed::model

namespace heed::controller {

// A trajectory given as timed samples of position, velocity and acceleration (what
// the planner's PlanResult carries), evaluated between samples by quintic Hermite
// interpolation: position, velocity and acceleration are continuous.
class SampledTrajectory {
 public:
  SampledTrajectory() = default;
  // Checks the samples: at least two, strictly increasing times starting at 0, all
  // finite; otherwise the error names the first bad sample.
  static Result<SampledTrajectory> from_points(std::vector<msg::TrajectoryPoint> points);
  double duration() const { return points_.empty() ? 0.0 : points_.back().time; }
  bool empty() const { return points_.empty(); }
  // TR(t), TR'(t), TR''(t); t is clamped to [0, duration()]. Real-time safe.
  void evaluate(double t, msg::ArmVector& position, msg::ArmVector& velocity,
                msg::ArmVector& acceleration) const;
  // TR'(t) alone; `segment` is a hint (the segment found last time), updated. Real-time safe.
  void velocity(double t, msg::ArmVector& velocity, std::size_t& segment) const;
  const std::vector<msg::TrajectoryPoint>& points() const { return points_; }
  // The segment [i, i+1] holding t; `hint` is where to start looking. Real-time safe.
  std::size_t segment_of(double t, std::size_t hint) const;
  const msg::TrajectoryPoint& front() const { return points_.front(); }
  // The quintic of `segment` for `joint`: coefficients in s = (t − t_i)/h_i.
  const std::array<double, 6>& coefficients(std::size_t segment, std::size_t joint) const {
    return coefficients_[segment][joint];
  }
  const msg::TrajectoryPoint& back() const { return points_.back(); }

 private:
  std::vector<msg::TrajectoryPoint> points_;
  // Per segment and joint, the quintic's coefficients in s = (t − t_i)/h_i.
  std::vector<std::array<std::array<double, 6>, msg::kArmJoints>> coefficients_;
};

struct AlphaLimits {
  double rate_max = 4.0;    // |dα_s/dt|, 1/s
  double accel_max = 40.0;  // |d²α_s/dt²|, 1/s²
};

// α_s: follows a target in [−1, 1] with bounded rate and acceleration, arriving
// without overshoot. Real-time safe. (The executor's speed law; on its own it knows
// nothing of the joints.)
class AlphaFilter {
 public:
  explicit AlphaFilter(AlphaLimits limits, double initial = 0.0) : limits_(limits), value_(initial) {}
  double update(double target, double dt);
  double value() const { return value_; }
  double rate() const { return rate_; }
  void reset(double value) { value_ = value; rate_ = 0.0; }
  // The rate the law steers toward: the fastest from which the rate can still be
  // brought to zero exactly at the target (discrete braking curve), capped by rate_max.
  static double desired_rate(double error, const AlphaLimits& limits, double dt);

 private:
  AlphaLimits limits_;
  double value_ = 0.0;
  double rate_ = 0.0;
};

// The limits the executed motion keeps: the motion.* parameters (config/heed.json).
struct MotionLimits {
  msg::ArmVector velocity_max{};  // rad/s per joint: the robot's limits × motion.velocity_scale
  double acceleration_max = 2.0;  // rad/s², motion.acceleration_max
  double jerk_max = 10.0;         // rad/s³, motion.jerk_max
  double ee_speed_max = 2.0;      // m/s, motion.ee_speed_max
  AlphaLimits alpha{};            // motion.alpha_rate_max, motion.alpha_accel_max

  static MotionLimits from_config(const config::Config& config, const model::RobotModel& robot);
};

// A stop: how long it takes and how much trajectory time it still covers.
struct StopProfile {
  double time_s = 0.0;       // T_s: time to bring α_s from its value to 0
  double tau_advance = 0.0;  // |∫α_s dt| over the stop: trajectory time still covered
};

struct ExecutorOutput {
  msg::ArmVector position{};
  msg::ArmVector velocity{};
  msg::ArmVector acceleration{};
  double tau = 0.0;        // s along the trajectory
  double progress = 0.0;   // τ / duration, [0, 1]
  double alpha_s = 0.0;
  bool active = false;     // a trajectory is loaded
  bool finished = false;   // τ reached the end and the arm is at rest
  bool at_rest = false;    // α_s and its rate are zero, or the trajectory is at an end
};

class TrajectoryExecutor {
 public:
  // `kinematics` (kept by pointer, may be null) gives the end-effector speed bound.
  explicit TrajectoryExecutor(MotionLimits limits, const model::ArmKinematics* kinematics = nullptr);
  // Starts a new trajectory at τ = 0. Its first sample should be the current state;
  // α_s is kept (a planned trajectory starts at rest, so it starts smoothly). Loaded
  // while the arm is still moving along the previous one, the new trajectory waits:
  // the current one is brought to rest first (as stop_smoothly), then the new one starts.
  void load(SampledTrajectory trajectory);
  // Forgets the trajectory; the executor then holds `hold_position`. Only for an arm
  // at rest (or at a reset): use stop_smoothly() to stop a moving arm.
  void clear(const msg::ArmVector& hold_position);
  // Brings the arm to rest along its trajectory within the limits (α_s to 0, whatever
  // α says), then forgets the trajectory and holds where it stopped.
  void stop_smoothly();
  bool stopping() const { return stopping_; }
  // One control step. `alpha` in [−1, 1] from the executive (values outside are
  // clamped); `emergency_stop` is AVOID's bypass: the target becomes 0 now.
  ExecutorOutput step(double alpha, bool emergency_stop, double dt);
  const SampledTrajectory& trajectory() const { return trajectory_; }
  double tau() const { return tau_; }
  double alpha_s() const { return alpha_s_; }
  double alpha_rate() const { return alpha_rate_; }
  const MotionLimits& limits() const { return limits_; }
  // The α bounds of the speed law on the current trajectory (see above).
  const AlphaLimits& effective_alpha_limits() const { return effective_; }
  // The stop the executor makes when a stop is demanded now: simulated from the current
  // state with the law, bounds and plan step() applies (once per step, cached). For an
  // α_s other than the current one, the α law's closed-form stop from `alpha` with the
  // effective bounds, stretched by the ratio of the executed stop to the closed form at
  // the current α_s (at least 1): monotone in |alpha|, and the executed stop at the
  // current α_s. Used by the separation monitor for its T_s and S_s. Real-time safe.
  StopProfile stop_profile(double alpha) const;
  // |α| the executor follows at most on the current trajectory (the load-time cap).
  double alpha_cap() const { return alpha_cap_; }
  // The shield's work: stops simulated and their steps (for benchmarks).
  struct Counters {
    long simulations = 0;
    long simulated_steps = 0;
  };
  const Counters& counters() const { return counters_; }
  // The largest end-effector speed of the trajectory at α_s = 1 (0 without kinematics).
  double full_speed_ee_max() const { return ee_full_max_; }

 private:
  struct State {
    double tau = 0.0, v = 0.0, a = 0.0;
    msg::ArmVector y0{}, y1{};  // the last two commanded velocities (y0 newest)
    std::size_t segment = 0;
  };
  // The speed law toward `target` from `s`, clamped to the joints: the next α̈_s.
  double control(const State& s, double target, double dt) const;
  // Applies α̈_s = u for one step of the law toward `target`; returns the commanded
  // velocity in `y` and sets `ok` to false when that velocity breaks a bound.
  void advance(State& s, double u, double target, double dt, msg::ArmVector& y, bool& ok) const;
  // Runs `track` steps of the speed law toward `target`, then the stop law until
  // rest; false when a commanded velocity on the way breaks a bound (or the stop takes
  // longer than a bound on steps). `profile` gets the time to rest and the trajectory
  // time covered.
  bool simulate(State s, double target, int track, double dt, StopProfile* profile = nullptr) const;
  // At rest: α_s and α̇_s zero, or held at the end it moves toward with a zero command
  // (the law then brings α_s to 0 with every command zero).
  bool at_rest_state(const State& s) const;
  void start_loaded(SampledTrajectory trajectory);
  State state() const;
  // The largest |first| and |second| differences of TR' with step `delta`, over every
  // τ, divided by δ and δ²: the stream's q̈ and q⃛ at a constant α_s = δ/Δt, over α_s².
  void stream_peaks(double delta, double& accel, double& jerk) const;

  // Per trajectory sample and joint, the speed law's look-ahead bounds on α̇_s as
  // lines in α_s²: TR″·α_s² + TR′·α̇_s within a_max gives
  // α̇_s ∈ −(TR″/TR′)·α_s² ± a_max/|TR′|; TR‴·α_s³ + 3·TR″·α_s·α̇_s within j_max (plus
  // what half the α bound on α̈_s can cancel through TR′) gives
  // α̇_s ∈ −(TR‴/3TR″)·α_s² ± (j_max + ½·U_α·|TR′|)/|3TR″·α_s| (TR‴ from the samples'
  // accelerations). A joint whose TR′ (TR″) is negligible has an offset that never binds.
  struct LookAhead {
    msg::ArmVector accel_slope{}, accel_offset{}, jerk_slope{}, jerk_offset{};
  };
  std::vector<LookAhead> lookahead_;

  MotionLimits limits_;
  const model::ArmKinematics* kinematics_;
  AlphaLimits effective_;
  SampledTrajectory trajectory_;
  std::optional<SampledTrajectory> next_;  // loaded while the arm was moving
  double tau_ = 0.0;
  double alpha_s_ = 0.0;
  double alpha_rate_ = 0.0;
  double alpha_cap_ = 1.0;  // |α| at which the end effector reaches ee_speed_max
  double ee_full_max_ = 0.0;
  bool stopping_ = false;
  // The verified plan: plan_left_ more steps toward plan_target_, then the stop law.
  int plan_left_ = 0;
  int plan_length_ = 0;
  double plan_target_ = 0.0;
  double plan_dt_ = 0.001;  // the step the plan was verified with (the controller's 1 ms until step() says)
  int long_wait_ = 0, short_wait_ = 0;  // steps before a failed plan length is tried again
  long step_count_ = 0;
  mutable long cached_step_ = -1;       // stop_profile's cache of the executed stop
  mutable StopProfile cached_stop_{};
  mutable Counters counters_{};
  msg::ArmVector y0_{}, y1_{};
  std::size_t segment_ = 0;
  msg::ArmVector hold_{};
};

}  // namespace heed::controller

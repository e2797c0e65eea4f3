// The 1 ms trajectory executor with time scaling (SPEC §5, the paper's Eq. 20).
//
// The executor follows a timed joint trajectory TR(t) at a variable speed: it
// executes TR(τ(t)) with τ(t) = τ(t − Δt) + α_s(t)·Δt. α_s follows the executive's
// speed α through a filter whose first and second derivatives are bounded
// (motion.alpha_rate_max, motion.alpha_accel_max), so whatever α does the executed
// joint motion stays smooth:
//   q̇  = TR'(τ)·α_s
//   q̈  = TR''(τ)·α_s² + TR'(τ)·α̇_s
// α = −1 runs the trajectory backwards (τ never below 0); α = 0 brings it to rest
// as fast as the bounds allow. AVOID's stop (`emergency_stop`) sets the target to 0
// in the same step, whatever the executive says. A trajectory starts and ends at
// rest (TR'(0) = TR'(T) = 0), so clamping τ to [0, T] never makes a jump.
//
// Real-time safe: step() allocates nothing; load() copies the samples (call it
// outside the 1 ms loop, or accept one allocation per new trajectory).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "heed/core/messages.hpp"

namespace heed::controller {

// A trajectory given as timed samples of position, velocity and acceleration (what
// the planner's PlanResult carries), evaluated between samples by quintic Hermite
// interpolation: position, velocity and acceleration are continuous.
class SampledTrajectory {
 public:
  SampledTrajectory() = default;
  // Checks the samples: at least two, strictly increasing times starting at 0, all
  // finite. On failure returns nothing and says why in `error`.
  [[nodiscard]] static std::optional<SampledTrajectory> from_points(std::vector<msg::TrajectoryPoint> points,
                                                                    std::string* error = nullptr);
  double duration() const { return points_.empty() ? 0.0 : points_.back().time; }
  bool empty() const { return points_.empty(); }
  // TR(t), TR'(t), TR''(t); t is clamped to [0, duration()]. Real-time safe.
  void evaluate(double t, msg::ArmVector& position, msg::ArmVector& velocity,
                msg::ArmVector& acceleration) const;
  const msg::TrajectoryPoint& front() const { return points_.front(); }
  const msg::TrajectoryPoint& back() const { return points_.back(); }

 private:
  std::vector<msg::TrajectoryPoint> points_;
};

struct AlphaLimits {
  double rate_max = 4.0;    // |dα_s/dt|, 1/s
  double accel_max = 40.0;  // |d²α_s/dt²|, 1/s²
};

// α_s: follows a target in [−1, 1] with bounded rate and acceleration, arriving
// without overshoot. Real-time safe.
class AlphaFilter {
 public:
  explicit AlphaFilter(AlphaLimits limits, double initial = 0.0) : limits_(limits), value_(initial) {}
  double update(double target, double dt);
  double value() const { return value_; }
  double rate() const { return rate_; }
  void reset(double value) { value_ = value; rate_ = 0.0; }

 private:
  AlphaLimits limits_;
  double value_ = 0.0;
  double rate_ = 0.0;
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
  explicit TrajectoryExecutor(AlphaLimits limits);
  // Starts a new trajectory at τ = 0. Its first sample should be the current state;
  // α_s is kept, so a trajectory loaded while α_s > 0 starts smoothly only if it
  // starts at rest, which planned trajectories do.
  void load(SampledTrajectory trajectory);
  // Forgets the trajectory; the executor then holds `hold_position`.
  void clear(const msg::ArmVector& hold_position);
  // One control step. `alpha` in [−1, 1] from the executive (values outside are
  // clamped); `emergency_stop` is AVOID's bypass: the target becomes 0 now.
  ExecutorOutput step(double alpha, bool emergency_stop, double dt);
  const SampledTrajectory& trajectory() const { return trajectory_; }
  double tau() const { return tau_; }
  double alpha_s() const { return filter_.value(); }

 private:
  SampledTrajectory trajectory_;
  AlphaFilter filter_;
  double tau_ = 0.0;
  msg::ArmVector hold_{};
};

}  // namespace heed::controller

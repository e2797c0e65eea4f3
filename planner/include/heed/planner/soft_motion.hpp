// Soft-motion trajectory generation (the paper's §2.3.3, SPEC §5).
//
// Turns a path (start, via points, goal: joint configurations joined by straight
// segments) into a time-parameterised trajectory whose every joint keeps its
// velocity, acceleration and jerk within bounds. All joints are synchronised: the
// trajectory moves along each straight segment at a constant joint-space velocity
// (so every joint starts, cruises and arrives together) and, around each via point,
// changes from one segment's velocity to the next with a jerk-limited polynomial
// blend (cubic position pieces, trapezoidal acceleration) that cuts the corner
// instead of stopping there. The trajectory starts and ends at rest exactly at the
// start and goal.
//
// A blend leaves the straight path; if a state-validity callback is given, the
// trajectory is re-checked densely and every via point whose blend collides is
// turned into a stop (the trajectory then follows the path exactly through it), as
// the paper prescribes. A collision on the straight path itself is reported, not
// repaired: the path planner must hand over a valid path.
//
// Usage (Ruckig style: plain structs, one call, a shared validator):
//
//   heed::planner::SoftMotionInput in;
//   in.start = {...}; in.goal = {...}; in.via = {{...}, {...}};
//   in.max_velocity = {...}; in.max_acceleration = {...}; in.max_jerk = {...};
//   heed::planner::SoftMotionOutput out;
//   if (auto status = heed::planner::generate(in, out); status != SoftMotionStatus::Ok)
//     std::cerr << out.message;
//   out.trajectory.at(t, position, velocity, acceleration, jerk);
//
// The duration of a single rest-to-rest move is the time-optimal jerk-limited one of
// its slowest joint when every joint has the same limits relative to its displacement
// (for per-joint limits, synchronising on one straight line can be a little slower).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/core/status.hpp"

namespace heed::planner {

// Returns true when the configuration is free (no collision, within limits).
using StateValidityFn = std::function<bool(std::span<const double> configuration)>;

struct SoftMotionInput {
  std::vector<double> start;               // at rest
  std::vector<double> goal;                // at rest
  std::vector<std::vector<double>> via;    // passed near (blended), in order
  std::vector<bool> stop_at_via;           // empty, or one flag per via: force a stop there
  std::vector<double> max_velocity;        // per joint, > 0 (rad/s)
  std::vector<double> max_acceleration;    // per joint, > 0 (rad/s^2)
  std::vector<double> max_jerk;            // per joint, > 0 (rad/s^3)
  StateValidityFn is_valid;                // optional: collision-check the trajectory
  double collision_check_step = 0.01;      // rad: max joint motion between two checks
};

enum class SoftMotionStatus : std::uint8_t { Ok = 0, InvalidInput = 1, PathInCollision = 2 };

// The state of every joint at one instant; the vectors have the trajectory's size.
struct SoftMotionState {
  std::vector<double> position, velocity, acceleration, jerk;
};

class SoftMotionTrajectory {
 public:
  double duration() const { return duration_; }
  int dofs() const { return dofs_; }
  bool empty() const { return dofs_ == 0; }

  // The state at time t (clamped to [0, duration]). Each span must hold dofs() values
  // (an empty span skips that quantity). Real-time safe: no allocation, O(log n).
  void at(double t, std::span<double> position, std::span<double> velocity = {},
          std::span<double> acceleration = {}, std::span<double> jerk = {}) const;
  SoftMotionState at(double t) const;  // convenience, allocates

  // The state of TR(τ(t)) (Eq. 20) given τ and its time derivatives: velocity
  // q'(τ)τ', acceleration q''τ'^2 + q'τ'', jerk q'''τ'^3 + 3q''τ'τ'' + q'τ'''.
  // With τ = t, τ' = 1, τ'' = τ''' = 0 it equals at(t). Real-time safe.
  void at_scaled(double tau, double tau_rate, double tau_accel, double tau_jerk,
                 std::span<double> position, std::span<double> velocity = {},
                 std::span<double> acceleration = {}, std::span<double> jerk = {}) const;

  // The trajectory sampled every `period` s from 0, the end point included.
  std::vector<msg::TrajectoryPoint> sample(double period) const;  // 7-joint trajectories

  // The knots the trajectory was built on: start, via points (a via point where the
  // trajectory stops appears twice), goal; the time at which the segment lines pass
  // through them and the half-width of the blend around each.
  int knot_count() const { return static_cast<int>(knot_time_.size()); }
  std::span<const double> knot(int i) const;
  double knot_time(int i) const { return knot_time_[static_cast<std::size_t>(i)]; }
  double blend_half_width(int i) const { return half_[static_cast<std::size_t>(i)]; }

 private:
  friend SoftMotionStatus generate_unchecked(const SoftMotionInput&, const std::vector<bool>&,
                                             SoftMotionTrajectory&);
  // Velocity of segment k (k = -1 and k = knot_count()-1 are the rest before and after).
  const double* segment_velocity(int k) const;

  int dofs_ = 0;
  double duration_ = 0.0;
  std::vector<double> knots_;       // knot_count × dofs
  std::vector<double> knot_time_;   // t_i: the segment lines pass through knot i
  std::vector<double> half_;        // h_i: blend i spans [t_i - h_i, t_i + h_i]
  std::vector<double> ramp_;        // jerk phase of blend i (trapezoidal acceleration)
  std::vector<double> velocity_;    // (knot_count + 1) × dofs: rest, segments, rest
  std::vector<double> zero_;        // dofs zeros
};

struct SoftMotionOutput {
  SoftMotionTrajectory trajectory;
  std::string message;              // why it failed, "" when Ok
  std::vector<bool> stopped_at_via; // per input via: the trajectory stops there
  int blend_collisions = 0;         // via points turned into stops by the collision check
  int states_checked = 0;           // calls to is_valid
};

// Checks sizes, finiteness and limits. The message names the item, the value and
// what is allowed: "max_jerk[3] = 0: must be a finite number > 0".
Status validate(const SoftMotionInput& input);

// Builds the trajectory into output (reusing its storage). Never throws on bad input:
// returns InvalidInput with the validator's message.
[[nodiscard]] SoftMotionStatus generate(const SoftMotionInput& input, SoftMotionOutput& output);

const char* to_string(SoftMotionStatus status);

// Per-joint limits: velocity limits × velocity_scale, uniform acceleration and jerk.
void set_limits(SoftMotionInput& input, std::span<const double> velocity_limits,
                double velocity_scale, double acceleration_max, double jerk_max);

}  // namespace heed::planner

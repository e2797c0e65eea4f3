// ISO/TS 15066 speed and separation monitoring, as the evaluation judges a run.
//
// The run observer is the judge of the controller, so it does not call the
// controller's separation monitor: it computes the standard's protective separation
// distance itself, from the parameter file, with this code (ISO/TS 15066:2016,
// 5.5.4.2.3, Eq. 1):
//
//   S_p = S_h + S_r + S_s + C + Z_d + Z_r
//   S_h = v_h·(T_r + T_s)   the person's approach during reaction and stop
//   S_r = v_r·T_r           the robot's travel during the reaction time
//   S_s                     the robot's stopping distance
//
// The robot's speed is a scale s ∈ [0, 1] of its path speed v_full (heed's time
// scaling, SPEC §5): v_r = s·v_full. A stop brings s to 0 with |ds/dt| ≤ rate_max and
// |d²s/dt²| ≤ accel_max; its time T_s and the path covered ∫s dt (so S_s = v_full·∫s dt)
// follow from those bounds in closed form.
#pragma once

#include <Eigen/Core>

namespace heed::eval::iso {

// The stop of a speed scale from `scale` (≥ 0, at zero rate) to 0 under the bounds.
struct Stop {
  double time_s = 0;   // T_s
  double travel = 0;   // ∫ s dt over the stop, in seconds of full-speed path
};
[[nodiscard]] Stop stop(double scale, double rate_max, double accel_max);

struct SeparationTerms {
  double human_speed_mps = 0;      // v_h toward the robot (already the larger of measured and assumed)
  double robot_full_speed_mps = 0; // v_full: the robot's speed at scale 1 on its path
  double scale = 0;                // s, the current speed scale
  double reaction_time_s = 0;      // T_r (sensing and processing)
  double rate_max = 4, accel_max = 40;  // the speed scale's bounds
  double intrusion_m = 0;          // C
  double sensor_uncertainty_m = 0; // Z_d
  double robot_uncertainty_m = 0;  // Z_r (heed's minimum separation kept at rest)
};
[[nodiscard]] double protective_separation(const SeparationTerms& terms);

// The speed of a point moving with `velocity` toward `target` (≥ 0; the full speed when
// the point is on the target).
[[nodiscard]] double speed_toward(const Eigen::Vector3d& point, const Eigen::Vector3d& velocity,
                                  const Eigen::Vector3d& target);

}  // namespace heed::eval::iso

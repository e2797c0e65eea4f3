// Speed and separation monitoring in the spirit of ISO/TS 15066 (SPEC §7).
//
// The paper's AVOID stops the arm only when a pelvis comes within 0.1 m. heed adds
// this monitor on c_dist(h, r), the minimum human–robot distance: the arm must be
// able to stop before the separation falls below the protective separation distance
//
//   S_p = v_h·(T_r + T_s) + v_r·T_r + S_s + C + Z_d
//
// with v_h the human's speed toward the robot, v_r the robot's speed toward the
// human, T_r the reaction time (sensing latency + one attention tick), T_s and S_s
// the robot's stopping time and distance from its current speed (the executor's own
// stop, TrajectoryExecutor::stop_profile: α_s brought to 0 by the same law and joint
// limits the executor applies), C the intrusion distance and Z_d
// the sensor uncertainty; safety.ssm.min_separation_m is kept even when both are
// still. The monitor answers with the largest speed scale α ≤ 1 for which S_p is
// within the measured separation (0: protective stop). It is on by default;
// safety.ssm.enabled = false reproduces the paper (α cap always 1).
//
// Motion away (RetreatCheck below). ISO/TS 15066's v_r is the robot's speed *toward*
// the human: a robot moving away does not shrink the separation. So while the monitor
// demands a stop, the arm may still go on along its trajectory if that motion is away
// from every part of every person, at a bounded speed, and stops at once otherwise
// (docs/handover.md, "Motion away from a person inside S_p").
//
// Real-time safe: no allocation (RetreatCheck allocates only when constructed).
#pragma once

#include <span>
#include <vector>

#include "heed/controller/trajectory_executor.hpp"
#include "heed/perception/body_distance.hpp"

namespace heed::config {
class Config;
}

namespace heed::controller {

struct SeparationParameters {
  bool enabled = true;
  double reaction_time_s = 0.1;      // T_r without the tick
  double tick_s = 0.01;              // the attention tick, added to T_r
  double sensor_uncertainty_m = 0.05;  // Z_d
  double intrusion_m = 0.1;            // C
  double min_separation_m = 0.05;
  AlphaLimits alpha{4.0, 40.0};        // the α law's bounds: T_s, S_s when no executor is given
  bool retreat_enabled = true;         // motion away from a person inside S_p (RetreatCheck)
  double retreat_speed_mps = 0.25;     // its end-effector speed bound
  // The least approach speed v_h that S_p assumes, whatever the tracker measures.
  // ISO/TS 15066 uses a constant 1.6 m/s; heed's default 0 uses the measured speed
  // (the paper's tracked humans), which lags an abrupt reach: see docs/handover.md.
  double human_speed_min_mps = 0.0;

  static SeparationParameters from_config(const config::Config& config);
};

// The stop from α_s = alpha (≥ 0, with zero rate) under the α law's bounds alone, in
// closed form: the executor's stop on a path that does not limit it (no trajectory,
// or joints far from their limits). The executor's stop_profile is never shorter.
StopProfile stop_profile(double alpha, const AlphaLimits& limits);

struct SeparationInput {
  double separation_m = 1e9;        // c_dist(h, r) now
  double human_speed_toward = 0.0;  // m/s, ≥ 0 (approach speed of the closest human part)
  double robot_speed_full = 0.0;    // m/s of the robot at α_s = 1 on its current path
  double alpha_s = 0.0;             // the executor's current α_s
  // The executor: its stop_profile gives T_s and S_s (null: stop_profile(α, alpha)).
  const TrajectoryExecutor* executor = nullptr;
};

struct SeparationOutput {
  double alpha_cap = 1.0;            // largest α the separation allows; 0 = stop
  double protective_distance_m = 0;  // S_p at the current speed
  double stop_time_s = 0;            // T_r + T_s that S_p assumes at the current speed
  bool protective_stop = false;
};

class SeparationMonitor {
 public:
  explicit SeparationMonitor(SeparationParameters parameters) : p_(parameters) {}
  // S_p for a robot moving at scale `alpha` of its full-speed path velocity.
  double protective_distance(const SeparationInput& in, double alpha) const;
  SeparationOutput update(const SeparationInput& in) const;
  const SeparationParameters& parameters() const { return p_; }

 private:
  SeparationParameters p_;
};

// --- Motion away from a person inside S_p -------------------------------------------
//
// The rule. While the monitor demands a protective stop, the arm may move along its
// trajectory (in the direction α's sign gives) only if all of these hold, judged
// again every attention tick against the latest tracked bodies:
//  1. every human part (each capsule of each tracked body) is clear of the robot (its
//     links and the object it holds) by more than the sensor uncertainty Z_d;
//  2. over the look-ahead — the trajectory time the arm covers in the reaction time
//     T_r and its stop from the retreat speed, sampled at RetreatCheck::kSamples
//     points — no part comes nearer than it is now (a part already beyond S_p may
//     come no nearer than S_p). The separation must even grow by (Z_d / d)·|Δtcp|,
//     d the part's separation now and |Δtcp| the end effector's displacement: the
//     part may be anywhere within Z_d of where it is seen, so the direction away
//     from it is known only within asin(Z_d / d);
//  3. the end effector's speed is at most retreat_speed_mps over the look-ahead (the
//     α cap RetreatVerdict::alpha_cap);
//  4. the look-ahead moves the tcp by RetreatCheck::kMinMotion at least: an arm at
//     the end of its path, with a millimetre to go, stays stopped.
// Otherwise the stop stands. Why this is safe: a moving person shrinks the separation
// the same whether the arm stands or moves away, and (2) makes the arm's own motion
// add nothing to it for any position of the part within Z_d of the track; if the
// person or the path turns, the next tick's check fails and the arm stops from a
// speed ≤ retreat_speed_mps within the look-ahead already checked.

struct RetreatVerdict {
  bool allowed = false;
  double alpha_cap = 0.0;      // ≤ 1: the EE speed bound on the looked-ahead path
  double nearest_m = 1e9;      // the nearest part's separation now
  double worst_gain_m = 0.0;   // the least (separation ahead − required) over parts and samples
};

// One human part's separation now and at one look-ahead sample (for the pure rule).
struct PartAhead {
  double now_m = 0.0;
  double ahead_m = 0.0;
  double tcp_displacement_m = 0.0;  // |Δtcp| from now to that sample
};

// Rule 1 and 2 on precomputed separations: the least margin (≥ 0: allowed) by which
// `ahead_m` clears what the rule requires; −inf when a part is within Z_d now.
[[nodiscard]] double retreat_margin(std::span<const PartAhead> parts, double protective_m,
                                    double sensor_uncertainty_m);

class RetreatCheck {
 public:
  static constexpr int kSamples = 5;
  // The least tcp displacement over the look-ahead (m) that counts as a motion.
  static constexpr double kMinMotion = 0.001;
  RetreatCheck(const model::RobotModel& robot, const model::ArmKinematics& kinematics, SeparationParameters parameters);
  ~RetreatCheck();
  RetreatCheck(RetreatCheck&&) noexcept;
  RetreatCheck& operator=(RetreatCheck&&) noexcept;

  // May the arm move along `trajectory` from `tau` (backward when `direction` < 0)
  // while the monitor demands a stop? `humans` are the tracked bodies' capsules (one
  // span entry per part), `held` the object in the gripper (its pose moves with the
  // tcp), `protective_m` the stopped arm's S_p. Allocates only when given more parts
  // than ever before. `executor` (null: the α law's closed form) gives the stop's
  // trajectory time for the look-ahead.
  [[nodiscard]] RetreatVerdict check(const SampledTrajectory& trajectory, double tau, double direction,
                                     std::span<const geometry::Capsule> humans, const perception::HeldObject* held,
                                     double protective_m, const TrajectoryExecutor* executor = nullptr);

 private:
  const model::ArmKinematics* kinematics_;
  SeparationParameters p_;
  perception::BodyDistance body_;
  std::vector<PartAhead> parts_;  // scratch, kept sized
};

}  // namespace heed::controller

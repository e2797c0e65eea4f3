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
// the robot's stopping time and distance from its current speed (computed from the
// α_s filter's bounds: a stop is α_s brought to 0), C the intrusion distance and Z_d
// the sensor uncertainty; safety.ssm.min_separation_m is kept even when both are
// still. The monitor answers with the largest speed scale α ≤ 1 for which S_p is
// within the measured separation (0: protective stop). It is on by default;
// safety.ssm.enabled = false reproduces the paper (α cap always 1).
//
// Real-time safe: no allocation.
#pragma once

#include "heed/controller/trajectory_executor.hpp"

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
  AlphaLimits alpha{4.0, 40.0};        // the executor's α_s bounds: they set T_s, S_s

  static SeparationParameters from_config(const config::Config& config);
};

struct StopProfile {
  double time_s = 0.0;     // T_s: time to bring α_s from its value to 0
  double tau_advance = 0.0;  // ∫α_s dt over the stop: trajectory time still covered
};

// The stop from α_s = alpha (≥ 0, with zero rate) under the filter's bounds.
StopProfile stop_profile(double alpha, const AlphaLimits& limits);

struct SeparationInput {
  double separation_m = 1e9;        // c_dist(h, r) now
  double human_speed_toward = 0.0;  // m/s, ≥ 0 (approach speed of the closest human part)
  double robot_speed_full = 0.0;    // m/s of the robot at α_s = 1 on its current path
  double alpha_s = 0.0;             // the executor's current α_s
};

struct SeparationOutput {
  double alpha_cap = 1.0;            // largest α the separation allows; 0 = stop
  double protective_distance_m = 0;  // S_p at the current speed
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

}  // namespace heed::controller

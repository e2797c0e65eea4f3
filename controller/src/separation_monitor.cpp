#include "heed/controller/separation_monitor.hpp"

#include <algorithm>
#include <cmath>

#include "heed/core/config.hpp"

namespace heed::controller {

SeparationParameters SeparationParameters::from_config(const config::Config& c) {
  SeparationParameters p;
  p.enabled = c.boolean("safety.ssm.enabled");
  p.reaction_time_s = c.number("safety.ssm.reaction_time_s");
  p.tick_s = c.number("clock.attention_tick_s");
  p.sensor_uncertainty_m = c.number("safety.ssm.sensor_uncertainty_m");
  p.intrusion_m = c.number("safety.ssm.intrusion_m");
  p.min_separation_m = c.number("safety.ssm.min_separation_m");
  p.alpha = AlphaLimits{c.number("motion.alpha_rate_max"), c.number("motion.alpha_accel_max")};
  return p;
}

StopProfile stop_profile(double alpha, const AlphaLimits& limits) {
  alpha = std::max(0.0, alpha);
  if (alpha == 0.0) return {};
  const double a = limits.accel_max;
  double r = limits.rate_max;
  // The rate ramps down to −r at acceleration a, holds, and ramps back to 0
  // (trapezoid); when α is too small to reach −r, a triangle with peak sqrt(a·α).
  double t_ramp, t_hold;
  if (alpha >= r * r / a) {
    t_ramp = r / a;
    t_hold = (alpha - r * r / a) / r;
  } else {
    r = std::sqrt(a * alpha);
    t_ramp = r / a;
    t_hold = 0.0;
  }
  const double drop_ramp = r * r / (2 * a);            // α lost during each ramp
  const double phase1 = alpha * t_ramp - a * t_ramp * t_ramp * t_ramp / 6;
  const double alpha1 = alpha - drop_ramp;
  const double phase2 = alpha1 * t_hold - r * t_hold * t_hold / 2;
  const double alpha2 = drop_ramp;                     // α at the start of the last ramp
  const double phase3 = alpha2 * t_ramp - r * t_ramp * t_ramp / 2 + a * t_ramp * t_ramp * t_ramp / 6;
  return {2 * t_ramp + t_hold, phase1 + phase2 + phase3};
}

double SeparationMonitor::protective_distance(const SeparationInput& in, double alpha) const {
  const double reaction = p_.reaction_time_s + p_.tick_s;
  const auto stop = stop_profile(alpha, p_.alpha);
  const double v_h = std::max(0.0, in.human_speed_toward);
  const double v_r = std::max(0.0, in.robot_speed_full) * alpha;
  // The robot keeps moving at v_r during the reaction time, then covers
  // tau_advance seconds of its path (at full-speed velocity) while stopping.
  const double s_r = v_r * reaction;
  const double s_s = std::max(0.0, in.robot_speed_full) * stop.tau_advance;
  const double s_h = v_h * (reaction + stop.time_s);
  return s_h + s_r + s_s + p_.intrusion_m + p_.sensor_uncertainty_m + p_.min_separation_m;
}

SeparationOutput SeparationMonitor::update(const SeparationInput& in) const {
  SeparationOutput out;
  if (!p_.enabled) return out;
  out.protective_distance_m = protective_distance(in, std::max(0.0, in.alpha_s));
  // S_p grows with α: find the largest α in [0, 1] whose S_p fits the separation.
  if (protective_distance(in, 1.0) <= in.separation_m) {
    out.alpha_cap = 1.0;
    return out;
  }
  if (protective_distance(in, 0.0) > in.separation_m) {
    out.alpha_cap = 0.0;
    out.protective_stop = true;
    return out;
  }
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (protective_distance(in, mid) <= in.separation_m ? lo : hi) = mid;
  }
  out.alpha_cap = lo;
  return out;
}

}  // namespace heed::controller

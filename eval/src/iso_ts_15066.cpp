#include "heed/eval/iso_ts_15066.hpp"

#include <algorithm>
#include <cmath>

namespace heed::eval::iso {

Stop stop(double scale, double rate_max, double accel_max) {
  if (!(scale > 0)) return {};
  // Bang-bang on the rate: it ramps to −rate_max at accel_max, holds, and ramps back;
  // when the scale is too small to reach −rate_max, the ramps meet at √(a·s).
  const double full_ramps = rate_max * rate_max / accel_max;  // scale lost by two full ramps
  const double time = scale >= full_ramps ? scale / rate_max + rate_max / accel_max : 2.0 * std::sqrt(scale / accel_max);
  // The profile is point-symmetric about its middle (s(t) + s(T − t) = s0), so the
  // path covered is half the initial scale times the stopping time.
  return {time, 0.5 * scale * time};
}

double protective_separation(const SeparationTerms& t) {
  const double scale = std::clamp(t.scale, 0.0, 1.0);
  const Stop s = stop(scale, t.rate_max, t.accel_max);
  const double v_full = std::max(0.0, t.robot_full_speed_mps);
  const double s_h = std::max(0.0, t.human_speed_mps) * (t.reaction_time_s + s.time_s);
  const double s_r = scale * v_full * t.reaction_time_s;
  const double s_s = v_full * s.travel;
  return s_h + s_r + s_s + t.intrusion_m + t.sensor_uncertainty_m + t.robot_uncertainty_m;
}

double speed_toward(const Eigen::Vector3d& point, const Eigen::Vector3d& velocity, const Eigen::Vector3d& target) {
  const Eigen::Vector3d d = target - point;
  const double n = d.norm();
  if (n < 1e-6) return velocity.norm();
  return std::max(0.0, velocity.dot(d / n));
}

}  // namespace heed::eval::iso

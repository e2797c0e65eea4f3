#include "heed/controller/separation_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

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
  p.retreat_enabled = c.boolean("safety.ssm.retreat_enabled");
  p.retreat_speed_mps = c.number("safety.ssm.retreat_speed_mps");
  p.human_speed_min_mps = c.number("safety.ssm.human_speed_min_mps");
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
  const auto stop = in.executor ? in.executor->stop_profile(alpha) : stop_profile(alpha, p_.alpha);
  const double v_h = std::max({0.0, in.human_speed_toward, p_.human_speed_min_mps});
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
  const double alpha_now = std::max(0.0, in.alpha_s);
  out.stop_time_s = p_.reaction_time_s + p_.tick_s +
                    (in.executor ? in.executor->stop_profile(alpha_now) : stop_profile(alpha_now, p_.alpha)).time_s;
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
  for (int i = 0; i < 20; ++i) {  // α to 1e-6
    const double mid = 0.5 * (lo + hi);
    (protective_distance(in, mid) <= in.separation_m ? lo : hi) = mid;
  }
  out.alpha_cap = lo;
  return out;
}

double retreat_margin(std::span<const PartAhead> parts, double protective_m, double sensor_uncertainty_m) {
  double margin = std::numeric_limits<double>::infinity();
  for (const PartAhead& part : parts) {
    if (part.now_m <= sensor_uncertainty_m) return -std::numeric_limits<double>::infinity();
    // Inside S_p: no nearer, and farther by the direction's uncertainty; beyond it:
    // no nearer than S_p.
    const double required = part.now_m < protective_m
                                ? part.now_m + sensor_uncertainty_m / part.now_m * part.tcp_displacement_m
                                : protective_m;
    margin = std::min(margin, part.ahead_m - required);
  }
  return margin;
}

RetreatCheck::RetreatCheck(const model::RobotModel& robot, const model::ArmKinematics& kinematics,
                           SeparationParameters parameters)
    : kinematics_(&kinematics), p_(parameters), body_(robot, kinematics) {
  parts_.reserve(64 * kSamples);
}

RetreatCheck::~RetreatCheck() = default;
RetreatCheck::RetreatCheck(RetreatCheck&&) noexcept = default;
RetreatCheck& RetreatCheck::operator=(RetreatCheck&&) noexcept = default;

namespace {
model::JointVector joints_of(const msg::ArmVector& v) {
  model::JointVector q;
  for (int i = 0; i < model::kArmDof; ++i) q[i] = v[static_cast<std::size_t>(i)];
  return q;
}
}  // namespace

RetreatVerdict RetreatCheck::check(const SampledTrajectory& trajectory, double tau, double direction,
                                   std::span<const geometry::Capsule> humans, const perception::HeldObject* held,
                                   double protective_m, const TrajectoryExecutor* executor) {
  RetreatVerdict v;
  if (!p_.enabled || !p_.retreat_enabled || trajectory.empty() || humans.empty() || direction == 0.0) return v;
  const double sign = direction > 0 ? 1.0 : -1.0;
  const double reaction = p_.reaction_time_s + p_.tick_s;
  // The trajectory time covered in the reaction time and the stop from scale α.
  const auto horizon = [&](double alpha) {
    const StopProfile stop = executor ? executor->stop_profile(sign * alpha) : stop_profile(alpha, p_.alpha);
    return alpha * reaction + stop.tau_advance;
  };
  const auto at = [&](double t) { return std::clamp(t, 0.0, trajectory.duration()); };
  msg::ArmVector q{}, qd{}, qdd{};
  // Rule 3: the largest α whose end-effector speed on the path ahead (as far as
  // full speed would go) stays within the bound.
  double v_full = 0.0;
  const double h1 = horizon(1.0);
  for (int k = 0; k <= kSamples; ++k) {
    trajectory.evaluate(at(tau + sign * h1 * k / kSamples), q, qd, qdd);
    const model::JointVector qj = joints_of(q);
    v_full = std::max(v_full, (kinematics_->tcp_jacobian(qj).topRows<3>() * joints_of(qd)).norm());
  }
  v.alpha_cap = v_full > 1e-9 ? std::min(1.0, p_.retreat_speed_mps / v_full) : 1.0;
  const double h = horizon(v.alpha_cap);
  if (std::abs(at(tau + sign * h) - at(tau)) < 1e-6) return v;  // at the end: nothing to move

  // Rules 1 and 2 over every part and look-ahead sample.
  trajectory.evaluate(at(tau), q, qd, qdd);
  const model::JointVector q0 = joints_of(q);
  const Eigen::Isometry3d tcp0 = kinematics_->tcp_pose(q0);
  parts_.clear();
  for (const geometry::Capsule& c : humans) {
    const double now = body_.distance(q0, std::span(&c, 1), held).distance;
    v.nearest_m = std::min(v.nearest_m, now);
    parts_.push_back({now, now, 0.0});
  }
  const std::size_t n = humans.size();
  for (int k = 1; k <= kSamples; ++k) {
    trajectory.evaluate(at(tau + sign * h * k / kSamples), q, qd, qdd);
    const model::JointVector qk = joints_of(q);
    const Eigen::Isometry3d tcpk = kinematics_->tcp_pose(qk);
    perception::HeldObject moved;
    if (held) {
      moved = *held;
      moved.pose = tcpk * tcp0.inverse() * held->pose;
    }
    const double displacement = (tcpk.translation() - tcp0.translation()).norm();
    for (std::size_t i = 0; i < n; ++i) {
      const double ahead = body_.distance(qk, std::span(&humans[i], 1), held ? &moved : nullptr).distance;
      parts_.push_back({parts_[i].now_m, ahead, displacement});
    }
  }
  v.worst_gain_m = retreat_margin(std::span(parts_).subspan(n), protective_m, p_.sensor_uncertainty_m);
  if (v.nearest_m <= p_.sensor_uncertainty_m) v.worst_gain_m = -std::numeric_limits<double>::infinity();
  // Rule 4: the look-ahead moves the tcp measurably.
  v.allowed = v.worst_gain_m >= 0.0 && parts_.back().tcp_displacement_m >= kMinMotion;
  return v;
}

}  // namespace heed::controller

#include "heed/controller/trajectory_executor.hpp"

#include <algorithm>
#include <cmath>

namespace heed::controller {

std::optional<SampledTrajectory> SampledTrajectory::from_points(std::vector<msg::TrajectoryPoint> points,
                                                                std::string* error) {
  const auto fail = [&](std::string why) -> std::optional<SampledTrajectory> {
    if (error) *error = std::move(why);
    return std::nullopt;
  };
  if (points.size() < 2) return fail("trajectory has " + std::to_string(points.size()) + " samples, needs at least 2");
  if (points.front().time != 0.0) return fail("trajectory starts at t = " + std::to_string(points.front().time) + ", must start at 0");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!std::isfinite(p.time)) return fail("sample " + std::to_string(i) + ": time is not finite");
    if (i > 0 && !(p.time > points[i - 1].time))
      return fail("sample " + std::to_string(i) + ": time " + std::to_string(p.time) + " is not after " +
                  std::to_string(points[i - 1].time));
    for (int j = 0; j < msg::kArmJoints; ++j)
      if (!std::isfinite(p.position[j]) || !std::isfinite(p.velocity[j]) || !std::isfinite(p.acceleration[j]))
        return fail("sample " + std::to_string(i) + ", joint " + std::to_string(j + 1) + ": value is not finite");
  }
  SampledTrajectory t;
  t.points_ = std::move(points);
  return t;
}

void SampledTrajectory::evaluate(double t, msg::ArmVector& position, msg::ArmVector& velocity,
                                 msg::ArmVector& acceleration) const {
  if (points_.empty()) return;
  t = std::clamp(t, 0.0, duration());
  // Binary search for the segment [i, i+1] holding t.
  auto it = std::upper_bound(points_.begin(), points_.end(), t,
                             [](double value, const msg::TrajectoryPoint& p) { return value < p.time; });
  std::size_t i = it == points_.begin() ? 0 : static_cast<std::size_t>(it - points_.begin()) - 1;
  if (i + 1 >= points_.size()) i = points_.size() - 2;
  const auto& a = points_[i];
  const auto& b = points_[i + 1];
  const double h = b.time - a.time;
  const double s = (t - a.time) / h;
  const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  for (int j = 0; j < msg::kArmJoints; ++j) {
    // Quintic Hermite: matches position, velocity and acceleration at both ends.
    const double dp = b.position[j] - a.position[j];
    const double v0 = a.velocity[j] * h, v1 = b.velocity[j] * h;
    const double a0 = a.acceleration[j] * h * h, a1 = b.acceleration[j] * h * h;
    const double c0 = a.position[j], c1 = v0, c2 = 0.5 * a0;
    const double c3 = 10 * dp - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1;
    const double c4 = -15 * dp + 8 * v0 + 7 * v1 + 1.5 * a0 - a1;
    const double c5 = 6 * dp - 3 * v0 - 3 * v1 - 0.5 * a0 + 0.5 * a1;
    position[j] = c0 + c1 * s + c2 * s2 + c3 * s3 + c4 * s4 + c5 * s5;
    velocity[j] = (c1 + 2 * c2 * s + 3 * c3 * s2 + 4 * c4 * s3 + 5 * c5 * s4) / h;
    acceleration[j] = (2 * c2 + 6 * c3 * s + 12 * c4 * s2 + 20 * c5 * s3) / (h * h);
  }
}

double AlphaFilter::update(double target, double dt) {
  target = std::clamp(target, -1.0, 1.0);
  const double a = limits_.accel_max;
  const double error = target - value_;
  // The fastest rate from which we can still brake to zero rate exactly at the
  // target, braking by a·dt per step: v²/(2a) + v·dt/2 = |e| (the discrete form of
  // v = sqrt(2·a·|e|)), capped by rate_max. Step the rate toward it by at most
  // a·dt: a bounded second derivative.
  const double reachable = a * (std::sqrt(dt * dt / 4.0 + 2.0 * std::abs(error) / a) - dt / 2.0);
  const double desired = std::copysign(std::min(limits_.rate_max, reachable), error);
  const double max_change = a * dt;
  rate_ += std::clamp(desired - rate_, -max_change, max_change);
  double next = value_ + rate_ * dt;
  // Arrive without overshoot: close enough to stop within one step.
  if ((error > 0 && next >= target) || (error < 0 && next <= target) ||
      (std::abs(error) < 1e-12 && std::abs(rate_) <= max_change)) {
    next = target;
    rate_ = 0.0;
  }
  value_ = next;
  return value_;
}

TrajectoryExecutor::TrajectoryExecutor(AlphaLimits limits) : filter_(limits, 0.0) {}

void TrajectoryExecutor::load(SampledTrajectory trajectory) {
  trajectory_ = std::move(trajectory);
  tau_ = 0.0;
}

void TrajectoryExecutor::clear(const msg::ArmVector& hold_position) {
  trajectory_ = SampledTrajectory{};
  tau_ = 0.0;
  hold_ = hold_position;
}

ExecutorOutput TrajectoryExecutor::step(double alpha, bool emergency_stop, double dt) {
  ExecutorOutput out;
  const double target = emergency_stop ? 0.0 : alpha;
  const double alpha_s = filter_.update(target, dt);
  out.alpha_s = alpha_s;
  if (trajectory_.empty()) {
    out.position = hold_;
    out.at_rest = true;
    return out;
  }
  const double duration = trajectory_.duration();
  tau_ = std::clamp(tau_ + alpha_s * dt, 0.0, duration);  // Eq. 20
  msg::ArmVector velocity{}, acceleration{};
  trajectory_.evaluate(tau_, out.position, velocity, acceleration);
  const bool clamped = (tau_ <= 0.0 && alpha_s <= 0.0) || (tau_ >= duration && alpha_s >= 0.0);
  const double speed = clamped ? 0.0 : alpha_s;
  const double rate = clamped ? 0.0 : filter_.rate();
  for (int j = 0; j < msg::kArmJoints; ++j) {
    out.velocity[j] = velocity[j] * speed;
    out.acceleration[j] = acceleration[j] * speed * speed + velocity[j] * rate;
  }
  out.tau = tau_;
  out.progress = duration > 0 ? tau_ / duration : 1.0;
  out.active = true;
  out.finished = tau_ >= duration;
  out.at_rest = clamped || (alpha_s == 0.0 && filter_.rate() == 0.0);
  return out;
}

}  // namespace heed::controller

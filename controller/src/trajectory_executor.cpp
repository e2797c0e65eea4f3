#include "heed/controller/trajectory_executor.hpp"

#include <algorithm>
#include <cmath>

#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/controller/separation_monitor.hpp"

namespace heed::controller {

Result<SampledTrajectory> SampledTrajectory::from_points(std::vector<msg::TrajectoryPoint> points) {
  const auto fail = [](std::string why) -> Result<SampledTrajectory> { return Error{std::move(why)}; };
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
  t.coefficients_.resize(t.points_.size() - 1);
  for (std::size_t i = 0; i + 1 < t.points_.size(); ++i) {
    const auto& a = t.points_[i];
    const auto& b = t.points_[i + 1];
    const double h = b.time - a.time;
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
      // Quintic Hermite: matches position, velocity and acceleration at both ends.
      const double dp = b.position[j] - a.position[j];
      const double v0 = a.velocity[j] * h, v1 = b.velocity[j] * h;
      const double a0 = a.acceleration[j] * h * h, a1 = b.acceleration[j] * h * h;
      t.coefficients_[i][j] = {a.position[j],
                               v0,
                               0.5 * a0,
                               10 * dp - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1,
                               -15 * dp + 8 * v0 + 7 * v1 + 1.5 * a0 - a1,
                               6 * dp - 3 * v0 - 3 * v1 - 0.5 * a0 + 0.5 * a1};
    }
  }
  return t;
}

std::size_t SampledTrajectory::segment_of(double t, std::size_t hint) const {
  const std::size_t last = points_.size() - 2;
  if (hint > last) hint = last;
  // Near the hint (τ moves little between calls): walk; else binary search.
  for (int k = 0; k < 4; ++k) {
    if (t < points_[hint].time && hint > 0) {
      --hint;
    } else if (t > points_[hint + 1].time && hint < last) {
      ++hint;
    } else {
      return hint;
    }
  }
  auto it = std::upper_bound(points_.begin(), points_.end(), t,
                             [](double value, const msg::TrajectoryPoint& p) { return value < p.time; });
  std::size_t i = it == points_.begin() ? 0 : static_cast<std::size_t>(it - points_.begin()) - 1;
  return std::min(i, last);
}

void SampledTrajectory::evaluate(double t, msg::ArmVector& position, msg::ArmVector& velocity,
                                 msg::ArmVector& acceleration) const {
  if (points_.empty()) return;
  t = std::clamp(t, 0.0, duration());
  const std::size_t i = segment_of(t, points_.size() / 2);
  const double h = points_[i + 1].time - points_[i].time;
  const double s = (t - points_[i].time) / h;
  for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
    const auto& c = coefficients_[i][j];
    position[j] = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    velocity[j] = (c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))) / h;
    acceleration[j] = (2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))) / (h * h);
  }
}

void SampledTrajectory::velocity(double t, msg::ArmVector& velocity, std::size_t& segment) const {
  if (points_.empty()) {
    velocity = {};
    return;
  }
  t = std::clamp(t, 0.0, duration());
  segment = segment_of(t, segment);
  const std::size_t i = segment;
  const double h = points_[i + 1].time - points_[i].time;
  const double s = (t - points_[i].time) / h;
  for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
    const auto& c = coefficients_[i][j];
    velocity[j] = (c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))) / h;
  }
}

double AlphaFilter::desired_rate(double error, const AlphaLimits& limits, double dt) {
  const double a = limits.accel_max;
  // The fastest rate from which we can still brake to zero rate exactly at the
  // target, braking by a·dt per step: v²/(2a) + v·dt/2 = |e| (the discrete form of
  // v = sqrt(2·a·|e|)), capped by rate_max.
  const double reachable = a * (std::sqrt(dt * dt / 4.0 + 2.0 * std::abs(error) / a) - dt / 2.0);
  return std::copysign(std::min(limits.rate_max, reachable), error);
}

double AlphaFilter::update(double target, double dt) {
  target = std::clamp(target, -1.0, 1.0);
  const double error = target - value_;
  // Step the rate toward the braking curve by at most a·dt: a bounded second derivative.
  const double desired = desired_rate(error, limits_, dt);
  const double max_change = limits_.accel_max * dt;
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

MotionLimits MotionLimits::from_config(const config::Config& c, const model::RobotModel& robot) {
  MotionLimits m;
  const model::JointVector v = robot.velocity_limits();
  const double scale = c.number("motion.velocity_scale");
  for (int j = 0; j < msg::kArmJoints; ++j) m.velocity_max[static_cast<std::size_t>(j)] = v[j] * scale;
  m.acceleration_max = c.number("motion.acceleration_max");
  m.jerk_max = c.number("motion.jerk_max");
  m.ee_speed_max = c.number("motion.ee_speed_max");
  m.alpha = AlphaLimits{c.number("motion.alpha_rate_max"), c.number("motion.alpha_accel_max")};
  return m;
}

namespace {
// The speed law's α bounds are a little below what the fastest joint can follow, so
// that its braking curve is one the joint-clamped steps can keep to.
constexpr double kLawMargin = 0.95;
// The look-ahead's extra trajectory time per unit α_s (s), beyond R/U.
constexpr double kLookAheadExtra = 0.05;
// The longest stop the shield simulates (steps): beyond it a stop counts as infeasible.
constexpr int kMaxStopSteps = 20000;
// The joint clamps aim this fraction inside each bound, so that the rounding of the
// clamped step (and of its τ', taken from the previous pass) stays inside it.
constexpr double kAimInside = 1e-7;
// The checks on the command stream allow this fraction of each bound for rounding.
constexpr double kCheckTolerance = 1e-9;
// The plan lengths tried (steps), and how long a failed length waits before it is tried again.
constexpr int kLongPlan = 64, kShortPlan = 8;
constexpr int kLongWait = 8, kShortWait = 2;
// The load-time cap on α_s: its margin over the grid's largest differences, and how
// often it is lowered at most.
constexpr double kCapMargin = 1.01;
constexpr int kCapIterations = 8;
// Values below this are treated as zero in the look-ahead's divisions.
constexpr double kNegligible = 1e-9;
// A bound that does not bind (finite, so that no product makes a NaN).
constexpr double kUnbounded = 1e300;

}  // namespace

TrajectoryExecutor::TrajectoryExecutor(MotionLimits limits, const model::ArmKinematics* kinematics)
    : limits_(limits), kinematics_(kinematics), effective_(limits.alpha) {}

void TrajectoryExecutor::stream_peaks(double delta, double& accel, double& jerk) const {
  accel = jerk = 0.0;
  if (!(delta > 0.0)) return;
  // TR' on a grid δ/8 apart over [0, T] (a ring of the last 17 values). The hold
  // before 0 and after T is left out: a planned trajectory starts and ends at rest in
  // velocity and acceleration, so the hold continues it.
  constexpr int kPerStep = 8, kRing = 2 * kPerStep + 1;
  const double grid = delta / kPerStep;
  const double T = trajectory_.duration();
  const long n = static_cast<long>(std::floor(T / grid));
  std::array<msg::ArmVector, kRing> ring{};
  std::size_t segment = 0;
  for (long i = 0; i <= n; ++i) {
    msg::ArmVector& v = ring[static_cast<std::size_t>(i % kRing)];
    trajectory_.velocity(i * grid, v, segment);
    if (i < kPerStep) continue;
    const msg::ArmVector& back1 = ring[static_cast<std::size_t>((i - kPerStep) % kRing)];
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) accel = std::max(accel, std::abs(v[j] - back1[j]));
    if (i < 2 * kPerStep) continue;
    const msg::ArmVector& back2 = ring[static_cast<std::size_t>((i - 2 * kPerStep) % kRing)];
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) jerk = std::max(jerk, std::abs(v[j] - 2 * back1[j] + back2[j]));
  }
  accel /= delta;
  jerk /= delta * delta;
}

void TrajectoryExecutor::start_loaded(SampledTrajectory trajectory) {
  trajectory_ = std::move(trajectory);
  tau_ = 0.0;
  segment_ = 0;
  stopping_ = false;
  plan_left_ = 0;
  plan_length_ = 0;
  plan_target_ = 0.0;
  long_wait_ = short_wait_ = 0;
  cached_step_ = -1;
  // The speed law's bounds: what the fastest joint of this trajectory can follow.
  double v_peak = 0.0;
  ee_full_max_ = 0.0;
  const double T = trajectory_.duration();
  const int n = std::max(2, static_cast<int>(std::ceil(T / 0.002)));
  msg::ArmVector q{}, qd{}, qdd{};
  double velocity_ratio = 0.0;  // max |TR'_j| / v_max,j
  for (int i = 0; i <= n; ++i) {
    trajectory_.evaluate(T * i / n, q, qd, qdd);
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
      v_peak = std::max(v_peak, std::abs(qd[j]));
      velocity_ratio = std::max(velocity_ratio, std::abs(qd[j]) / limits_.velocity_max[j]);
    }
    if (kinematics_) {
      model::JointVector qj, qdj;
      for (int j = 0; j < msg::kArmJoints; ++j) {
        qj[j] = q[static_cast<std::size_t>(j)];
        qdj[j] = qd[static_cast<std::size_t>(j)];
      }
      ee_full_max_ = std::max(ee_full_max_, (kinematics_->tcp_jacobian(qj).topRows<3>() * qdj).norm());
    }
  }
  // Per sample, the look-ahead's bounds on α̇_s as lines in α_s² (see control()).
  const auto& points = trajectory_.points();
  lookahead_.assign(points.size(), LookAhead{});
  for (std::size_t i = 0; i < points.size(); ++i) {
    LookAhead& d = lookahead_[i];
    d.accel_offset.fill(kUnbounded);
    d.jerk_offset.fill(kUnbounded);
    const bool has_next = i + 1 < points.size();
    const double h = has_next ? points[i + 1].time - points[i].time : 1.0;
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
      const double f1 = points[i].velocity[j], f2 = points[i].acceleration[j];
      const double f3 = has_next ? (points[i + 1].acceleration[j] - f2) / h : 0.0;
      if (std::abs(f1) > kNegligible) {
        d.accel_slope[j] = f2 / f1;
        d.accel_offset[j] = limits_.acceleration_max / std::abs(f1);
      }
      if (std::abs(f2) > kNegligible) {
        d.jerk_slope[j] = f3 / (3 * f2);
        d.jerk_offset[j] = (limits_.jerk_max + 0.5 * limits_.alpha.accel_max * std::abs(f1)) / std::abs(3 * f2);
      }
    }
  }
  effective_ = limits_.alpha;
  if (v_peak > 1e-9) {
    effective_.rate_max = kLawMargin * std::min(limits_.alpha.rate_max, limits_.acceleration_max / v_peak);
    effective_.accel_max = kLawMargin * std::min(limits_.alpha.accel_max, limits_.jerk_max / v_peak);
  }
  // Between the 2 ms checks the speed may be a little higher: 1 % margin (end effector
  // and joint velocity).
  alpha_cap_ = ee_full_max_ > 1e-9 ? std::min(1.0, limits_.ee_speed_max / (1.01 * ee_full_max_)) : 1.0;
  if (velocity_ratio > 1e-12) alpha_cap_ = std::min(alpha_cap_, 1.0 / (1.01 * velocity_ratio));
  // At a constant α_s the command stream is y_k = α_s·TR'(τ_0 + k·α_s·Δt): its first
  // and second differences are α_s² and α_s³ times those of TR' with the step
  // δ = α_s·Δt (averages of TR″ and TR‴ over δ and 2δ). Their largest values for the
  // step of the candidate cap (over every τ, a grid δ/8 apart, with a margin for
  // between the grid points) lower the cap until the stream keeps a_max and j_max.
  const double dt = plan_dt_;
  for (int iteration = 0; iteration < kCapIterations && alpha_cap_ > 0.0; ++iteration) {
    double accel = 0.0, jerk = 0.0;
    stream_peaks(alpha_cap_ * dt, accel, jerk);
    const double a_ratio = alpha_cap_ * alpha_cap_ * accel * kCapMargin / limits_.acceleration_max;
    const double j_ratio = alpha_cap_ * alpha_cap_ * alpha_cap_ * jerk * kCapMargin / limits_.jerk_max;
    if (a_ratio <= 1.0 && j_ratio <= 1.0) break;
    // Shrinking α_s shrinks δ, which can raise the averages a little: aim 0.2 % lower.
    alpha_cap_ *= std::min(a_ratio > 1.0 ? 1.0 / std::sqrt(a_ratio) : 1.0, j_ratio > 1.0 ? 1.0 / std::cbrt(j_ratio) : 1.0) *
                  0.998;
  }
  // A trajectory starts at rest (TR'(0) = 0): at τ = 0 α_s does not move the arm, so
  // it starts within the cap, at rest in α̇_s.
  alpha_s_ = std::clamp(alpha_s_, -alpha_cap_, alpha_cap_);
  alpha_rate_ = 0.0;
  // The invariant from the start: the stop law from here verifies, or α_s starts at 0
  // (at rest, where the stop law is trivially within the bounds).
  if (!simulate(state(), 0.0, 0, plan_dt_)) alpha_s_ = 0.0;
}

void TrajectoryExecutor::load(SampledTrajectory trajectory) {
  const bool moving = !trajectory_.empty() &&
                      std::any_of(y0_.begin(), y0_.end(), [](double x) { return x != 0.0; });
  if (moving) {
    next_ = std::move(trajectory);
    stopping_ = true;
    return;
  }
  next_.reset();
  start_loaded(std::move(trajectory));
}

void TrajectoryExecutor::clear(const msg::ArmVector& hold_position) {
  trajectory_ = SampledTrajectory{};
  next_.reset();
  tau_ = 0.0;
  segment_ = 0;
  stopping_ = false;
  hold_ = hold_position;
  y0_ = {};
  y1_ = {};
  effective_ = limits_.alpha;
  alpha_cap_ = 1.0;
  plan_left_ = 0;
  plan_length_ = 0;
  plan_target_ = 0.0;
  cached_step_ = -1;
}

void TrajectoryExecutor::stop_smoothly() {
  if (!trajectory_.empty()) stopping_ = true;
}

double TrajectoryExecutor::control(const State& s, double target, double dt) const {
  const AlphaLimits& law = effective_;
  const double desired_free = AlphaFilter::desired_rate(target - s.v, law, dt);
  // Look-ahead on the acceleration bound: over the trajectory time the arm covers
  // while α̇_s could still be brought to zero (R/U ahead, in the direction of motion),
  // α̇_s stays where every joint's TR″·α_s² + TR′·α̇_s is within a_max at every sample:
  // a braking that a joint's own braking phase ahead would push beyond its bound
  // eases off before it gets there.
  double desired = desired_free;
  if (!trajectory_.empty()) {
    const auto& points = trajectory_.points();
    const double reach = std::abs(s.v) * (law.rate_max / law.accel_max + kLookAheadExtra);
    const double from = s.v >= 0 ? s.tau : s.tau - reach, to = s.v >= 0 ? s.tau + reach : s.tau;
    std::size_t i = trajectory_.segment_of(std::max(0.0, from), s.segment);
    double a_lo = -law.rate_max, a_hi = law.rate_max;
    const double v2 = s.v * s.v;
    // 1/|α_s| for the jerk bound's offset; near α_s = 0 the bound is void.
    const double inv_v = std::abs(s.v) > kNegligible ? 1.0 / std::abs(s.v) : 1.0 / kNegligible;
    // Every bound is an interval around 0 at worst clamped to 0 (the law may always
    // hold α̇_s), so the largest lower end and the smallest upper end are taken first
    // and clamped after: max_i min(x_i, 0) = min(max_i x_i, 0).
    double x_max = -kUnbounded, y_min = kUnbounded;
    for (; i < points.size() && points[i].time <= to + 1e-12; ++i) {
      const LookAhead& d = lookahead_[i];
      for (std::size_t k = 0; k < msg::kArmJoints; ++k) {
        const double c1 = d.accel_slope[k] * v2, c2 = d.jerk_slope[k] * v2;
        const double w2 = d.jerk_offset[k] * inv_v;
        x_max = std::max(x_max, std::max(-c1 - d.accel_offset[k], -c2 - w2));
        y_min = std::min(y_min, std::min(-c1 + d.accel_offset[k], -c2 + w2));
      }
    }
    a_lo = std::max(a_lo, std::min(x_max, 0.0));
    a_hi = std::min(a_hi, std::max(y_min, 0.0));
    desired = std::clamp(desired, a_lo, a_hi);
  }

  const double U = law.accel_max;
  const double u_law = std::clamp((desired - s.a) / dt, -U, U);
  if (trajectory_.empty()) return u_law;
  // The joints: the next command is y = TR'(τ')·w with w = v + (a + u·dt)·dt and
  // τ' = τ + w·dt. For a given τ' it is linear in u; τ' is taken at the law's u, then,
  // if that is clamped, at the clamped u (at most three passes: u moves τ' by u·dt³,
  // so the last pass is exact to rounding).
  const double w0 = s.v + s.a * dt;
  const double k_dt2 = dt * dt;
  const double inside = 1.0 - kAimInside;
  const double A = limits_.acceleration_max * dt * inside;
  const double J = limits_.jerk_max * dt * dt * inside;
  double u = u_law;
  for (int pass = 0; pass < 3; ++pass) {
    const double tau_next = std::clamp(s.tau + (w0 + u * k_dt2) * dt, 0.0, trajectory_.duration());
    msg::ArmVector g{};
    std::size_t segment = s.segment;
    trajectory_.velocity(tau_next, g, segment);
    // Beyond the law's own U the joints may ask for up to the α bounds themselves
    // (to cancel the TR‴·α_s³ and 3·TR″·α_s·α̇_s terms of a joint that TR′ barely moves).
    const double U_alpha = limits_.alpha.accel_max, R_alpha = limits_.alpha.rate_max;
    double lo = std::max(-U_alpha, (-R_alpha - s.a) / dt), hi = std::min(U_alpha, (R_alpha - s.a) / dt);
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
      const double k = g[j] * k_dt2;
      if (std::abs(k) < 1e-15) continue;
      const double V = limits_.velocity_max[j] * inside;
      const double extrapolated = 2 * s.y0[j] - s.y1[j];
      double y_lo = std::max({-V, s.y0[j] - A, extrapolated - J});
      double y_hi = std::min({V, s.y0[j] + A, extrapolated + J});
      if (y_lo > y_hi) y_lo = y_hi = 0.5 * (y_lo + y_hi);  // no step keeps this joint inside: the nearest
      const double base = g[j] * w0;
      double u_lo = (y_lo - base) / k, u_hi = (y_hi - base) / k;
      if (k < 0) std::swap(u_lo, u_hi);
      lo = std::max(lo, u_lo);
      hi = std::min(hi, u_hi);
    }
    const double next = lo <= hi ? std::clamp(u_law, lo, hi) : 0.5 * (lo + hi);
    // τ' was taken at this very u: exact.
    if (next == u) break;
    u = next;
  }
  return u;
}

void TrajectoryExecutor::advance(State& s, double u, double target, double dt, msg::ArmVector& y, bool& ok) const {
  const double before = s.v;
  const double tau_before = s.tau;
  s.a += u * dt;
  s.v += s.a * dt;
  const double duration = trajectory_.duration();
  const double A = limits_.acceleration_max * dt * (1.0 + kCheckTolerance);
  const double J = limits_.jerk_max * dt * dt * (1.0 + kCheckTolerance);
  // The command for α_s = v after this step, and whether it keeps the bounds.
  const auto command = [&](double v, std::size_t& segment, double& tau, msg::ArmVector& out) {
    if (trajectory_.empty()) {
      out = {};
      return true;
    }
    tau = std::clamp(tau_before + v * dt, 0.0, duration);
    msg::ArmVector g{};
    trajectory_.velocity(tau, g, segment);
    // Held at an end (the trajectory is at rest there): no motion.
    if ((tau >= duration && v >= 0.0) || (tau <= 0.0 && v <= 0.0)) g = {};
    bool within = std::abs(v) <= alpha_cap_ * (1.0 + kCheckTolerance);
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
      out[j] = g[j] * v;
      if (std::abs(out[j]) > limits_.velocity_max[j] * (1.0 + kCheckTolerance) || std::abs(out[j] - s.y0[j]) > A ||
          std::abs(out[j] - 2 * s.y0[j] + s.y1[j]) > J)
        within = false;
    }
    return within;
  };
  // Arrive without overshoot (AlphaFilter's rule): a step that reaches or crosses the
  // target ends on it, at rest in α̇_s, if that landing keeps the command within the
  // bounds; otherwise it goes on past the target and turns round. Landing on 0 also
  // needs the rest after it within the bounds: the zero command that follows differs
  // from the landing's by the command before it (|q̇_{k−1}| ≤ j_max·Δt²).
  bool reached = (before - target) * (s.v - target) <= 0.0;
  if (reached && target == 0.0)
    for (std::size_t j = 0; j < msg::kArmJoints; ++j)
      if (std::abs(s.y0[j]) > J) reached = false;
  if (reached) {
    std::size_t segment = s.segment;
    double tau = s.tau;
    msg::ArmVector landed{};
    if (command(target, segment, tau, landed)) {
      s.v = target;
      s.a = 0.0;
      s.tau = tau;
      s.segment = segment;
      y = landed;
      s.y1 = s.y0;
      s.y0 = y;
      return;
    }
  }
  if (!command(s.v, s.segment, s.tau, y)) ok = false;
  s.y1 = s.y0;
  s.y0 = y;
}

bool TrajectoryExecutor::at_rest_state(const State& s) const {
  if (s.v == 0.0 && s.a == 0.0) {
    // Commands zero from here on: within the bounds if the one before the last zero
    // command was within j_max·Δt² of it (a landing on 0 makes sure of it).
    const double J = limits_.jerk_max * plan_dt_ * plan_dt_ * (1.0 + kCheckTolerance);
    for (std::size_t j = 0; j < msg::kArmJoints; ++j)
      if (s.y0[j] != 0.0 || std::abs(s.y1[j]) > J) return trajectory_.empty();
    return true;
  }
  if (trajectory_.empty()) return false;
  // Held at the end it moves toward, every command zero: the stop law takes α_s to 0
  // without overshoot and without a command (the trajectory does not move there).
  const bool held = (s.tau >= trajectory_.duration() && s.v >= 0.0 && s.a >= 0.0) ||
                    (s.tau <= 0.0 && s.v <= 0.0 && s.a <= 0.0);
  if (!held) return false;
  for (std::size_t j = 0; j < msg::kArmJoints; ++j)
    if (s.y0[j] != 0.0 || s.y1[j] != 0.0) return false;
  return true;
}

bool TrajectoryExecutor::simulate(State s, double target, int track, double dt, StopProfile* profile) const {
  ++counters_.simulations;
  bool ok = true;
  msg::ArmVector y{};
  const double tau0 = s.tau;
  int steps = 0;
  for (; steps < track; ++steps) {
    advance(s, control(s, target, dt), target, dt, y, ok);
    if (!ok) break;
  }
  while (ok && !at_rest_state(s)) {
    if (steps >= kMaxStopSteps) {
      ok = false;
      break;
    }
    advance(s, control(s, 0.0, dt), 0.0, dt, y, ok);
    ++steps;
  }
  counters_.simulated_steps += steps;
  if (profile) {
    profile->time_s = steps * dt;
    profile->tau_advance = std::abs(s.tau - tau0);
  }
  return ok;
}

TrajectoryExecutor::State TrajectoryExecutor::state() const {
  State s;
  s.tau = tau_;
  s.v = alpha_s_;
  s.a = alpha_rate_;
  s.y0 = y0_;
  s.y1 = y1_;
  s.segment = segment_;
  return s;
}

StopProfile TrajectoryExecutor::stop_profile(double alpha) const {
  alpha = std::abs(alpha);
  if (trajectory_.empty()) return controller::stop_profile(alpha, effective_);
  if (cached_step_ != step_count_) {
    // The stop a demand now would make: the stop law from here when it verifies, else
    // the plan (step() makes the same choice).
    const double dt = plan_dt_;
    const State s = state();
    StopProfile executed;
    if (plan_left_ == 0 || !simulate(s, 0.0, 0, dt, &executed)) simulate(s, plan_target_, plan_left_, dt, &executed);
    cached_stop_ = executed;
    cached_step_ = step_count_;
  }
  const double now = std::abs(alpha_s_);
  const StopProfile law_now = controller::stop_profile(now, effective_);
  const StopProfile law = controller::stop_profile(alpha, effective_);
  const double stretch_time = law_now.time_s > 1e-9 ? std::max(1.0, cached_stop_.time_s / law_now.time_s) : 1.0;
  const double stretch_tau =
      law_now.tau_advance > 1e-12 ? std::max(1.0, cached_stop_.tau_advance / law_now.tau_advance) : 1.0;
  return {law.time_s * stretch_time, law.tau_advance * stretch_tau};
}

ExecutorOutput TrajectoryExecutor::step(double alpha, bool emergency_stop, double dt) {
  ExecutorOutput out;
  ++step_count_;
  if (!std::isfinite(alpha)) alpha = 0.0;
  const double target = (emergency_stop || stopping_) ? 0.0 : std::clamp(alpha, -alpha_cap_, alpha_cap_);
  State s = state();
  if (dt != plan_dt_) {
    // A plan holds for the step it was simulated with (in the controller dt is fixed,
    // so this is the first step): from here the stop law.
    plan_dt_ = dt;
    plan_left_ = 0;
  }
  if (long_wait_ > 0) --long_wait_;
  if (short_wait_ > 0) --short_wait_;
  // The law's target this step: the executive's when a plan toward it verifies, else
  // the verified plan's (its target, then the stop law).
  double law_target = plan_left_ > 0 ? plan_target_ : 0.0;
  if (trajectory_.empty()) {
    law_target = target;  // no joints to keep: the α law alone
  } else if (target == 0.0) {
    if (plan_left_ > 0 && (at_rest_state(s) || simulate(s, 0.0, 0, dt))) plan_left_ = 0;
    law_target = plan_left_ > 0 ? plan_target_ : 0.0;
  } else if (!(target == plan_target_ && plan_left_ > plan_length_ / 2)) {
    for (int length : {kLongPlan, kShortPlan, 1}) {
      if ((length == kLongPlan && long_wait_ > 0) || (length == kShortPlan && short_wait_ > 0)) continue;
      if (simulate(s, target, length, dt)) {
        plan_target_ = target;
        plan_left_ = plan_length_ = length;
        break;
      }
      if (length == kLongPlan) long_wait_ = kLongWait;
      if (length == kShortPlan) short_wait_ = kShortWait;
    }
    law_target = plan_left_ > 0 ? plan_target_ : 0.0;
  } else {
    law_target = plan_target_;
  }
  if (plan_left_ > 0 && !trajectory_.empty()) --plan_left_;
  msg::ArmVector y{};
  bool ok = true;
  advance(s, control(s, law_target, dt), law_target, dt, y, ok);
  tau_ = s.tau;
  alpha_s_ = s.v;
  alpha_rate_ = s.a;
  y1_ = s.y1;
  y0_ = s.y0;
  segment_ = s.segment;
  out.alpha_s = alpha_s_;
  if (trajectory_.empty()) {
    out.position = hold_;
    out.at_rest = true;
    return out;
  }
  const double duration = trajectory_.duration();
  msg::ArmVector velocity{}, acceleration{};
  trajectory_.evaluate(tau_, out.position, velocity, acceleration);
  const bool clamped = (tau_ <= 0.0 && alpha_s_ <= 0.0) || (tau_ >= duration && alpha_s_ >= 0.0);
  for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
    out.velocity[j] = y[j];
    out.acceleration[j] = clamped ? 0.0 : acceleration[j] * alpha_s_ * alpha_s_ + velocity[j] * alpha_rate_;
  }
  out.tau = tau_;
  out.progress = duration > 0 ? tau_ / duration : 1.0;
  out.active = true;
  out.finished = tau_ >= duration;
  out.at_rest = clamped || (alpha_s_ == 0.0 && alpha_rate_ == 0.0);
  if (stopping_ && out.at_rest && std::all_of(y0_.begin(), y0_.end(), [](double x) { return x == 0.0; })) {
    // Brought to rest: start the trajectory loaded meanwhile, or hold here.
    if (next_) {
      SampledTrajectory t = std::move(*next_);
      next_.reset();
      start_loaded(std::move(t));
    } else {
      const msg::ArmVector here = out.position;
      clear(here);
    }
    out.finished = false;
  }
  return out;
}

}  // namespace heed::controller

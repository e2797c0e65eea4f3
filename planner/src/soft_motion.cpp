// Soft-motion trajectories: constant-velocity segments joined by jerk-limited blends.
//
// Model. Knots q_0 .. q_{K-1} (start, vias, goal) with times t_i; segment k runs from
// knot k to k+1 at the constant velocity v_k = (q_{k+1} - q_k) / d_k, d_k = t_{k+1} - t_k,
// with v_{-1} = v_{K-1} = 0 (rest). Around knot i the velocity changes from v_{i-1} to
// v_i over [t_i - h_i, t_i + h_i] as v(t) = v_{i-1} + Δv_i Ψ(u), u = t - t_i + h_i,
// where ψ = Ψ' is a unit-area symmetric trapezoid (ramp r_i, plateau, ramp r_i). The
// same ψ for every joint keeps them synchronised; the symmetry makes the blend end
// exactly on the next segment's line. Bounds: |v| stays between |v_{i-1}| and |v_i|;
// |a| = |Δv| / (2h - r) and |j| = |Δv| / ((2h - r) r), which the blend sizing keeps
// within each joint's limits. The start and goal blends (from and to rest) lie on the
// straight path; so do the blends of a via point where the trajectory stops (the via
// point is then a doubled knot joined by a zero-length segment).
//
// Durations. d_k starts at the velocity-limited minimum; while blends overlap
// (h_k + h_{k+1} > d_k) the segment is lengthened to the smallest feasible d_k (a
// bisection, neighbours fixed), sweeping until nothing changes. For one segment this is
// the time-optimal jerk-limited rest-to-rest profile (the double-S) of the limiting joint.
#include "heed/planner/soft_motion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace heed::planner {

namespace {

constexpr double kTiny = 1e-12;

std::string fmt(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

// Blend shape for a velocity change: total duration 2h and ramp r, minimal under
// |Δv_j| <= a_j (2h - r) and |Δv_j| <= j_j (2h - r) r for every joint.
struct BlendShape {
  double half = 0.0;
  double ramp = 0.0;
};

BlendShape size_blend(const double* v_in, const double* v_out, const SoftMotionInput& in,
                      int dofs) {
  double ra = 0.0;  // max |Δv|/a: the plateau-plus-ramp time the accelerations need
  double rj = 0.0;  // max |Δv|/j
  for (int j = 0; j < dofs; ++j) {
    const double dv = std::abs(v_out[j] - v_in[j]);
    const auto ju = static_cast<std::size_t>(j);
    ra = std::max(ra, dv / in.max_acceleration[ju]);
    rj = std::max(rj, dv / in.max_jerk[ju]);
  }
  if (ra <= kTiny && rj <= kTiny) return {};
  // Minimise T = x + r with x = T - r >= ra and r >= rj / x.
  const double sqrt_rj = std::sqrt(rj);
  double x = 0.0;
  double r = 0.0;
  if (sqrt_rj >= ra) {
    x = sqrt_rj;  // triangular acceleration: the jerk limit binds
    r = sqrt_rj;
  } else {
    x = ra;  // trapezoid: the acceleration limit binds
    r = rj / ra;
  }
  return {0.5 * (x + r), r};
}

// Knot-graph working data for the duration solve.
struct Solver {
  const SoftMotionInput& in;
  int dofs;
  int knots;
  const std::vector<double>& q;  // knots × dofs
  std::vector<double> d;         // segment durations
  std::vector<double> v;         // (knots + 1) × dofs velocities: rest, segments, rest

  const double* qk(int i) const { return q.data() + static_cast<std::ptrdiff_t>(i) * dofs; }
  double* vk(int k) { return v.data() + static_cast<std::ptrdiff_t>(k + 1) * dofs; }

  void set_velocity(int k, double duration) {
    double* out = vk(k);
    const double* a = qk(k);
    const double* b = qk(k + 1);
    for (int j = 0; j < dofs; ++j) out[j] = duration > kTiny ? (b[j] - a[j]) / duration : 0.0;
  }

  BlendShape blend(int i) { return size_blend(vk(i - 1), vk(i), in, dofs); }

  // h_k + h_{k+1} - d for segment k at duration `duration` (neighbours fixed).
  double overlap(int k, double duration) {
    set_velocity(k, duration);
    return blend(k).half + blend(k + 1).half - duration;
  }

  void solve() {
    const int segments = knots - 1;
    d.assign(static_cast<std::size_t>(segments), 0.0);
    v.assign(static_cast<std::size_t>(knots + 1) * static_cast<std::size_t>(dofs), 0.0);
    for (int k = 0; k < segments; ++k) {
      double dk = 0.0;
      const double* a = qk(k);
      const double* b = qk(k + 1);
      for (int j = 0; j < dofs; ++j)
        dk = std::max(dk, std::abs(b[j] - a[j]) / in.max_velocity[static_cast<std::size_t>(j)]);
      d[static_cast<std::size_t>(k)] = dk;
      set_velocity(k, dk);
    }
    for (int sweep = 0; sweep < 64; ++sweep) {
      bool changed = false;
      for (int k = 0; k < segments; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        const double lo0 = d[ku];
        if (overlap(k, lo0) <= 1e-12 * std::max(1.0, lo0)) {
          set_velocity(k, lo0);
          continue;
        }
        double hi = std::max(lo0 * 2.0, 1e-6);
        while (overlap(k, hi) > 0.0) hi *= 2.0;
        double lo = lo0;
        for (int it = 0; it < 60 && hi - lo > 1e-10 * hi; ++it) {
          const double mid = 0.5 * (lo + hi);
          if (overlap(k, mid) > 0.0) lo = mid; else hi = mid;
        }
        d[ku] = hi;
        set_velocity(k, hi);
        changed = true;
      }
      if (!changed) return;
    }
    // Did not settle: stretch every segment until every blend fits (always terminates:
    // stretching lowers the velocities, so blends shrink while segments grow).
    for (int round = 0; round < 200; ++round) {
      bool fits = true;
      for (int k = 0; k < segments && fits; ++k)
        fits = blend(k).half + blend(k + 1).half <= d[static_cast<std::size_t>(k)] * (1 + 1e-12);
      if (fits) return;
      for (int k = 0; k < segments; ++k) {
        d[static_cast<std::size_t>(k)] = std::max(d[static_cast<std::size_t>(k)] * 1.25, 1e-6);
        set_velocity(k, d[static_cast<std::size_t>(k)]);
      }
    }
  }
};

// Normalised blend: Ψ (velocity fraction 0 → 1), ψ = Ψ', ψ' and Φ = ∫Ψ at u ∈ [0, 2h].
struct BlendValue {
  double phi, psi_int, psi, psi_rate;  // Φ, Ψ, ψ, ψ'
};

BlendValue blend_value(double u, double half, double ramp) {
  const double total = 2.0 * half;
  const double peak = 1.0 / (total - ramp);
  auto rising = [&](double w) -> BlendValue {
    if (w <= ramp) {
      const double slope = peak / ramp;
      return {slope * w * w * w / 6.0, 0.5 * slope * w * w, slope * w, slope};
    }
    return {peak * (0.5 * w * w - 0.5 * ramp * w + ramp * ramp / 6.0), peak * (w - 0.5 * ramp),
            peak, 0.0};
  };
  if (u <= half) return rising(std::max(u, 0.0));
  // Second half by symmetry: Ψ(u) = 1 - Ψ(T - u), Φ(u) = T/2 - (T - u) + Φ(T - u).
  const double w = std::max(total - u, 0.0);
  const BlendValue m = rising(w);
  return {half - w + m.phi, 1.0 - m.psi_int, m.psi, -m.psi_rate};
}

Status check_limits(const std::vector<double>& limits, const char* name, std::size_t dofs) {
  if (limits.size() != dofs)
    return Error{std::string(name) + " has " + std::to_string(limits.size()) + " values, expected " +
                 std::to_string(dofs) + " (the size of start)"};
  for (std::size_t j = 0; j < dofs; ++j)
    if (!std::isfinite(limits[j]) || limits[j] <= 0.0)
      return Error{std::string(name) + "[" + std::to_string(j) + "] = " + fmt(limits[j]) +
                   ": must be a finite number > 0"};
  return {};
}

}  // namespace

const char* to_string(SoftMotionStatus status) {
  switch (status) {
    case SoftMotionStatus::Ok: return "ok";
    case SoftMotionStatus::InvalidInput: return "invalid input";
    case SoftMotionStatus::PathInCollision: return "path in collision";
  }
  return "?";
}

Status validate(const SoftMotionInput& in) {
  const std::size_t dofs = in.start.size();
  if (dofs == 0) return Error{"start is empty: expected at least one joint"};
  auto check_point = [&](const std::vector<double>& q, const std::string& name) -> Status {
    if (q.size() != dofs)
      return Error{name + " has " + std::to_string(q.size()) + " values, expected " + std::to_string(dofs) +
                   " (the size of start)"};
    for (std::size_t j = 0; j < dofs; ++j)
      if (!std::isfinite(q[j])) return Error{name + "[" + std::to_string(j) + "] = " + fmt(q[j]) + ": must be finite"};
    return {};
  };
  if (auto s = check_point(in.start, "start"); !s) return s;
  if (auto s = check_point(in.goal, "goal"); !s) return s;
  for (std::size_t i = 0; i < in.via.size(); ++i)
    if (auto s = check_point(in.via[i], "via[" + std::to_string(i) + "]"); !s) return s;
  if (!in.stop_at_via.empty() && in.stop_at_via.size() != in.via.size())
    return Error{"stop_at_via has " + std::to_string(in.stop_at_via.size()) + " flags, expected 0 or " +
                 std::to_string(in.via.size()) + " (one per via point)"};
  if (auto s = check_limits(in.max_velocity, "max_velocity", dofs); !s) return s;
  if (auto s = check_limits(in.max_acceleration, "max_acceleration", dofs); !s) return s;
  if (auto s = check_limits(in.max_jerk, "max_jerk", dofs); !s) return s;
  if (in.is_valid && (!std::isfinite(in.collision_check_step) || in.collision_check_step <= 0))
    return Error{"collision_check_step = " + fmt(in.collision_check_step) + ": must be a finite number > 0"};
  return {};
}

void set_limits(SoftMotionInput& input, std::span<const double> velocity_limits,
                double velocity_scale, double acceleration_max, double jerk_max) {
  input.max_velocity.assign(velocity_limits.begin(), velocity_limits.end());
  for (double& v : input.max_velocity) v *= velocity_scale;
  input.max_acceleration.assign(velocity_limits.size(), acceleration_max);
  input.max_jerk.assign(velocity_limits.size(), jerk_max);
}

// Builds the trajectory without collision checking; `stops[i]` makes via i a stop.
SoftMotionStatus generate_unchecked(const SoftMotionInput& in, const std::vector<bool>& stops,
                                    SoftMotionTrajectory& tr) {
  const int dofs = static_cast<int>(in.start.size());
  tr.dofs_ = dofs;
  tr.zero_.assign(static_cast<std::size_t>(dofs), 0.0);
  // Knots: start, vias (a stop doubled), goal; consecutive duplicates of a blended via
  // are dropped (a zero-length segment there would force a stop).
  std::vector<double>& q = tr.knots_;
  q.clear();
  auto same_as_last = [&](const std::vector<double>& p) {
    if (q.empty()) return false;
    const double* last = q.data() + q.size() - static_cast<std::size_t>(dofs);
    for (int j = 0; j < dofs; ++j)
      if (std::abs(last[j] - p[static_cast<std::size_t>(j)]) > kTiny) return false;
    return true;
  };
  auto push = [&](const std::vector<double>& p) { q.insert(q.end(), p.begin(), p.end()); };
  push(in.start);
  for (std::size_t i = 0; i < in.via.size(); ++i) {
    if (same_as_last(in.via[i])) continue;
    push(in.via[i]);
    if (i < stops.size() && stops[i]) push(in.via[i]);
  }
  if (!same_as_last(in.goal)) push(in.goal);
  int knots = static_cast<int>(q.size()) / dofs;
  if (knots == 1) {  // start == goal, no motion
    tr.knot_time_.assign(1, 0.0);
    tr.half_.assign(1, 0.0);
    tr.ramp_.assign(1, 0.0);
    tr.velocity_.assign(2 * static_cast<std::size_t>(dofs), 0.0);
    tr.duration_ = 0.0;
    return SoftMotionStatus::Ok;
  }
  Solver solver{in, dofs, knots, q, {}, {}};
  solver.solve();
  tr.velocity_ = std::move(solver.v);
  const auto kn = static_cast<std::size_t>(knots);
  tr.half_.resize(kn);
  tr.ramp_.resize(kn);
  tr.knot_time_.resize(kn);
  for (int i = 0; i < knots; ++i) {
    const BlendShape b = size_blend(tr.segment_velocity(i - 1), tr.segment_velocity(i), in, dofs);
    tr.half_[static_cast<std::size_t>(i)] = b.half;
    tr.ramp_[static_cast<std::size_t>(i)] = b.ramp;
  }
  tr.knot_time_[0] = tr.half_[0];
  for (int k = 0; k + 1 < knots; ++k)
    tr.knot_time_[static_cast<std::size_t>(k + 1)] =
        tr.knot_time_[static_cast<std::size_t>(k)] + solver.d[static_cast<std::size_t>(k)];
  tr.duration_ = tr.knot_time_.back() + tr.half_.back();
  return SoftMotionStatus::Ok;
}

SoftMotionStatus generate(const SoftMotionInput& in, SoftMotionOutput& out) {
  out.message.clear();
  out.blend_collisions = 0;
  out.states_checked = 0;
  if (auto s = validate(in); !s) {
    out.message = s.message();
    out.trajectory = SoftMotionTrajectory{};
    return SoftMotionStatus::InvalidInput;
  }
  std::vector<bool> stops(in.via.size(), false);
  for (std::size_t i = 0; i < in.stop_at_via.size(); ++i) stops[i] = in.stop_at_via[i];
  SoftMotionTrajectory& tr = out.trajectory;
  const auto dofs = in.start.size();
  std::vector<double> state(dofs);
  for (;;) {
    (void)generate_unchecked(in, stops, tr);
    out.stopped_at_via = stops;
    if (!in.is_valid) return SoftMotionStatus::Ok;
    // Map knots back to the via they come from (-1: start or goal; doubled stops too).
    std::vector<int> knot_via;
    knot_via.push_back(-1);
    {
      std::vector<double> last = in.start;
      for (std::size_t i = 0; i < in.via.size(); ++i) {
        bool same = true;
        for (std::size_t j = 0; j < dofs; ++j) same = same && std::abs(last[j] - in.via[i][j]) <= kTiny;
        if (same) continue;
        knot_via.push_back(stops[i] ? -1 : static_cast<int>(i));
        if (stops[i]) knot_via.push_back(-1);
        last = in.via[i];
      }
      knot_via.resize(static_cast<std::size_t>(tr.knot_count()), -1);
    }
    double vmax = 0.0;
    for (double v : in.max_velocity) vmax = std::max(vmax, v);
    const double dt = in.collision_check_step / vmax;
    const double duration = tr.duration();
    const auto steps = static_cast<long>(std::ceil(duration / dt));
    int colliding_via = -2;  // -2 none, -1 on the path itself, else the via index
    double colliding_time = 0.0;
    for (long s = 0; s <= steps; ++s) {
      const double t = std::min(duration, static_cast<double>(s) * dt);
      tr.at(t, state);
      ++out.states_checked;
      if (in.is_valid(state)) continue;
      colliding_time = t;
      colliding_via = -1;
      for (int i = 0; i < tr.knot_count(); ++i) {
        const double c = tr.knot_time(i);
        const double h = tr.blend_half_width(i);
        if (t >= c - h && t <= c + h) colliding_via = knot_via[static_cast<std::size_t>(i)];
      }
      break;
    }
    if (colliding_via == -2) return SoftMotionStatus::Ok;
    if (colliding_via == -1) {
      // Built by append: GCC 12's -Wrestrict misfires on `"literal" + std::string&&`
      // once inlined at -O3 (a false positive, GCC bug 105329).
      std::string message = "the path itself collides at t = ";
      message.append(fmt(colliding_time)).append(" s, q = (");
      for (std::size_t j = 0; j < dofs; ++j) {
        if (j) message.push_back(',');
        message.append(fmt(state[j]));
      }
      message.push_back(')');
      out.message = std::move(message);
      return SoftMotionStatus::PathInCollision;
    }
    stops[static_cast<std::size_t>(colliding_via)] = true;
    ++out.blend_collisions;
  }
}

// --- SoftMotionTrajectory ------------------------------------------------------------

std::span<const double> SoftMotionTrajectory::knot(int i) const {
  return {knots_.data() + static_cast<std::ptrdiff_t>(i) * dofs_, static_cast<std::size_t>(dofs_)};
}

const double* SoftMotionTrajectory::segment_velocity(int k) const {
  return velocity_.data() + static_cast<std::ptrdiff_t>(k + 1) * dofs_;
}

void SoftMotionTrajectory::at(double t, std::span<double> position, std::span<double> velocity,
                              std::span<double> acceleration, std::span<double> jerk) const {
  if (dofs_ == 0) return;
  t = std::clamp(t, 0.0, duration_);
  const int knots = knot_count();
  // Region i: [t_i - h_i, t_{i+1} - h_{i+1}): blend i, then segment i.
  int lo = 0;
  int hi = knots - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (knot_time_[static_cast<std::size_t>(mid)] - half_[static_cast<std::size_t>(mid)] <= t)
      lo = mid;
    else
      hi = mid - 1;
  }
  const int i = lo;
  const auto iu = static_cast<std::size_t>(i);
  const double* qi = knots_.data() + static_cast<std::ptrdiff_t>(i) * dofs_;
  const double* v_in = segment_velocity(i - 1);
  const double* v_out = segment_velocity(i);
  const double dt = t - knot_time_[iu];
  const double h = half_[iu];
  const auto n = static_cast<std::size_t>(dofs_);
  if (h > 0.0 && dt <= h) {
    const BlendValue b = blend_value(dt + h, h, ramp_[iu]);
    for (std::size_t j = 0; j < n; ++j) {
      const double dv = v_out[j] - v_in[j];
      if (!position.empty()) position[j] = qi[j] + v_in[j] * dt + dv * b.phi;
      if (!velocity.empty()) velocity[j] = v_in[j] + dv * b.psi_int;
      if (!acceleration.empty()) acceleration[j] = dv * b.psi;
      if (!jerk.empty()) jerk[j] = dv * b.psi_rate;
    }
    return;
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (!position.empty()) position[j] = qi[j] + v_out[j] * dt;
    if (!velocity.empty()) velocity[j] = v_out[j];
    if (!acceleration.empty()) acceleration[j] = 0.0;
    if (!jerk.empty()) jerk[j] = 0.0;
  }
}

SoftMotionState SoftMotionTrajectory::at(double t) const {
  const auto n = static_cast<std::size_t>(dofs_);
  SoftMotionState s{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n),
                    std::vector<double>(n)};
  at(t, s.position, s.velocity, s.acceleration, s.jerk);
  return s;
}

void SoftMotionTrajectory::at_scaled(double tau, double tau_rate, double tau_accel,
                                     double tau_jerk, std::span<double> position,
                                     std::span<double> velocity, std::span<double> acceleration,
                                     std::span<double> jerk) const {
  if (dofs_ == 0) return;
  // At most 16 joints on the stack keeps this allocation-free.
  constexpr std::size_t kMax = 16;
  const auto n = std::min(static_cast<std::size_t>(dofs_), kMax);
  std::array<double, kMax> v{}, a{}, j3{};
  at(tau, position, std::span<double>(v.data(), n), std::span<double>(a.data(), n),
     std::span<double>(j3.data(), n));
  for (std::size_t j = 0; j < n; ++j) {
    if (!velocity.empty()) velocity[j] = v[j] * tau_rate;
    if (!acceleration.empty()) acceleration[j] = a[j] * tau_rate * tau_rate + v[j] * tau_accel;
    if (!jerk.empty())
      jerk[j] = j3[j] * tau_rate * tau_rate * tau_rate + 3.0 * a[j] * tau_rate * tau_accel +
                v[j] * tau_jerk;
  }
}

std::vector<msg::TrajectoryPoint> SoftMotionTrajectory::sample(double period) const {
  std::vector<msg::TrajectoryPoint> points;
  if (dofs_ == 0 || !(period > 0.0)) return points;
  const auto n = std::min(static_cast<std::size_t>(dofs_), static_cast<std::size_t>(msg::kArmJoints));
  const auto steps = static_cast<long>(std::ceil(duration_ / period - 1e-9));
  points.reserve(static_cast<std::size_t>(steps) + 1);
  std::vector<double> p(static_cast<std::size_t>(dofs_)), v(p.size()), a(p.size());
  for (long s = 0; s <= steps; ++s) {
    msg::TrajectoryPoint point;
    point.time = std::min(duration_, static_cast<double>(s) * period);
    at(point.time, p, v, a);
    for (std::size_t j = 0; j < n; ++j) {
      point.position[j] = p[j];
      point.velocity[j] = v[j];
      point.acceleration[j] = a[j];
    }
    points.push_back(point);
  }
  return points;
}

}  // namespace heed::planner

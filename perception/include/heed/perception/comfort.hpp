// The comfort terms of the reachability cost (SPEC §2.3, the paper's Eq. 4–7).
//
//   f1 = Σ wᵢ (qᵢ − qᵢ⁰)²            displacement from the rest posture (Eq. 4)
//   f2 = Σ (mᵢ g)² (Δzᵢ)²             potential energy of upper arm and forearm (Eq. 5)
//   f3 = Σ γᵢ (1 − dᵢ / hᵢ)²          joint-limit penalty, SPEC's corrected Eq. 6:
//                                     dᵢ distance to the closest limit, hᵢ half the
//                                     range, so 0 at mid-range and γᵢ at a limit
//   c  = w1 f1 + w2 f2 + w3 f3        (Eq. 7), normalised over the reachable volume
//
// Plain functions over spans, inline and allocation-free.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

namespace heed::perception {

inline constexpr double kGravity = 9.81;

// Eq. 4. `weights` may be empty (all 1).
inline double displacement_cost(std::span<const double> q, std::span<const double> rest,
                                std::span<const double> weights = {}) {
  double f = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double d = q[i] - rest[i];
    f += (weights.empty() ? 1.0 : weights[i]) * d * d;
  }
  return f;
}

// Eq. 5: masses (kg) and height changes (m) of the segments relative to rest.
inline double potential_cost(std::span<const double> masses, std::span<const double> height_change) {
  double f = 0.0;
  for (std::size_t i = 0; i < masses.size(); ++i) {
    const double e = masses[i] * kGravity * height_change[i];
    f += e * e;
  }
  return f;
}

// SPEC's corrected Eq. 6. `gamma` may be empty (all 1). A joint with an empty range
// contributes nothing.
inline double joint_limit_penalty(std::span<const double> q, std::span<const double> lower,
                                  std::span<const double> upper, std::span<const double> gamma = {}) {
  double f = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double half_range = 0.5 * (upper[i] - lower[i]);
    if (!(half_range > 0.0)) continue;
    const double to_limit = std::clamp(std::min(q[i] - lower[i], upper[i] - q[i]), 0.0, half_range);
    const double x = 1.0 - to_limit / half_range;
    f += (gamma.empty() ? 1.0 : gamma[i]) * x * x;
  }
  return f;
}

struct ComfortWeights {
  double displacement = 1.0;  // w1, costmap.reach.w_displacement
  double potential = 1.0;     // w2, costmap.reach.w_potential
  double limits = 1.0;        // w3, costmap.reach.w_limits
};

}  // namespace heed::perception

// Small helpers shared by the behaviour files: choosing the human, hand or object a
// behaviour attends to. All real-time safe (linear scans, no allocation).
#pragma once

#include <cstddef>
#include <string_view>

#include "heed/core/messages.hpp"

namespace heed::controller::detail {

// The tracked human whose pelvis is nearest the robot base (c_dist(r, p)), within
// `range_m`; nullptr if none.
inline const msg::HumanFacts* nearest_human(const msg::SpatialFacts& facts, double range_m) {
  const msg::HumanFacts* best = nullptr;
  for (const auto& human : facts.humans) {
    if (!human.tracked || human.distance_robot_pelvis > range_m) continue;
    if (best == nullptr || human.distance_robot_pelvis < best->distance_robot_pelvis) best = &human;
  }
  return best;
}

inline const msg::ObjectFacts* find_object(const msg::SpatialFacts& facts, std::string_view id) {
  if (id.empty()) return nullptr;
  for (const auto& object : facts.objects)
    if (object.id == id) return &object;
  return nullptr;
}

// Eq. 14 (also f¹ of Eq. 16): the period linear in a distance, p_min at 0 and p_max
// at dmax; beyond dmax it keeps growing and φ clamps it.
inline double linear_period(double distance_m, double dmax_m, int p_min, int p_max) {
  return (p_max - p_min) * distance_m / dmax_m + p_min;
}

}  // namespace heed::controller::detail

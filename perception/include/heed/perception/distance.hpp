// Distance costs of SPEC §2.1 (the paper's Eq. 1–2, corrected).
//
// A human is simplified to the segment head (p1) – feet (p2) plus a sphere of radius R
// at the head; c_dist is a distance in metres (what the attentional thresholds of
// SPEC §1 compare against). Where a cost that is high near people is wanted (the
// planner's Eq. 19, heat maps), closeness_cost() turns it into 1 − min(c_dist, D)/D.
//
// Everything here is inline, allocation-free and real-time safe; the exact body–robot
// distance with FCL is in body_distance.hpp.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace heed::perception {

// Euclidean distance from p to the segment [a, b] (a degenerate segment is a point).
// ρ = (p − a)·(b − a)/|b − a| is the abscissa of p's projection along the segment.
inline double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length_squared = ab.squaredNorm();
  if (length_squared <= 0.0) return (p - a).norm();
  // t = ρ / |b − a|, clamped to the segment: before a, on it, beyond b.
  const double t = std::clamp((p - a).dot(ab) / length_squared, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// The simplified human of Eq. 1: head point p1, feet point p2, head sphere radius R.
struct HumanSegment {
  Eigen::Vector3d head{0, 0, 1.7};
  Eigen::Vector3d feet{0, 0, 0};
  double head_radius = 0.3;  // costmap.distance.head_radius_m
};

// Eq. 1 (SPEC §2.1): c_dist(h, p) = min(d_seg(p), max(0, |p1 − p| − R)), metres.
inline double human_distance(const HumanSegment& human, const Eigen::Vector3d& p) {
  const double to_segment = point_segment_distance(p, human.head, human.feet);
  const double to_sphere = std::max(0.0, (human.head - p).norm() - human.head_radius);
  return std::min(to_segment, to_sphere);
}

// SPEC §2.1: closeness cost in [0, 1], 1 on the human, 0 at D metres and beyond.
inline double closeness_cost(double distance, double range) {
  return 1.0 - std::min(std::max(distance, 0.0), range) / range;
}

// c_dist(r, p) of SPEC §2.1: horizontal (x–y) distance from the robot base to the
// pelvis, metres; what the spaces of SPEC §1 are measured on.
inline double pelvis_distance(const Eigen::Vector3d& robot_base, const Eigen::Vector3d& pelvis) {
  return std::hypot(pelvis.x() - robot_base.x(), pelvis.y() - robot_base.y());
}

}  // namespace heed::perception

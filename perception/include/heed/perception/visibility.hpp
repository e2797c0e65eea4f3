// Visibility cost of SPEC §2.2 (the paper's Eq. 3, corrected): c_visib = θ/π, with θ
// the angle between the gaze direction and the vector from the eyes to the point.
// 0 straight ahead, 0.5 at 90°, 1 behind; "visible" means c_visib < K_visibility
// (costmap.visibility.threshold, 0.5 = within 90° of the gaze).
//
// The same function serves a human's gaze and the robot's camera (the skeleton
// tracker's pose, sensors.skeleton.*). Inline and real-time safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace heed::perception {

// `gaze` need not be unit length. A point at the eyes is taken as straight ahead (0).
inline double visibility_cost(const Eigen::Vector3d& eyes, const Eigen::Vector3d& gaze,
                              const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - eyes;
  const double norms = gaze.norm() * d.norm();
  if (norms <= 1e-12) return 0.0;
  // atan2 of |g×d| and g·d is accurate near 0 and π where acos is not.
  // (The cross product is spelt out: Eigen's lives in <Eigen/Geometry>.)
  const double cx = gaze.y() * d.z() - gaze.z() * d.y();
  const double cy = gaze.z() * d.x() - gaze.x() * d.z();
  const double cz = gaze.x() * d.y() - gaze.y() * d.x();
  const double theta = std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), gaze.dot(d));
  return std::clamp(theta / std::numbers::pi, 0.0, 1.0);
}

}  // namespace heed::perception

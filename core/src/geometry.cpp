// Geometry helpers (see geometry.hpp).
#include "heed/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace heed::geometry {

Eigen::Isometry3d to_eigen(const msg::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = to_eigen(pose.position);
  Eigen::Quaterniond q = to_eigen(pose.orientation);
  const double n = q.norm();
  if (n > 1e-12) t.linear() = Eigen::Quaterniond(q.coeffs() / n).toRotationMatrix();
  return t;
}

msg::Pose to_msg(const Eigen::Isometry3d& pose) {
  msg::Pose out;
  out.position = to_msg(Eigen::Vector3d(pose.translation()));
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one canonical sign for the same rotation
  out.orientation = to_msg(q);
  return out;
}

Eigen::Quaterniond from_yaw(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())); }

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q.normalized() * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

SegmentPoint closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  SegmentPoint out;
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  // ρ / |b − a| of SPEC §2.1, clamped to the segment.
  out.t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  out.point = a + out.t * ab;
  out.distance = (p - out.point).norm();
  return out;
}

// Ericson, Real-Time Collision Detection, 5.1.9 (closest points of two segments).
SegmentPair closest_points_between_segments(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                            const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  constexpr double kEpsilon = 1e-18;
  const Eigen::Vector3d d1 = a1 - a0, d2 = b1 - b0, r = a0 - b0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kEpsilon && e <= kEpsilon) {
    s = t = 0.0;
  } else if (a <= kEpsilon) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEpsilon) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEpsilon ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  SegmentPair out;
  out.on_first = a0 + s * d1;
  out.on_second = b0 + t * d2;
  out.distance = (out.on_first - out.on_second).norm();
  return out;
}

double signed_distance(const Capsule& c, const Eigen::Vector3d& p) {
  return point_segment_distance(p, c.a, c.b) - c.radius;
}

double signed_distance(const Capsule& c1, const Capsule& c2) {
  return closest_points_between_segments(c1.a, c1.b, c2.a, c2.b).distance - c1.radius - c2.radius;
}

}  // namespace heed::geometry

// Small geometry helpers shared by every module: conversions between the message
// types (msg::Vec3, msg::Quat, msg::Pose, msg::ArmVector) and Eigen, point–segment
// and segment–segment distances, and the Capsule used for human body segments.
//
// The point–segment distance is SPEC §2.1's corrected form of the paper's Eq. 2:
// ρ = (p − p1)·(p2 − p1)/|p2 − p1| is the distance along the segment; the closest
// point is p1 when ρ ≤ 0, p2 when ρ ≥ |p2 − p1|, and the projection otherwise.
// All functions are pure, allocate nothing and are real-time safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heed/core/messages.hpp"

namespace heed::geometry {

// --- conversions -------------------------------------------------------------------

inline Eigen::Vector3d to_eigen(const msg::Vec3& v) { return {v[0], v[1], v[2]}; }
inline msg::Vec3 to_msg(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
// msg::Quat is (x, y, z, w); Eigen's constructor takes (w, x, y, z).
inline Eigen::Quaterniond to_eigen(const msg::Quat& q) { return Eigen::Quaterniond(q[3], q[0], q[1], q[2]); }
inline msg::Quat to_msg(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
// The orientation is normalised (a zero quaternion gives the identity).
Eigen::Isometry3d to_eigen(const msg::Pose& pose);
msg::Pose to_msg(const Eigen::Isometry3d& pose);
inline Eigen::Matrix<double, msg::kArmJoints, 1> to_eigen(const msg::ArmVector& q) {
  return Eigen::Map<const Eigen::Matrix<double, msg::kArmJoints, 1>>(q.data());
}
inline msg::ArmVector to_msg(const Eigen::Matrix<double, msg::kArmJoints, 1>& q) {
  msg::ArmVector out{};
  Eigen::Map<Eigen::Matrix<double, msg::kArmJoints, 1>>(out.data()) = q;
  return out;
}

// Rotation about world z by `yaw` (rad), and the yaw (heading of the local x axis
// projected on the ground plane) of a rotation.
Eigen::Quaterniond from_yaw(double yaw);
double yaw_of(const Eigen::Quaterniond& q);

// --- distances ---------------------------------------------------------------------

struct SegmentPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // closest point on the segment
  double t = 0.0;                                   // its parameter: point = a + t (b − a), t in [0, 1]
  double distance = 0.0;                            // |p − point|
};

// Closest point of segment [a, b] to p (a == b is a point).
SegmentPoint closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
inline double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return closest_point_on_segment(p, a, b).distance;
}

struct SegmentPair {
  Eigen::Vector3d on_first = Eigen::Vector3d::Zero();
  Eigen::Vector3d on_second = Eigen::Vector3d::Zero();
  double distance = 0.0;
};
// Closest points between segments [a0, a1] and [b0, b1] (either may be degenerate).
SegmentPair closest_points_between_segments(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                            const Eigen::Vector3d& b0, const Eigen::Vector3d& b1);

// A capsule: every point within `radius` of the segment [a, b]. World frame.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;

  double length() const { return (b - a).norm(); }
  Eigen::Vector3d centre() const { return 0.5 * (a + b); }
};

// Signed distance from p to the capsule's surface (negative inside).
double signed_distance(const Capsule& c, const Eigen::Vector3d& p);
// Signed distance between two capsules' surfaces (negative when they overlap).
double signed_distance(const Capsule& c1, const Capsule& c2);

}  // namespace heed::geometry

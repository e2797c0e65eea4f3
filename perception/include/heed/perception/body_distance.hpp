// c_dist(h, r) of SPEC §2.1: the exact minimum distance between the robot's collision
// geometry (every link's primitive shapes from the URDF, placed by forward kinematics,
// plus the object it holds) and a human's full body (capsules: torso, head, arms,
// hands, legs), computed with FCL.
//
// FCL stays out of this header (pimpl). Construction builds one FCL shape per URDF
// collision primitive (allocates); distance() only moves them and queries. Pairs are
// ordered by a bounding-sphere lower bound and FCL is asked only while a pair could
// still beat the best distance found, so a query costs a few narrow-phase calls, not
// all link × capsule pairs. Overlapping geometry gives 0 (no penetration depth).
// One instance per thread (it keeps scratch buffers).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "heed/core/geometry.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/messages.hpp"

namespace heed::perception {

using Capsule = geometry::Capsule;

// The object in the gripper: a box (full extents) or a cylinder (radius, radius,
// height along its local z), at `pose` in the world.
struct HeldObject {
  msg::ObjectShape shape = msg::ObjectShape::Box;
  Eigen::Vector3d size{0.05, 0.05, 0.1};
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

struct BodyDistanceResult {
  double distance = 0.0;                         // m, 0 when touching or overlapping
  Eigen::Vector3d robot_point = Eigen::Vector3d::Zero();  // nearest points (world)
  Eigen::Vector3d human_point = Eigen::Vector3d::Zero();
  int narrow_phase_queries = 0;                  // FCL calls this query needed
};

class BodyDistance {
 public:
  BodyDistance(const model::RobotModel& model, const model::ArmKinematics& kinematics);
  ~BodyDistance();
  BodyDistance(BodyDistance&&) noexcept;
  BodyDistance& operator=(BodyDistance&&) noexcept;

  // Robot at q (gripper joints at `gripper`), holding `held` if not null, against the
  // human's capsules. An empty body gives +infinity.
  BodyDistanceResult distance(const model::JointVector& q, std::span<const Capsule> human,
                              const HeldObject* held = nullptr,
                              const model::GripperVector& gripper = model::GripperVector::Zero());

  // The same with every pair queried (no culling): the reference for tests/benches.
  BodyDistanceResult distance_all_pairs(const model::JointVector& q, std::span<const Capsule> human,
                                        const HeldObject* held = nullptr,
                                        const model::GripperVector& gripper = model::GripperVector::Zero());

  int robot_shape_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// FCL distance between two capsules (for tests against the analytic value).
double capsule_capsule_distance_fcl(const Capsule& first, const Capsule& second);

}  // namespace heed::perception

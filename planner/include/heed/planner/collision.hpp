// Collision checking of the arm against a PlanningScene with FCL.
//
// The robot's collision geometry is the URDF's primitives (RobotModel), placed by
// forward kinematics, plus the held object. A configuration is valid when it is
// within the joint limits and every robot shape is farther than `margin` from every
// fixture, object and human capsule (obstacles are inflated by the margin, so the
// query is a boolean collide, not a distance). A bounding sphere per robot shape is
// tested against the exact distance to each box and capsule first: most pairs never
// reach FCL, and a robot sphere against a box or a capsule never does. The base link and the first link are not checked against fixtures:
// they do not move relative to the table they stand on. Self-collision is not
// checked (the LWR's joint limits keep its links apart in practice).
//
// FCL stays out of this header. One instance per thread: queries reuse scratch state.
#pragma once

#include <memory>

#include "heed/core/kinematics.hpp"
#include "heed/planner/scene.hpp"

namespace heed::planner {

class CollisionChecker {
 public:
  CollisionChecker(const model::RobotModel& model, const model::ArmKinematics& kinematics,
                   double margin);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  void set_scene(const PlanningScene& scene);
  double margin() const;

  // Within the limits and collision-free (with the margin).
  bool valid(const model::JointVector& q);
  // The straight segment a→b checked every `step` rad (max-norm) and at both ends.
  bool segment_valid(const model::JointVector& a, const model::JointVector& b, double step);
  // How deep the robot (and held object) is in collision with the margin-inflated
  // obstacles: the sum over the touching pairs of each pair's penetration depth (FCL's
  // contact, exact for a sphere against a box or a capsule); 0 when valid(q) would
  // hold apart from the joint limits. The measure a start in collision is left along.
  double penetration(const model::JointVector& q);
  // Minimum distance from the robot (and held object) to any obstacle; to the humans
  // only when humans_only. Negative values are not computed (0 when touching).
  double clearance(const model::JointVector& q, bool humans_only = false);
  // Whether every robot shape (and the held object) is at least `distance` from every
  // human capsule: clearance(q, true) >= distance, with most pairs decided without FCL.
  bool clear_of_humans(const model::JointVector& q, double distance);

  long checks() const;  // valid() calls so far

  // The forward kinematics of q, computed once while q stays the same (valid() and
  // clearance() of q fill it): a configuration cost can reuse the validity check's.
  const model::ArmFrames& frames(const model::JointVector& q);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::planner

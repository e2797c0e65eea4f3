// Forward kinematics, the geometric Jacobian and damped least-squares inverse
// kinematics of the arm described by a RobotModel (robot_model.hpp).
//
// Construct an ArmKinematics once from the model (this allocates: it flattens the
// URDF tree into per-joint and per-link fixed transforms); afterwards every query
// below works on fixed-size Eigen types and allocates nothing: they are real-time
// safe and may be called from the 1 ms loop. The object is immutable after
// construction, so one instance can be shared between threads.
//
// Conventions: poses are in the world (= the URDF root link) frame; q is the 7 arm
// joint angles in the URDF's order A1..A7; gripper joint positions only matter for
// the finger links. The Jacobian is the geometric one, rows (linear velocity of the
// point; angular velocity), both in world coordinates; a column is zero for an arm
// joint that does not move the link.
//
// IK: damped least squares (J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹, λ² = damping² + error_damping·|e|²,
// so it is Gauss–Newton close to the target and gradient-like far away) with a
// secondary task in J's null space that pulls q toward a rest posture, and joint-
// limit clamping: a joint that would leave its range is held at the limit and its
// column removed for that iteration. An attempt stuck in a local minimum (typically
// against a joint limit) is retried from up to `restarts` deterministic pseudo-random
// postures; the result is the best posture over all attempts and `iterations` counts
// them all. Failure to converge is a value
// (IkResult::converged == false), never an exception.
//
//   const auto model = heed::model::RobotModel::load_default();
//   const heed::model::ArmKinematics kin(model);
//   const Eigen::Isometry3d tcp = kin.tcp_pose(q);
//   const auto ik = kin.solve_position(target, q_seed);
//   if (ik.converged) use(ik.q);
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heed/core/robot_model.hpp"

namespace heed::model {

using ArmJacobian = Eigen::Matrix<double, 6, kArmDof>;
using GripperVector = Eigen::Matrix<double, kMaxGripperJoints, 1>;

// World frames of one posture, computed once and reused for several links.
struct ArmFrames {
  std::array<Eigen::Isometry3d, kArmDof> link;  // world pose of the child link of A1..A7
  std::array<Eigen::Vector3d, kArmDof> axis;    // world axis of A1..A7
  std::array<Eigen::Vector3d, kArmDof> origin;  // a point on each axis (the joint frame origin)
};

struct IkOptions {
  int max_iterations = 100;             // per attempt
  int restarts = 4;                     // further attempts from deterministic pseudo-random postures
                                        // when one gets stuck (at a joint limit, say); 0 = seed only
  double position_tolerance = 1e-4;     // m
  double orientation_tolerance = 1e-3;  // rad (pose IK only)
  double damping = 0.01;                // λ₀ (m): the floor of the damping
  double error_damping = 0.1;           // adds error_damping·|e|² to λ² (far from target: shorter steps)
  double max_step = 0.8;                // rad: largest change of any joint per iteration
  double nullspace_gain = 0.1;          // 1/iteration: pull toward `rest` in J's null space; 0 = off
  double orientation_weight = 1.0;      // m/rad: weight of the orientation error against position
  const JointVector* rest = nullptr;    // null-space target; nullptr = the model's rest posture
  int link = -1;                        // frame to place; -1 = the tip (tcp)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // point in that link's frame
};

struct [[nodiscard]] IkResult {
  bool converged = false;
  double position_error = 0.0;     // m, |target − reached|
  double orientation_error = 0.0;  // rad (0 for position-only IK)
  int iterations = 0;  // over all attempts
  JointVector q = JointVector::Zero();  // best posture found, always within the joint limits
};

class ArmKinematics {
 public:
  // Throws RobotModelError if a link hangs off the arm behind more than one gripper joint.
  explicit ArmKinematics(const RobotModel& model);

  // --- real-time safe from here on ---------------------------------------------
  void frames(const JointVector& q, ArmFrames& out) const;

  Eigen::Isometry3d tcp_pose(const JointVector& q) const;
  Eigen::Isometry3d link_pose(const JointVector& q, int link, const GripperVector& gripper = GripperVector::Zero()) const;
  Eigen::Isometry3d link_pose(const ArmFrames& frames, int link, const GripperVector& gripper = GripperVector::Zero()) const;

  // Geometric Jacobian of `point` (in the link's frame) of `link`.
  ArmJacobian jacobian(const JointVector& q, int link, const Eigen::Vector3d& point = Eigen::Vector3d::Zero()) const;
  ArmJacobian jacobian(const ArmFrames& frames, int link, const Eigen::Vector3d& point = Eigen::Vector3d::Zero()) const;
  ArmJacobian tcp_jacobian(const JointVector& q) const { return jacobian(q, tip_link_); }

  // Place the point of options.link at `target` (position only), or its frame at
  // `target` (full pose). Starts from `seed` (clamped into the limits).
  IkResult solve_position(const Eigen::Vector3d& target, const JointVector& seed, const IkOptions& options = {}) const;
  IkResult solve_pose(const Eigen::Isometry3d& target, const JointVector& seed, const IkOptions& options = {}) const;

  JointVector clamp(const JointVector& q) const { return q.cwiseMax(lower_).cwiseMin(upper_); }
  bool within_limits(const JointVector& q, double tolerance = 0.0) const;
  // --- end of the real-time safe part -------------------------------------------

  int tip_link() const { return tip_link_; }
  int link_count() const { return static_cast<int>(links_.size()); }
  const JointVector& lower_limits() const { return lower_; }
  const JointVector& upper_limits() const { return upper_; }
  const JointVector& rest_posture() const { return rest_; }

 private:
  enum class Axis : unsigned char { X, Y, Z, NegX, NegY, NegZ, General };
  struct ArmJoint {
    Eigen::Isometry3d origin;  // joint frame in the previous arm link (or root) frame at q = 0
    Eigen::Vector3d axis;      // in the joint frame
    Axis kind;
    bool pure_translation;     // origin has no rotation (the common case): cheaper FK
  };
  struct LinkChain {
    int anchor = -1;  // last arm joint on the link's path (-1: the root, does not move)
    Eigen::Isometry3d prefix = Eigen::Isometry3d::Identity();  // anchor frame -> gripper joint (or the link)
    int gripper_slot = -1;                                      // which gripper joint, -1 none
    Eigen::Vector3d gripper_axis = Eigen::Vector3d::UnitZ();
    Eigen::Isometry3d suffix = Eigen::Isometry3d::Identity();  // after the gripper joint -> the link
  };

  template <int Rows>
  IkResult solve(const Eigen::Isometry3d& target, const JointVector& seed, const IkOptions& options) const;

  std::array<ArmJoint, kArmDof> joints_;
  std::vector<LinkChain> links_;
  int tip_link_ = -1;
  JointVector lower_ = JointVector::Zero();
  JointVector upper_ = JointVector::Zero();
  JointVector rest_ = JointVector::Zero();
};

}  // namespace heed::model

// The robot's description as heed uses it: the arm's 7 joints, the gripper's joints,
// every link with its inertial and primitive collision shapes, the tcp frame and the
// named postures.
//
// It is read once at start-up from a URDF (core/models/lwr4.urdf by default) with
// urdfdom; nothing here is used in a control loop. Kinematics (kinematics.hpp) is
// built from it, so are the twin's Bullet btMultiBody and the FCL geometry of
// perception and the planner: they all read the same lists below, so the robot is
// described once.
//
// Which joints are "the arm": the movable joints on the path from the root link to
// the tip link (default "tcp"); there must be exactly 7, all revolute with limits.
// Every other movable joint (the fingers) is a gripper joint and must be prismatic
// and hang off the arm chain. A bad or missing file, or one that does not fit this
// shape, throws RobotModelError naming the file and what is wrong, e.g.
//
//   core/models/lwr4.urdf: the chain from base_link to tcp has 6 movable joints,
//   heed's arm needs 7
//
// Frames follow URDF: a joint's origin places the child link frame in the parent link
// frame at q = 0; the axis is expressed in the child (joint) frame. Poses are
// Eigen::Isometry3d, world = the root link frame (the robot base at the world origin).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace heed::model {

inline constexpr int kArmDof = 7;
inline constexpr int kMaxGripperJoints = 2;

using JointVector = Eigen::Matrix<double, kArmDof, 1>;

class RobotModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { Revolute, Continuous, Prismatic, Fixed, Floating, Planar };

struct JointLimits {
  double lower = 0.0;     // rad or m
  double upper = 0.0;
  double velocity = 0.0;  // rad/s or m/s
  double effort = 0.0;    // N m or N
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;  // index into RobotModel::links()
  int child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame in parent frame, q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in the child frame
  JointLimits limits;
  double damping = 0.0;
  double friction = 0.0;
};

enum class ShapeType { Box, Cylinder, Sphere };

// A primitive collision shape in its link's frame. `size`: box = full extents
// (x, y, z); cylinder = (radius, radius, length), its axis the local z of `pose`;
// sphere = (radius, radius, radius). Mesh collisions are rejected at load time.
struct CollisionShape {
  ShapeType type = ShapeType::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// Mass properties in the link frame. `inertia` is about the centre of mass, expressed
// in the link frame's axes (the URDF inertial rotation is applied). A link without
// <inertial> (a pure frame such as the flange or the tcp) has mass 0 and zero inertia:
// builders of a physics body should merge it into its parent.
struct Inertial {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

struct Link {
  std::string name;
  int parent_joint = -1;  // index into RobotModel::joints(); -1 for the root
  std::vector<int> child_joints;
  Inertial inertial;
  std::vector<CollisionShape> collisions;
};

struct RobotModelOptions {
  std::string tip_link = "tcp";           // end of the arm chain
  std::string flange_link = "lwr_flange";  // tcp_offset() is the tip in this frame
};

class RobotModel {
 public:
  // Throws RobotModelError (file missing, unreadable, not URDF, wrong shape).
  static RobotModel load(const std::filesystem::path& file, const RobotModelOptions& options = {});
  // Parses URDF text; `origin` names it in errors.
  static RobotModel parse(std::string_view urdf_xml, std::string_view origin,
                          const RobotModelOptions& options = {});
  // load(default_robot_urdf()).
  static RobotModel load_default();

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }

  // Links in depth-first order from the root (index 0 = root); joints by index.
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const Link& link(int index) const { return links_.at(static_cast<std::size_t>(index)); }
  const Joint& joint(int index) const { return joints_.at(static_cast<std::size_t>(index)); }
  // -1 if absent.
  int link_index(std::string_view name) const;
  int joint_index(std::string_view name) const;

  // The 7 arm joints from base to tip (indices into joints()), and the gripper joints.
  const std::array<int, kArmDof>& arm_joints() const { return arm_joints_; }
  const Joint& arm_joint(int i) const { return joints_.at(static_cast<std::size_t>(arm_joints_.at(static_cast<std::size_t>(i)))); }
  const std::vector<int>& gripper_joints() const { return gripper_joints_; }

  JointVector lower_limits() const;
  JointVector upper_limits() const;
  JointVector velocity_limits() const;
  JointVector effort_limits() const;

  int root_link() const { return 0; }
  int tip_link() const { return tip_link_; }
  int flange_link() const { return flange_link_; }
  // The tip (tcp) frame in the flange frame (for the LWR model: 0.100 m along z).
  const Eigen::Isometry3d& tcp_offset() const { return tcp_offset_; }

  // Named postures: "zero" (all joints 0) and "rest" (elbow up, tool pointing down in
  // front of the robot: A2 30°, A4 90°, A6 60°; the null-space target of the IK and
  // the twin's start posture). nullopt for an unknown name.
  std::optional<JointVector> posture(std::string_view name) const;
  const JointVector& rest_posture() const { return rest_; }

 private:
  std::string name_;
  std::string source_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::array<int, kArmDof> arm_joints_{};
  std::vector<int> gripper_joints_;
  int tip_link_ = -1;
  int flange_link_ = -1;
  Eigen::Isometry3d tcp_offset_ = Eigen::Isometry3d::Identity();
  JointVector rest_ = JointVector::Zero();
};

// config::data_root() / "core/models/lwr4.urdf".
std::filesystem::path default_robot_urdf();

std::string_view to_string(JointType type);
std::string_view to_string(ShapeType type);

}  // namespace heed::model

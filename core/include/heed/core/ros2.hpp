// ROS 2 on the wire, without linking ROS (deploy/ROS2.md).
//
// A ROS 2 node over rmw_cyclonedds (or any RMW speaking DDS) is, on the wire, DDS:
// the ROS topic `/x` is the DDS topic `rt/x`, its type is named
// `<package>::msg::dds_::<Type>_` and its samples are XCDR1 CDR of the message's
// fields in order. core/idl/ros2.idl declares those types; this header is heed's side
// of them: the messages as C++ structs, the mapping between a robot's joint names
// and heed's arm (the URDF's 7 arm joints, msg::ArmVector order), and a DDS
// participant (Ros2Participant) that reads and writes them with the QoS ROS uses.
//
// A Ros2Participant is a plain DDS participant: it does not make heed a ROS node
// (no `ros2 node list` entry, no parameters or services), but ROS nodes and tools
// see its topics (`ros2 topic list / echo`, rviz, Foxglove). It uses heed's Cyclone
// configuration (deploy/dds/loopback.xml by default) on its own domain, typically
// the robot's ROS_DOMAIN_ID (twin.ros2.domain_id), and shares the Cyclone domain
// instance with a DdsTransport of the same id in the same process.
//
// The Cyclone headers stay out of this header (ros2.cpp).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/messages.hpp"

namespace heed::config {
class Config;
}
namespace heed::model {
class RobotModel;
}

namespace heed::ros2 {

// DDS topic names of the ROS 2 topics heed uses.
inline constexpr std::string_view kJointStatesTopic = "rt/joint_states";
inline constexpr std::string_view kRobotDescriptionTopic = "rt/robot_description";
inline constexpr std::string_view kTfTopic = "rt/tf";

// builtin_interfaces/Time.
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
Time time_from_ns(std::int64_t ns);
std::int64_t time_to_ns(const Time& t);

// sensor_msgs/JointState (its std_msgs/Header flattened into stamp and frame_id).
struct JointState {
  Time stamp;
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position;
  std::vector<double> velocity;  // empty or one per name
  std::vector<double> effort;    // empty or one per name
};

// trajectory_msgs/JointTrajectoryPoint (time_from_start a builtin_interfaces/Duration,
// the same two fields as Time).
struct TrajectoryPoint {
  std::vector<double> positions, velocities, accelerations, effort;
  Time time_from_start;
};

// trajectory_msgs/JointTrajectory. A zero stamp means "start now" to
// joint_trajectory_controller; no points means "stop and hold where you are".
struct JointTrajectory {
  Time stamp;
  std::string frame_id;
  std::vector<std::string> joint_names;
  std::vector<TrajectoryPoint> points;
};

// geometry_msgs/TransformStamped: `child_frame_id` in `frame_id`.
struct Transform {
  Time stamp;
  std::string frame_id;
  std::string child_frame_id;
  std::array<double, 3> translation{};
  std::array<double, 4> rotation{0, 0, 0, 1};  // x, y, z, w
};

// The ROS 2 names of heed's joints. The default ROS name of a joint is its URDF name
// (what robot_state_publisher and ros2_control use for that URDF), behind an optional
// prefix; `renames` (URDF name -> ROS name) overrides single joints.
class JointNames {
 public:
  // Throws std::invalid_argument when `renames` names a joint the model does not
  // have, or two joints would get the same ROS name.
  JointNames(const model::RobotModel& robot, std::string prefix = {},
             std::map<std::string, std::string> renames = {});
  // twin.ros2.joint_prefix and twin.ros2.joint_names ("urdf=ros,urdf=ros"); throws
  // std::invalid_argument naming the parameter when the list is malformed.
  static JointNames from_config(const model::RobotModel& robot, const config::Config& config);

  // ROS names of the 7 arm joints, in msg::ArmVector order.
  const std::array<std::string, msg::kArmJoints>& arm() const { return arm_; }
  // ROS names of the gripper joints (RobotModel::gripper_joints() order).
  const std::vector<std::string>& gripper() const { return gripper_; }

 private:
  std::array<std::string, msg::kArmJoints> arm_;
  std::vector<std::string> gripper_;
};

// A ROS 2 JointState read as heed's arm state: each arm joint is looked up by name,
// so the joints may come in any order and among others (fingers, a rail, another
// arm's; whatever their values, NaN included). Velocity and effort may be empty,
// as sensor_msgs/JointState allows. An unknown velocity (empty, NaN) is 0; an
// unknown effort (empty) is NaN, and a NaN effort is kept: heed uses no effort. Refused, with a
// reason naming what is wrong: a message missing an arm joint, an arm joint given
// twice or whose position is not finite, or position (or a non-empty velocity or
// effort) of another length than name.
struct Conversion {
  bool ok = false;
  msg::JointState state;  // stamp_ns = header.stamp; gripper fields left at their defaults
  std::string reason;     // why not, when !ok
};
[[nodiscard]] Conversion to_heed(const JointState& ros, const JointNames& names);

// heed's arm (and gripper joints, from gripper_opening shared equally between the
// fingers, as the twin's plant does) as a ROS 2 JointState.
JointState from_heed(const msg::JointState& state, const JointNames& names, std::string frame_id = {});

// heed's JointCommand as the one-point trajectory a joint_trajectory_controller
// follows: the arm joints by their ROS names, the commanded position and velocity,
// reached `lead_ns` from now (zero stamp). A Stop command is the trajectory with no
// points: the controller stops and holds (with its own stop behaviour, not heed's).
JointTrajectory trajectory_from_heed(const msg::JointCommand& command, const JointNames& names,
                                     std::int64_t lead_ns);

// The transforms robot_state_publisher would publish for this URDF at `state`: one
// per joint (fixed ones included), parent link -> child link, computed with heed's
// kinematics (model::ArmKinematics), stamped with the state's stamp.
class TransformTree {
 public:
  explicit TransformTree(const model::RobotModel& robot);
  ~TransformTree();
  TransformTree(TransformTree&&) noexcept;
  void compute(const msg::JointState& state, std::vector<Transform>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct ParticipantOptions {
  int domain_id = 0;  // twin.ros2.domain_id
  // Empty: config::data_root()/"deploy/dds/loopback.xml".
  std::filesystem::path config_file;
  std::string name = "heed";  // the participant's entity name
};
// twin.ros2.domain_id and transport.dds_config.
ParticipantOptions participant_options_from_config(const config::Config& config, std::string name);

// One DDS participant on the ROS 2 domain. Not thread-safe: one thread uses it.
// Throws std::runtime_error when Cyclone refuses the configuration, the participant,
// a topic or an endpoint (start-up errors).
class Participant {
 public:
  explicit Participant(ParticipantOptions options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // A reader of sensor_msgs/JointState as a ROS 2 subscriber with the sensor-data
  // profile: best effort, volatile, keep last `depth`, and no deadline or liveliness
  // lease requested, so it matches every ROS publisher (they offer infinite values;
  // a finite deadline requested would match none of them). Staleness is the
  // caller's, from header.stamp.
  void subscribe_joint_states(std::string_view topic = kJointStatesTopic, int depth = 10);
  // Appends every JointState received since the last call to `out`; returns how
  // many. Samples whose CDR Cyclone could not decode never get here (Cyclone drops
  // them); invalid ones (see to_heed) do, and are the caller's to refuse.
  int take_joint_states(std::vector<JointState>& out);
  // Blocks until a subscribed JointState arrives or `timeout` passes.
  bool wait(std::chrono::nanoseconds timeout);
  // Writers of JointState matched by the reader.
  int matched_publishers() const;

  // Writers as ROS 2 publishers with the QoS robot_state_publisher and
  // joint_state_broadcaster use: joint states reliable, volatile, keep last 10;
  // robot_description reliable, transient local, keep last 1 (a late rviz still
  // gets it); tf reliable, volatile, keep last 100.
  void advertise_robot();
  void publish_joint_state(const JointState& state);
  void publish_robot_description(const std::string& urdf);
  void publish_tf(const std::vector<Transform>& transforms);
  // Readers matched by the joint-state writer.
  int matched_subscribers() const;

  // A writer of trajectory_msgs/JointTrajectory on `topic` (the DDS name: "rt/" and
  // the ROS topic) as a ROS 2 publisher with the default QoS: reliable, volatile,
  // keep last 10 (joint_trajectory_controller's subscription matches it).
  void advertise_trajectory(std::string_view topic);
  void publish_trajectory(const JointTrajectory& trajectory);
  // Readers matched by the trajectory writer.
  int matched_trajectory_subscribers() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::ros2

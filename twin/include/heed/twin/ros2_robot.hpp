// The twin and a ROS 2 robot (deploy/ROS2.md), over heed::ros2's participant.
//
// Ros2Follower: heed-mirror following a ROS 2 robot (twin.mirror.source = ros2). It
// takes the robot's sensor_msgs/JointState from rt/joint_states (best effort,
// volatile, no deadline or liveliness requested: ros2.hpp), reads the 7 arm joints
// by name (twin.ros2.joint_prefix / joint_names; any order, extra joints, empty
// velocity or effort, NaN all accepted) and hands the state to MirrorNode::report.
// With `republish` (twin.ros2.republish) it also publishes each accepted state as
// heed's JointState on heed's domain, so heed's dashboard, recorder and `heed topic
// echo heed/JointState` see the robot: only where no heed twin publishes the arm.
// Refused, never silently: a message that lacks an arm joint (or is malformed:
// ros2::to_heed), or whose header.stamp is more than twin.ros2.stale_s behind this
// host's clock. Each refusal is counted; the first, and then at most one a second
// with the count since, is an Event (source "mirror", kind "ros2_joint_state_refused",
// level Warning, the reason in detail) and a line on stderr. Joint states that stop
// coming for longer than stale_s give one Event "ros2_joint_states_stale".
//
// Ros2Publisher: heed-twin's arm to ROS 2 (twin.ros2.publish): sensor_msgs/JointState
// on rt/joint_states (arm and gripper joints, URDF names with the configured
// renaming), the URDF as std_msgs/String on rt/robot_description (transient local,
// once), and tf2_msgs/TFMessage on rt/tf (one transform per URDF joint, from heed's
// kinematics), at twin.ros2.publish_rate_hz, stamped with this host's clock (ROS
// tools compare stamps with theirs).
//
// Ros2Commander: heed-mirror sending heed's JointCommand to the ROS 2 robot it follows
// (twin.ros2.command_out, off by default), as trajectory_msgs/JointTrajectory on
// twin.ros2.command_topic, the topic a joint_trajectory_controller listens on: one
// point per command, reached twin.ros2.command_lead_s from now, at most
// twin.ros2.command_rate_hz (host clock). A Stop command (heed's protective stop) is
// sent at once, whatever the rate, as the trajectory with no points: the controller
// stops and holds. heed's separation monitor is not a certified safety function:
// the robot's own safety (its controller's limits, a safety-rated monitored stop)
// must stand on its own (deploy/ROS2.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/core/ros2.hpp"
#include "heed/core/transport.hpp"

namespace heed::twin {

class MirrorNode;

class Ros2Follower {
 public:
  // `ros` must outlive the follower; it subscribes to rt/joint_states here.
  Ros2Follower(transport::Transport& heed, ros2::Participant& ros, ros2::JointNames names, double stale_s,
               bool republish);

  // Takes every ROS 2 joint state received; `now_ns` is this host's clock
  // (system_clock, ns since the epoch, as ROS stamps are). Returns how many were
  // accepted.
  int poll(MirrorNode& mirror, std::int64_t now_ns);

  std::int64_t accepted() const { return accepted_; }
  std::int64_t refused() const { return refused_; }
  const std::string& last_refusal() const { return last_refusal_; }

 private:
  void refuse(const std::string& reason, std::int64_t now_ns);

  transport::Transport& heed_;
  ros2::Participant& ros_;
  ros2::JointNames names_;
  std::int64_t stale_ns_ = 0;
  std::vector<ros2::JointState> inbox_;
  std::int64_t accepted_ = 0, refused_ = 0;
  std::int64_t refused_unreported_ = 0;
  std::int64_t last_report_ns_ = 0;
  bool reported_any_ = false;
  std::int64_t last_accept_ns_ = 0;  // host clock
  bool stale_reported_ = false;
  std::string last_refusal_;
  transport::Writer<msg::JointState> state_writer_;
  transport::Writer<msg::Event> event_writer_;
};

class Ros2Publisher {
 public:
  // Advertises the robot on `ros` and publishes the URDF `urdf_text` once.
  Ros2Publisher(ros2::Participant& ros, const model::RobotModel& robot, std::string urdf_text,
                ros2::JointNames names, double rate_hz);

  // Publishes `state` (joint states and tf, stamped `now_ns`, host clock) when one
  // period has passed since the last publication; true when it did.
  bool offer(const msg::JointState& state, std::int64_t now_ns);
  // Whether offer() at now_ns would publish (so a caller can skip building the state).
  bool due(std::int64_t now_ns) const { return now_ns >= next_ns_; }
  std::int64_t published() const { return published_; }

 private:
  ros2::Participant& ros_;
  ros2::JointNames names_;
  ros2::TransformTree tree_;
  std::string base_frame_;
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  std::int64_t published_ = 0;
  std::vector<ros2::Transform> transforms_;
};

class Ros2Commander {
 public:
  // Reads heed's JointCommand on `heed`; advertises `dds_topic` ("rt/...") on `ros`.
  Ros2Commander(transport::Transport& heed, ros2::Participant& ros, ros2::JointNames names,
                std::string_view dds_topic, double rate_hz, double lead_s);

  // Sends what is due of the commands received (call after the transport's poll);
  // `now_ns` is this host's clock. Returns how many trajectories it sent.
  int poll(std::int64_t now_ns);

  std::int64_t sent() const { return sent_; }
  std::int64_t stops_sent() const { return stops_sent_; }

 private:
  ros2::Participant& ros_;
  ros2::JointNames names_;
  std::int64_t period_ns_;
  std::int64_t lead_ns_;
  std::int64_t next_ns_ = 0;
  bool pending_ = false;
  bool stopped_ = false;
  msg::JointCommand latest_;
  std::int64_t sent_ = 0, stops_sent_ = 0;
  transport::Reader<msg::JointCommand> reader_;
};

}  // namespace heed::twin

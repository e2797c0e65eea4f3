// The mirror following a ROS 2 robot, and the twin's arm to ROS 2 (ros2_robot.hpp).
#include "heed/twin/ros2_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "heed/core/robot_model.hpp"
#include "heed/twin/mirror.hpp"

namespace heed::twin {
namespace {
constexpr std::int64_t kReportEveryNs = 1'000'000'000;  // refusals: at most one Event a second

std::string seconds(std::int64_t ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", static_cast<double>(ns) * 1e-9);
  return text;
}
}  // namespace

Ros2Follower::Ros2Follower(transport::Transport& heed, ros2::Participant& ros, ros2::JointNames names, double stale_s,
                           bool republish)
    : heed_(heed), ros_(ros), names_(std::move(names)),
      stale_ns_(static_cast<std::int64_t>(std::llround(stale_s * 1e9))) {
  ros_.subscribe_joint_states();
  if (republish) state_writer_ = heed_.writer<msg::JointState>();
  event_writer_ = heed_.writer<msg::Event>();
}

void Ros2Follower::refuse(const std::string& reason, std::int64_t now_ns) {
  ++refused_;
  ++refused_unreported_;
  last_refusal_ = reason;
  if (reported_any_ && now_ns - last_report_ns_ < kReportEveryNs) return;
  msg::Event e;
  e.stamp_ns = now_ns;
  e.source = "mirror";
  e.level = msg::EventLevel::Warning;
  e.kind = "ros2_joint_state_refused";
  e.detail = "ROS 2 JointState on " + std::string(ros2::kJointStatesTopic) + " refused: " + reason;
  if (refused_unreported_ > 1) e.detail += " (" + std::to_string(refused_unreported_) + " refused since the last report)";
  std::fprintf(stderr, "heed-mirror: %s\n", e.detail.c_str());
  event_writer_.publish(e);
  reported_any_ = true;
  last_report_ns_ = now_ns;
  refused_unreported_ = 0;
}

int Ros2Follower::poll(MirrorNode& mirror, std::int64_t now_ns) {
  inbox_.clear();
  ros_.take_joint_states(inbox_);
  int accepted = 0;
  for (const auto& message : inbox_) {
    ros2::Conversion c = ros2::to_heed(message, names_);
    if (!c.ok) {
      refuse(c.reason, now_ns);
      continue;
    }
    const std::int64_t age = now_ns - c.state.stamp_ns;
    if (stale_ns_ > 0 && age > stale_ns_) {
      refuse("header.stamp " + std::to_string(message.stamp.sec) + "." + std::to_string(message.stamp.nanosec) +
                 " is " + seconds(age) + " s behind this host's clock (twin.ros2.stale_s = " + seconds(stale_ns_) + ")",
             now_ns);
      continue;
    }
    mirror.report(c.state);
    if (state_writer_) state_writer_.publish(c.state);
    ++accepted_;
    ++accepted;
    last_accept_ns_ = now_ns;
    stale_reported_ = false;
  }
  if (stale_ns_ > 0 && accepted_ > 0 && !stale_reported_ && now_ns - last_accept_ns_ > stale_ns_) {
    msg::Event e;
    e.stamp_ns = now_ns;
    e.source = "mirror";
    e.level = msg::EventLevel::Warning;
    e.kind = "ros2_joint_states_stale";
    e.detail = "no usable ROS 2 JointState on " + std::string(ros2::kJointStatesTopic) + " for " +
               seconds(now_ns - last_accept_ns_) + " s (twin.ros2.stale_s = " + seconds(stale_ns_) + ")";
    std::fprintf(stderr, "heed-mirror: %s\n", e.detail.c_str());
    event_writer_.publish(e);
    stale_reported_ = true;
  }
  return accepted;
}

Ros2Publisher::Ros2Publisher(ros2::Participant& ros, const model::RobotModel& robot, std::string urdf_text,
                             ros2::JointNames names, double rate_hz)
    : ros_(ros), names_(std::move(names)), tree_(robot), base_frame_(robot.link(robot.root_link()).name),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))) {
  ros_.advertise_robot();
  ros_.publish_robot_description(urdf_text);
}

bool Ros2Publisher::offer(const msg::JointState& state, std::int64_t now_ns) {
  if (now_ns < next_ns_) return false;
  // One period on; after a gap (the first call, a pause) one period from now.
  next_ns_ = now_ns - next_ns_ >= period_ns_ ? now_ns + period_ns_ : next_ns_ + period_ns_;
  msg::JointState stamped = state;
  stamped.stamp_ns = now_ns;
  ros_.publish_joint_state(ros2::from_heed(stamped, names_, base_frame_));
  tree_.compute(stamped, transforms_);
  ros_.publish_tf(transforms_);
  ++published_;
  return true;
}

Ros2Commander::Ros2Commander(transport::Transport& heed, ros2::Participant& ros, ros2::JointNames names,
                             std::string_view dds_topic, double rate_hz, double lead_s)
    : ros_(ros), names_(std::move(names)), period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))),
      lead_ns_(static_cast<std::int64_t>(std::llround(lead_s * 1e9))) {
  ros_.advertise_trajectory(dds_topic);
  reader_ = heed.reader<msg::JointCommand>([this](const msg::JointCommand& c) {
    latest_ = c;
    pending_ = true;
  });
}

int Ros2Commander::poll(std::int64_t now_ns) {
  if (!pending_) return 0;
  const bool stop = latest_.mode == msg::JointCommandMode::Stop;
  // A stop goes out at once (and once); motion at the rate, the latest command.
  if (stop && stopped_) {
    pending_ = false;
    return 0;
  }
  if (!stop && !stopped_ && now_ns < next_ns_) return 0;
  ros_.publish_trajectory(ros2::trajectory_from_heed(latest_, names_, lead_ns_));
  pending_ = false;
  stopped_ = stop;
  ++sent_;
  if (stop) ++stops_sent_;
  next_ns_ = now_ns - next_ns_ >= period_ns_ ? now_ns + period_ns_ : next_ns_ + period_ns_;
  return 1;
}

}  // namespace heed::twin

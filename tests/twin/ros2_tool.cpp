// heed's side of the ROS 2 bridge tests (tests/twin/ros2_*_test.sh), through heed's
// own code (heed::ros2, heed::transport), the counterpart of ros2_probe.c:
//
//   heed_ros2_tool write DOMAIN SECONDS EXPECTED_JSON
//       publishes, as heed-twin does (heed::ros2::Participant, from_heed,
//       TransformTree), one fixed arm state at 20 Hz for SECONDS, after writing what
//       it publishes to EXPECTED_JSON: {"joint_state": {...}, "tf": [...]}.
//   heed_ros2_tool read DOMAIN SECONDS
//       subscribes to rt/joint_states as heed-mirror does and prints one JSON line
//       per message: heed's reading of it (ros2::to_heed) or its refusal.
//   heed_ros2_tool echo DOMAIN SECONDS
//       prints heed's JointState, Event and TwinDivergence on heed's domain DOMAIN as
//       JSON lines {"topic": ..., "sample": ...}.
//   heed_ros2_tool command DOMAIN SECONDS EXPECTED_JSON
//       publishes heed's JointCommand on heed's domain DOMAIN at 1 kHz, as the
//       controller does: a slow sine on every joint for the first two thirds of
//       SECONDS, then Stop; writes every command sent to EXPECTED_JSON
//       ({"commands": [{"mode", "position", "velocity"}...], "first_stop_ns": host
//       clock of the first Stop sent}).
// The robot is config/heed.json's (core/models/lwr4.urdf), with its joint names.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/message_json.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/ros2.hpp"

namespace {

using namespace heed;
using steady = std::chrono::steady_clock;

nlohmann::json numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const double x : v) a.push_back(std::isnan(x) ? nlohmann::json() : nlohmann::json(x));
  return a;
}

int write(int domain, double seconds, const std::string& expected_file) {
  const auto robot = model::RobotModel::load_default();
  const ros2::JointNames names(robot);
  ros2::Participant p(ros2::ParticipantOptions{domain, {}, "heed_ros2_tool"});
  p.advertise_robot();
  std::ifstream urdf(model::default_robot_urdf(), std::ios::binary);
  std::ostringstream text;
  text << urdf.rdbuf();
  p.publish_robot_description(text.str());

  msg::JointState state;
  state.stamp_ns = 1'765'000'000'123'456'789;  // fixed: the decoder checks it bit for bit
  for (int i = 0; i < msg::kArmJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    state.position[k] = 0.1 * (i + 1) - 0.35 + 1e-9 * (i + 1);
    state.velocity[k] = -0.05 * (i + 1);
    state.effort[k] = 2.5 * (i + 1) - 7;
  }
  state.gripper_opening = 0.042;
  const ros2::JointState js = ros2::from_heed(state, names, "lwr_base");
  std::vector<ros2::Transform> tf;
  ros2::TransformTree(robot).compute(state, tf);

  nlohmann::json expected;
  expected["joint_state"] = {{"sec", js.stamp.sec},           {"nanosec", js.stamp.nanosec},
                             {"frame_id", js.frame_id},       {"name", js.name},
                             {"position", numbers(js.position)}, {"velocity", numbers(js.velocity)},
                             {"effort", numbers(js.effort)}};
  expected["tf"] = nlohmann::json::array();
  for (const auto& t : tf)
    expected["tf"].push_back({{"sec", t.stamp.sec},
                              {"nanosec", t.stamp.nanosec},
                              {"frame_id", t.frame_id},
                              {"child_frame_id", t.child_frame_id},
                              {"translation", t.translation},
                              {"rotation", t.rotation}});
  std::ofstream(expected_file) << expected.dump(1) << "\n";

  const auto end = steady::now() + std::chrono::duration<double>(seconds);
  while (steady::now() < end) {
    p.publish_joint_state(js);
    p.publish_tf(tf);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

int read(int domain, double seconds) {
  const auto robot = model::RobotModel::load_default();
  const ros2::JointNames names(robot);
  ros2::Participant p(ros2::ParticipantOptions{domain, {}, "heed_ros2_tool"});
  p.subscribe_joint_states();
  std::vector<ros2::JointState> inbox;
  const auto end = steady::now() + std::chrono::duration<double>(seconds);
  while (steady::now() < end) {
    (void)p.wait(std::chrono::milliseconds(20));
    inbox.clear();
    p.take_joint_states(inbox);
    for (const auto& m : inbox) {
      const ros2::Conversion c = ros2::to_heed(m, names);
      nlohmann::json line = {{"ok", c.ok}, {"reason", c.reason}, {"names", m.name}};
      if (c.ok) {
        line["stamp_ns"] = c.state.stamp_ns;
        line["position"] = numbers({c.state.position.begin(), c.state.position.end()});
        line["velocity"] = numbers({c.state.velocity.begin(), c.state.velocity.end()});
        line["effort"] = numbers({c.state.effort.begin(), c.state.effort.end()});
      }
      std::cout << line.dump() << std::endl;
    }
  }
  return 0;
}

int echo(int domain, double seconds) {
  transport::DdsOptions o;
  o.node_name = "ros2_tool";
  o.domain_id = domain;
  transport::DdsTransport t(o);
  auto line = [](const char* topic, const auto& sample) {
    nlohmann::json j;
    msg::to_json(j, sample);
    // NaN has no JSON form: nlohmann writes null.
    std::cout << nlohmann::json{{"topic", topic}, {"sample", j}}.dump() << std::endl;
  };
  auto states = t.reader<msg::JointState>([&](const msg::JointState& s) { line("JointState", s); });
  auto events = t.reader<msg::Event>([&](const msg::Event& e) { line("Event", e); });
  auto divergence = t.reader<msg::TwinDivergence>([&](const msg::TwinDivergence& d) {
    msg::TwinDivergence small = d;
    small.predicted_links.clear();
    line("TwinDivergence", small);
  });
  const auto end = steady::now() + std::chrono::duration<double>(seconds);
  while (steady::now() < end) t.wait(std::chrono::milliseconds(20));
  return 0;
}

int command(int domain, double seconds, const std::string& expected_file) {
  transport::DdsOptions o;
  o.node_name = "ros2_tool";
  o.domain_id = domain;
  transport::DdsTransport t(o);
  auto writer = t.writer<msg::JointCommand>();
  nlohmann::json sent = nlohmann::json::array();
  std::int64_t first_stop_ns = 0;  // host clock, as the probe's arrivals
  const auto start = steady::now();
  const auto end = start + std::chrono::duration<double>(seconds);
  auto next = start;
  for (int k = 0; steady::now() < end; ++k) {
    const double s = 1e-3 * k;
    msg::JointCommand c;
    c.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
    c.source = "controller";
    c.mode = s < seconds * 2 / 3 ? msg::JointCommandMode::Position : msg::JointCommandMode::Stop;
    for (int i = 0; i < msg::kArmJoints; ++i) {
      const auto j = static_cast<std::size_t>(i);
      c.position[j] = 0.2 * std::sin(0.5 * s + i) + 1e-9 * k;
      c.velocity[j] = 0.1 * std::cos(0.5 * s + i);
    }
    writer.publish(c);
    if (c.mode == msg::JointCommandMode::Stop && first_stop_ns == 0)
      first_stop_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
    sent.push_back({{"mode", c.mode == msg::JointCommandMode::Stop ? "stop" : "position"},
                    {"position", c.position},
                    {"velocity", c.velocity}});
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  std::ofstream(expected_file) << nlohmann::json{{"commands", sent}, {"first_stop_ns", std::to_string(first_stop_ns)}}.dump()
                               << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: heed_ros2_tool write|read|echo|command DOMAIN SECONDS [EXPECTED_JSON]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const int domain = std::atoi(argv[2]);
  const double seconds = std::atof(argv[3]);
  try {
    if (mode == "write" && argc >= 5) return write(domain, seconds, argv[4]);
    if (mode == "read") return read(domain, seconds);
    if (mode == "echo") return echo(domain, seconds);
    if (mode == "command" && argc >= 5) return command(domain, seconds, argv[4]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed_ros2_tool: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "heed_ros2_tool: unknown mode %s\n", mode.c_str());
  return 2;
}

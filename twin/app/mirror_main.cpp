// heed-mirror: the twin's mirror role (twin/include/heed/twin/mirror.hpp) in its own
// process over DDS. It follows a robot's JointState, the JointCommands and
// GripperCommands sent to it and the tracked humans (HumanSkeleton; --truth:
// WorldTruth), keeps the unperturbed model of the arm in its own Bullet world, and
// publishes TwinDivergence once per twin.mirror.horizon_s. A side-by-side run is a
// heed-twin started with --set twin.perturbation.level=L (it plays the robot) and
// this process beside it; in lock step name it "mirror" in heed-twin's --nodes.
//
// --source ros2 (twin.mirror.source = ros2): the robot is a ROS 2 robot publishing
// sensor_msgs/JointState on /joint_states in DDS domain twin.ros2.domain_id
// (Ros2Follower, twin/include/heed/twin/ros2_robot.hpp; deploy/ROS2.md); the robot's
// messages drive the mirror, in real time only. With twin.ros2.command_out it also
// sends heed's JointCommand to that robot's joint_trajectory_controller
// (Ros2Commander); heed's monitor is not a certified safety function.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>

#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/ros2.hpp"
#include "heed/twin/mirror.hpp"
#include "heed/twin/ros2_robot.hpp"

int main(int argc, char** argv) {
  bool truth = false;
  std::string source;
  auto parsed = heed::parse_process_options(
      argc, argv, "heed-mirror",
      "The mirror twin: follows a robot's JointState and commands with the unperturbed model of the arm and "
      "publishes TwinDivergence once per twin.mirror.horizon_s, over DDS.",
      [&](CLI::App& app) {
        app.add_flag("--truth", truth, "the humans from WorldTruth (simulation) instead of HumanSkeleton");
        app.add_option("--source", source,
                       "what to follow: heed (heed's JointState) or ros2 (a ROS 2 robot's /joint_states on "
                       "twin.ros2.domain_id); default twin.mirror.source")
            ->check(CLI::IsMember({"heed", "ros2"}));
      });
  if (!parsed.options) return parsed.exit_code;
  auto& options = parsed.options;
  if (!source.empty())
    if (auto s = options->config.set("twin.mirror.source=" + source); !s) {
      std::fprintf(stderr, "heed-mirror: --source: %s\n", s.message().c_str());
      return 2;
    }
  try {
    const auto robot = heed::model::RobotModel::load_default();
    auto mirror_options = heed::twin::MirrorOptions::from_config(options->config);
    mirror_options.humans_from_truth = truth;
    mirror_options.keep_history = false;
    const bool ros2 = mirror_options.source == heed::twin::MirrorSource::Ros2;
    if (ros2 && options->lockstep) {
      std::fprintf(stderr, "heed-mirror: --lockstep needs source heed (a ROS 2 robot runs in real time)\n");
      return 2;
    }
    const bool command_out = options->config.boolean("twin.ros2.command_out");
    const std::string command_topic = options->config.string("twin.ros2.command_topic");
    if (command_out && !ros2) {
      std::fprintf(stderr, "heed-mirror: twin.ros2.command_out needs twin.mirror.source = ros2 (the robot it commands)\n");
      return 2;
    }
    if (command_out && (command_topic.size() < 2 || command_topic.front() != '/')) {
      std::fprintf(stderr, "heed-mirror: twin.ros2.command_topic = '%s': expected a ROS topic name starting with '/'\n",
                   command_topic.c_str());
      return 2;
    }
    heed::transport::DdsTransport transport(heed::dds_options(*options, "mirror"));
    heed::twin::MirrorNode node(transport, robot, mirror_options);
    auto runner_options = heed::node_runner_options(options->config, options->lockstep);
    std::unique_ptr<heed::ros2::Participant> participant;
    std::unique_ptr<heed::twin::Ros2Follower> follower;
    std::unique_ptr<heed::twin::Ros2Commander> commander;
    if (ros2) {
      auto ros_options = heed::ros2::participant_options_from_config(options->config, "heed-mirror");
      if (!options->dds_config.empty()) ros_options.config_file = options->dds_config;
      participant = std::make_unique<heed::ros2::Participant>(ros_options);
      follower = std::make_unique<heed::twin::Ros2Follower>(
          transport, *participant, heed::ros2::JointNames::from_config(robot, options->config),
          options->config.number("twin.ros2.stale_s"), options->config.boolean("twin.ros2.republish"));
      std::fprintf(stderr, "heed-mirror: following ROS 2 %s on domain %d\n",
                   std::string(heed::ros2::kJointStatesTopic).c_str(), ros_options.domain_id);
      if (command_out) {
        const auto names = heed::ros2::JointNames::from_config(robot, options->config);
        commander = std::make_unique<heed::twin::Ros2Commander>(
            transport, *participant, names, "rt" + command_topic, options->config.number("twin.ros2.command_rate_hz"),
            options->config.number("twin.ros2.command_lead_s"));
        std::fprintf(stderr,
                     "heed-mirror: sending heed's JointCommand to the robot as trajectory_msgs/JointTrajectory on %s "
                     "(twin.ros2.command_out). heed's separation monitor is not a certified safety function: the "
                     "robot's own safety must stop it.\n",
                     command_topic.c_str());
      }
      // Commanding, the loop wakes every millisecond whatever the robot sends, so that a
      // stop leaves within a millisecond of reaching this process.
      runner_options.wait_source = [&](std::chrono::nanoseconds slice) {
        (void)participant->wait(commander ? std::min<std::chrono::nanoseconds>(slice, std::chrono::milliseconds(1))
                                          : slice);
      };
      runner_options.poll_source = [&] {
        const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
        (void)follower->poll(node, now);
        if (commander) (void)commander->poll(now);
      };
    }
    heed::NodeRunner runner(transport, node, runner_options);
    return runner.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed-mirror: %s\n", e.what());
    return 1;
  }
}

// heed-twin: the twin process. Plays a scenario in the Bullet world and owns the
// clock, over DDS (or, with --inproc, alone on an in-process bus for smoke tests).
//
//   heed-twin --scenario pick-and-place                 real time, DDS
//   heed-twin --lockstep --nodes perception,controller  lock-step with those nodes
//   heed-twin --help
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <cstdio>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/lockstep.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/ros2.hpp"
#include "heed/twin/ros2_robot.hpp"
#include "heed/twin/simulation.hpp"
#include "heed/twin/twin_node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Arguments {
  std::string scenario = "pick-and-place";
  std::optional<std::string> config_file;
  std::vector<std::string> sets;
  std::optional<std::int64_t> seed;
  bool lockstep = false;
  std::vector<std::string> nodes;
  bool until_done = false;
  bool paused = false;
  bool inproc = false;
};

void add_options(CLI::App& app, Arguments& a) {
  app.add_option("--scenario", a.scenario, "scenario name in scenarios/ or a file (default: pick-and-place)")
      ->type_name("NAME|FILE");
  app.add_option("--config", a.config_file, "parameter file (default: config/heed.json)")->type_name("FILE");
  app.add_option("--set", a.sets, "override one parameter (repeatable), e.g. --set clock.real_time_factor=2")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_option("--seed", a.seed, "override the scenario's seed")->type_name("N")->check(CLI::Range(0L, 2147483647L));
  auto* realtime = app.add_flag_callback(
      "--realtime", [] {}, "pace to the wall clock x clock.real_time_factor (default)");
  auto* lockstep =
      app.add_flag("--lockstep", a.lockstep, "advance a step only when every node of --nodes answered the last")
          ->excludes(realtime);
  auto* nodes = app.add_option("--nodes", a.nodes, "the lock-step nodes, comma-separated (required with --lockstep)")
                    ->type_name("A,B,C")
                    ->delimiter(',')
                    ->allow_extra_args(false);
  lockstep->needs(nodes);
  nodes->needs(lockstep);
  app.add_flag("--until-done", a.until_done, "exit when the scenario ends (its duration limit or a stop command)");
  app.add_flag("--paused", a.paused, "load the scenario and wait for a start command");
  app.add_flag("--inproc", a.inproc, "no DDS: run alone on an in-process bus (smoke tests)")->excludes(lockstep);
  app.footer(
      "Exit status: 0 done or stopped, 1 runtime failure (a lock-step node did not answer), 2 bad arguments, "
      "scenario or configuration.");
}

// Waits until every lock-step node's heartbeat has been seen, so that none misses
// the first Clock. False on timeout (missing names in `missing`).
// `seen` is filled by a Heartbeat reader that lives as long as the run: the lock-step
// barrier counts the nodes' heartbeats too, so a reader must keep receiving them.
bool wait_for_nodes(heed::transport::Transport& transport, const std::vector<std::string>& nodes,
                    const std::set<std::string>& seen, std::chrono::nanoseconds timeout,
                    std::vector<std::string>& missing) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!g_stop) {
    missing.clear();
    for (const auto& n : nodes)
      if (!seen.contains(n)) missing.push_back(n);
    if (missing.empty()) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    transport.wait(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments args;
  CLI::App app(
      "Plays a scenario in the Bullet twin and publishes Clock, JointState, WorldTruth, ScenarioStatus and "
      "Event; follows JointCommand, GripperCommand, ScenarioControl. With twin.ros2.publish (--set "
      "twin.ros2.publish=true) it also publishes its arm to ROS 2 on domain twin.ros2.domain_id: /joint_states, "
      "/robot_description, /tf (deploy/ROS2.md).",
      "heed-twin");
  heed::command_line::format(app);
  add_options(app, args);
  if (auto exit = heed::command_line::parse(app, argc, argv)) return *exit;
  std::erase(args.nodes, std::string());
  if (args.lockstep && args.nodes.empty())
    return heed::command_line::usage_error(app, "--nodes: needs at least one node name");

  auto loaded_config = heed::config::load_with_sets(args.config_file.value_or(std::string()), args.sets);
  if (!loaded_config) {
    std::cerr << "heed-twin: " << loaded_config.message() << "\n";
    return 2;
  }
  heed::config::Config config = std::move(loaded_config).value();
  auto loaded = heed::twin::load_scenario(args.scenario);
  if (!loaded.ok()) {
    std::cerr << "heed-twin: " << loaded.message() << "\n";
    return 2;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  std::shared_ptr<heed::transport::Bus> bus;
  std::unique_ptr<heed::transport::Transport> transport;
  try {
    if (args.inproc) {
      bus = heed::transport::make_bus();
      transport = std::make_unique<heed::transport::InprocTransport>(bus, "twin");
    } else {
      transport = heed::transport::make_default_transport("twin", config, args.lockstep);
    }
  } catch (const std::exception& e) {
    std::cerr << "heed-twin: transport: " << e.what() << "\n";
    return 1;
  }

  heed::twin::TwinNodeOptions options;
  options.mode = args.lockstep ? heed::msg::ClockMode::LockStep : heed::msg::ClockMode::RealTime;
  options.seed = args.seed;
  options.autostart = !args.paused;
  std::unique_ptr<heed::twin::TwinNode> twin;
  try {
    twin = std::make_unique<heed::twin::TwinNode>(*transport, config, *loaded, options);
  } catch (const std::exception& e) {
    std::cerr << "heed-twin: " << e.what() << "\n";
    return 2;
  }
  // The arm to ROS 2 tools (rviz, Foxglove): twin.ros2.publish.
  std::optional<heed::model::RobotModel> ros2_robot;
  std::unique_ptr<heed::ros2::Participant> ros2_participant;
  std::unique_ptr<heed::twin::Ros2Publisher> ros2_publisher;
  heed::msg::JointState ros2_state;
  if (config.boolean("twin.ros2.publish")) {
    try {
      ros2_robot = heed::model::RobotModel::load_default();
      std::ifstream urdf(heed::model::default_robot_urdf(), std::ios::binary);
      std::ostringstream urdf_text;
      urdf_text << urdf.rdbuf();
      if (!urdf) throw std::runtime_error("cannot read " + heed::model::default_robot_urdf().string());
      ros2_participant =
          std::make_unique<heed::ros2::Participant>(heed::ros2::participant_options_from_config(config, "heed-twin"));
      ros2_publisher = std::make_unique<heed::twin::Ros2Publisher>(
          *ros2_participant, *ros2_robot, urdf_text.str(), heed::ros2::JointNames::from_config(*ros2_robot, config),
          config.number("twin.ros2.publish_rate_hz"));
      std::cerr << "heed-twin: publishing the arm to ROS 2 on domain " << config.integer("twin.ros2.domain_id") << "\n";
    } catch (const std::exception& e) {
      std::cerr << "heed-twin: ROS 2: " << e.what() << "\n";
      return 2;
    }
  }
  auto publish_ros2 = [&] {
    if (!ros2_publisher) return;
    const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
    if (!ros2_publisher->due(now)) return;
    twin->simulation().fill_joint_state(ros2_state);
    (void)ros2_publisher->offer(ros2_state, now);
  };
  const double step_s = config.number("clock.physics_step_s");
  std::cerr << "heed-twin: scenario " << loaded->name << " (" << loaded->file.string()
            << "), seed " << twin->seed() << ", " << (args.lockstep ? "lock-step" : "real time") << ", transport "
            << transport->kind() << "\n";

  if (args.lockstep) {
    const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(config.number("clock.lockstep_timeout_s")));
    heed::lockstep::LockstepBarrier barrier(*transport, args.nodes);
    std::set<std::string> seen;
    auto heartbeats =
        transport->reader<heed::msg::Heartbeat>([&](const heed::msg::Heartbeat& h) { seen.insert(h.node); });
    std::vector<std::string> missing;
    if (!wait_for_nodes(*transport, args.nodes, seen, timeout, missing)) {
      if (g_stop) return 0;
      std::string names;
      for (const auto& n : missing) names += (names.empty() ? "" : ", ") + n;
      std::cerr << "heed-twin: lock-step nodes never appeared: " << names << "\n";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let discovery match the readers
    transport->poll();
    heed::msg::Clock clock = twin->advance(barrier.totals());
    while (!g_stop) {
      if (!barrier.wait_for_step(clock.step, timeout)) {
        if (g_stop) break;
        std::string names;
        for (const auto& n : barrier.missing()) names += (names.empty() ? "" : ", ") + n;
        std::cerr << "heed-twin: step " << clock.step << ": no answer within " << timeout.count() * 1e-9
                  << " s from " << names << "\n";
        return 1;
      }
      if (args.until_done && twin->finished()) break;
      clock = twin->advance(barrier.totals());
      publish_ros2();
    }
  } else {
    using steady = std::chrono::steady_clock;
    auto next = steady::now();
    while (!g_stop) {
      transport->poll();
      twin->advance({});
      publish_ros2();
      if (args.until_done && twin->finished()) break;
      next += std::chrono::duration_cast<steady::duration>(
          std::chrono::duration<double>(step_s / twin->real_time_factor()));
      const auto now = steady::now();
      if (now > next + std::chrono::milliseconds(100)) next = now;  // fell behind: do not race to catch up
      std::this_thread::sleep_until(next);
    }
  }
  std::cerr << "heed-twin: " << twin->state() << " at t = " << twin->simulation().time() << " s\n";
  return 0;
}

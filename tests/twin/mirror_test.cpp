// Side-by-side runs: a sim twin with a perturbed plant and a mirror twin
// that follows it, in lock step over the in-process transport, driven by a
// deterministic stand-in controller (a smooth oscillation of every joint) with a
// person standing in front of the robot. The divergence is near zero when the two
// share the model (level 0) and grows with the perturbation level.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "heed/core/inproc_system.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/ros2.hpp"
#include "heed/twin/mirror.hpp"
#include "heed/twin/simulation.hpp"
#include "heed/twin/twin_node.hpp"

namespace heed::twin {
namespace {

// Commands q0 + A sin(2π f t + φ_i) on every joint (velocity feed-forward included),
// closes the gripper at 1 s and opens it at 2 s. Open loop: the same commands
// whatever the plant does, so that runs at different levels see the same inputs.
class Oscillator final : public Node {
 public:
  Oscillator(transport::Transport& t, msg::ArmVector q0) : q0_(q0) {
    commands_ = t.writer<msg::JointCommand>();
    gripper_ = t.writer<msg::GripperCommand>();
  }
  std::string_view name() const override { return "controller"; }
  void on_clock(const msg::Clock& clock) override {
    const double t = static_cast<double>(clock.stamp_ns) * 1e-9;
    msg::JointCommand c;
    c.stamp_ns = clock.stamp_ns;
    c.source = "controller";
    constexpr double kAmplitude = 0.25, kOmega = 2 * M_PI * 0.5;
    const double ramp = std::min(1.0, t / 0.5);  // start at rest
    for (std::size_t i = 0; i < c.position.size(); ++i) {
      const double phase = 0.7 * static_cast<double>(i);
      c.position[i] = q0_[i] + ramp * kAmplitude * (std::sin(kOmega * t + phase) - std::sin(phase));
      c.velocity[i] = ramp * kAmplitude * kOmega * std::cos(kOmega * t + phase);
    }
    commands_.publish(c);
    if (clock.step == 1000) gripper_.publish({clock.stamp_ns, msg::GripperAction::Close, "controller"});
    if (clock.step == 2000) gripper_.publish({clock.stamp_ns, msg::GripperAction::Open, "controller"});
  }

 private:
  msg::ArmVector q0_;
  transport::Writer<msg::JointCommand> commands_;
  transport::Writer<msg::GripperCommand> gripper_;
};

// pick-and-give with bob standing still 1.1 m in front of the robot, facing it.
Scenario standing_person() {
  auto r = load_scenario("pick-and-give");
  EXPECT_TRUE(r.ok()) << r.message();
  Scenario s = *r;
  s.robot.script.reset();
  s.humans.resize(1);
  s.humans[0].start_xy = {1.1, 0.3};
  s.humans[0].start_yaw = M_PI;
  s.humans[0].timeline.clear();
  return s;
}

struct RunResult {
  DivergenceStats stats;
  std::vector<msg::TwinDivergence> history;
  std::size_t published = 0;
  std::size_t links = 0;
};

// via_ros2: the mirror follows the sim twin as it follows a ROS 2 robot (source
// ros2): each of the twin's JointStates goes through sensor_msgs/JointState
// (ros2::from_heed, ros2::to_heed) into MirrorNode::report, none through on_clock.
RunResult side_by_side(double level, int steps, bool via_ros2 = false) {
  config::Config config = config::Config::load_default();
  EXPECT_TRUE(config.set("twin.perturbation.level=" + std::to_string(level)).ok());
  const auto robot = model::RobotModel::load_default();
  const Scenario scenario = standing_person();
  InprocSystem system;
  TwinNodeOptions twin_options;
  twin_options.mode = msg::ClockMode::LockStep;
  twin_options.seed = 7;
  TwinNode sim(system.make_transport("twin"), config, scenario, twin_options);
  Oscillator controller(system.make_transport("controller"), scenario.robot.initial_posture);
  auto mirror_options = MirrorOptions::from_config(config);
  mirror_options.humans_from_truth = true;  // no perception here
  if (via_ros2) mirror_options.source = MirrorSource::Ros2;
  MirrorNode mirror(system.make_transport("mirror"), robot, mirror_options);
  RunResult result;
  auto& probe = system.make_transport("probe");
  const ros2::JointNames names(robot);
  transport::Reader<msg::JointState> ros2_robot;
  if (via_ros2)
    ros2_robot = probe.reader<msg::JointState>([&](const msg::JointState& state) {
      const auto c = ros2::to_heed(ros2::from_heed(state, names), names);
      ASSERT_TRUE(c.ok) << c.reason;
      mirror.report(c.state);
    });
  auto reader = probe.reader<msg::TwinDivergence>([&](const msg::TwinDivergence& d) {
    ++result.published;
    result.links = d.predicted_links.size();
  });
  system.set_clock(sim, system.transport("twin"));
  system.add_node(controller, system.transport("controller"));
  system.add_node(mirror, system.transport("mirror"));
  for (int i = 0; i < steps; ++i) {
    system.step();
    if (via_ros2) probe.poll();
  }
  probe.poll();
  system.shutdown();
  result.history = mirror.history();
  result.stats = summarise(result.history);
  std::printf("level %.2f: %d windows, joint mean %.3g p95 %.3g max %.3g rad, ee mean %.3g max %.3g m, "
              "separation error mean %.3g max %.3g m (%d windows with a person)\n",
              level, result.stats.windows, result.stats.joint_mean, result.stats.joint_p95, result.stats.joint_max,
              result.stats.ee_mean, result.stats.ee_max, result.stats.separation_mean, result.stats.separation_max,
              result.stats.separation_windows);
  return result;
}

constexpr int kSteps = 3000;  // 3 s simulated: 29 windows of 100 ms after the first

TEST(Mirror, SharedDynamicsGiveNearZeroDivergence) {
  const auto r = side_by_side(0.0, kSteps);
  ASSERT_GE(r.stats.windows, 28);
  EXPECT_EQ(r.published, r.history.size());
  EXPECT_GT(r.links, 7u);  // the model's arm for the dashboard
  for (const auto& d : r.history) EXPECT_NEAR(d.horizon_s, 0.1, 1e-9);
  EXPECT_EQ(r.stats.separation_windows, r.stats.windows);  // the person is tracked throughout
  // Bounds: the same Bullet model, the same commands, re-synchronised from the
  // reported state every 100 ms. Float (Bullet's btScalar) round-off only.
  EXPECT_LT(r.stats.joint_max, 1e-4);
  EXPECT_LT(r.stats.ee_max, 1e-4);
  EXPECT_LT(r.stats.separation_max, 1e-4);
}

TEST(Mirror, DivergenceGrowsWithThePerturbation) {
  const double levels[] = {0.5, 1.0, 2.0};
  DivergenceStats s[3];
  for (int i = 0; i < 3; ++i) s[i] = side_by_side(levels[i], kSteps).stats;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(s[i].joint_mean, 1e-4) << "level " << levels[i];
    EXPECT_GT(s[i].separation_windows, 0);
  }
  for (int i = 0; i + 1 < 3; ++i) {
    EXPECT_GT(s[i + 1].joint_mean, s[i].joint_mean) << "levels " << levels[i] << " -> " << levels[i + 1];
    EXPECT_GT(s[i + 1].ee_mean, s[i].ee_mean) << "levels " << levels[i] << " -> " << levels[i + 1];
    EXPECT_GT(s[i + 1].separation_mean, s[i].separation_mean) << "levels " << levels[i] << " -> " << levels[i + 1];
  }
}

// Source ros2: the same mirror, fed by report() from ROS 2 messages, follows as
// closely as through heed's JointState; and it ignores heed's JointState.
TEST(Mirror, FollowsThroughRos2JointStatesAsThroughHeeds) {
  const auto r = side_by_side(0.0, kSteps, true);
  ASSERT_GE(r.stats.windows, 28);
  EXPECT_EQ(r.published, r.history.size());
  EXPECT_LT(r.stats.joint_max, 1e-4);
  EXPECT_LT(r.stats.ee_max, 1e-4);
  const auto perturbed = side_by_side(1.0, kSteps, true);
  EXPECT_GT(perturbed.stats.joint_mean, 1e-4);
}

TEST(Mirror, Ros2SourceIgnoresHeedsJointStateAndTheSourceIsChecked) {
  config::Config config = config::Config::load_default();
  ASSERT_TRUE(config.set("twin.mirror.source=ros2").ok());
  auto options = MirrorOptions::from_config(config);
  EXPECT_EQ(options.source, MirrorSource::Ros2);
  const auto robot = model::RobotModel::load_default();
  auto bus = transport::make_bus();
  transport::InprocTransport robot_side(bus, "twin"), mirror_side(bus, "mirror");
  MirrorNode mirror(mirror_side, robot, options);
  auto states = robot_side.writer<msg::JointState>();
  msg::JointState s;
  s.position = {0, 0.5, 0, 1.5, 0, 1, 0};
  for (int k = 0; k < 300; ++k) {
    s.stamp_ns = k * 1'000'000;
    states.publish(s);
    mirror_side.poll();
    mirror.on_clock(msg::Clock{});
  }
  EXPECT_EQ(mirror.reported(), nullptr) << "source ros2 followed heed's JointState";
  EXPECT_EQ(mirror.model_steps(), 0);
  for (int k = 0; k < 300; ++k) {
    s.stamp_ns = k * 1'000'000;
    mirror.report(s);
  }
  ASSERT_NE(mirror.reported(), nullptr);
  EXPECT_EQ(mirror.reported()->position, s.position);
  EXPECT_EQ(mirror.history().size(), 2u) << "a window per 100 ms of reported stamps";
  ASSERT_TRUE(config.set("twin.mirror.source=ros1").ok());
  EXPECT_THROW((void)MirrorOptions::from_config(config), std::invalid_argument);
}

TEST(Mirror, PlantDelaysCommandsByTheLatency) {
  Perturbation p;
  p.level = 2.0;  // 8 ms
  const Scenario scenario = standing_person();
  const auto robot = model::RobotModel::load_default();
  Simulation sim(robot, scenario, SimulationOptions{});
  PlantPerturbation plant(p, 0.001, 1);
  msg::JointCommand c;
  c.position = scenario.robot.initial_posture;
  plant.joint_command(c, 0);
  plant.release(7'000'000, sim);
  sim.step();
  EXPECT_NE(to_string(sim.arm_source()), "controller");
  plant.release(8'000'000, sim);
  sim.step();
  EXPECT_EQ(to_string(sim.arm_source()), "controller");
}

TEST(Mirror, SummaryStatistics) {
  std::vector<msg::TwinDivergence> h(20);
  for (int i = 0; i < 20; ++i) {
    h[static_cast<std::size_t>(i)].max_joint_error = i + 1;  // 1..20
    h[static_cast<std::size_t>(i)].predicted_min_separation = i < 10 ? 0.5 : -1;
    h[static_cast<std::size_t>(i)].actual_min_separation = i < 10 ? 0.4 : -1;
  }
  const auto s = summarise(h);
  EXPECT_EQ(s.windows, 20);
  EXPECT_EQ(s.separation_windows, 10);
  EXPECT_DOUBLE_EQ(s.joint_mean, 10.5);
  EXPECT_DOUBLE_EQ(s.joint_p95, 19);
  EXPECT_DOUBLE_EQ(s.joint_max, 20);
  EXPECT_NEAR(s.separation_mean, 0.1, 1e-12);
}

}  // namespace
}  // namespace heed::twin

// TwinNode over the in-process transport: what it publishes, how it answers scenario
// commands (bad ones are refused with a reason, never fatal), and lock-step
// determinism: two runs of the same scenario and seed give identical JointState logs.
#include <gtest/gtest.h>

#include <cmath>

#include "heed/core/inproc_system.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/twin/simulation.hpp"
#include "heed/twin/twin_node.hpp"

namespace heed::twin {
namespace {

Scenario starter(const std::string& name) {
  auto r = load_scenario(name);
  EXPECT_TRUE(r.ok()) << r.message();
  return *r;
}

// A probe on the bus: records what the twin publishes and sends it commands.
struct Probe {
  explicit Probe(transport::Transport& t) : transport(t) {
    js_reader = t.reader<msg::JointState>([this](const msg::JointState& s) { joint_states.push_back(s); });
    wt_reader = t.reader<msg::WorldTruth>([this](const msg::WorldTruth& w) { world_truths.push_back(w); });
    status_reader = t.reader<msg::ScenarioStatus>([this](const msg::ScenarioStatus& s) { statuses.push_back(s); });
    clock_reader = t.reader<msg::Clock>([this](const msg::Clock& c) { clocks.push_back(c); });
    event_reader = t.reader<msg::Event>([this](const msg::Event& e) { events.push_back(e); });
    control = t.writer<msg::ScenarioControl>();
    command = t.writer<msg::JointCommand>();
  }
  void send(msg::ScenarioCommand c, std::string argument = {}) {
    msg::ScenarioControl sc;
    sc.command_id = ++next_id;
    sc.command = c;
    sc.argument = std::move(argument);
    control.publish(sc);
  }
  transport::Transport& transport;
  transport::Reader<msg::JointState> js_reader;
  transport::Reader<msg::WorldTruth> wt_reader;
  transport::Reader<msg::ScenarioStatus> status_reader;
  transport::Reader<msg::Clock> clock_reader;
  transport::Reader<msg::Event> event_reader;
  transport::Writer<msg::ScenarioControl> control;
  transport::Writer<msg::JointCommand> command;
  std::vector<msg::JointState> joint_states;
  std::vector<msg::WorldTruth> world_truths;
  std::vector<msg::ScenarioStatus> statuses;
  std::vector<msg::Clock> clocks;
  std::vector<msg::Event> events;
  std::int64_t next_id = 0;
};

struct Rig {
  std::shared_ptr<transport::Bus> bus = transport::make_bus();
  transport::InprocTransport twin_transport{bus, "twin"};
  transport::InprocTransport probe_transport{bus, "probe"};
  Probe probe{probe_transport};
  TwinNode twin;
  explicit Rig(const std::string& scenario, TwinNodeOptions options = {})
      : twin(twin_transport, config::Config::load_default(), starter(scenario), options) {}
  void steps(int n) {
    for (int i = 0; i < n; ++i) {
      twin_transport.poll();
      (void)twin.advance({});
    }
    probe_transport.poll();
  }
};

TEST(TwinNode, PublishesClockJointStateAndWorldTruthAtTheirRates) {
  Rig rig("pick-and-give");
  rig.steps(100);
  EXPECT_EQ(rig.probe.clocks.size(), 100u);
  EXPECT_EQ(rig.probe.joint_states.size(), 100u);
  EXPECT_EQ(rig.probe.world_truths.size(), 10u);  // 100 Hz at the 1 ms step
  EXPECT_EQ(rig.probe.clocks.back().step, 99);
  EXPECT_EQ(rig.probe.clocks.back().stamp_ns, 100'000'000);
  EXPECT_EQ(rig.probe.joint_states.back().stamp_ns, 100'000'000);
  const auto& truth = rig.probe.world_truths.back();
  EXPECT_EQ(truth.scenario, "pick-and-give");
  ASSERT_EQ(truth.humans.size(), 1u);
  EXPECT_EQ(truth.humans[0].id, "bob");
  EXPECT_EQ(truth.objects.size(), 2u);
  EXPECT_EQ(truth.fixtures.size(), 2u);
  EXPECT_GE(truth.robot_links.size(), 8u);
  ASSERT_FALSE(rig.probe.statuses.empty());
  EXPECT_EQ(rig.probe.statuses.back().state, "running");
}

TEST(TwinNode, ScriptedTrajectoryMovesPublishedJointState) {
  Rig rig("pick-and-place");
  rig.steps(2000);
  const auto& first = rig.probe.joint_states.front().position;
  const auto& last = rig.probe.joint_states.back().position;
  EXPECT_GT(std::abs(last[0] - first[0]), 0.2);  // A1 turned toward the box
}

TEST(TwinNode, PauseStopsTimeAndResumeRestartsIt) {
  Rig rig("pick-and-place");
  rig.steps(10);
  rig.probe.send(msg::ScenarioCommand::Pause);
  rig.steps(20);
  EXPECT_EQ(rig.twin.state(), "paused");
  EXPECT_TRUE(rig.probe.clocks.back().paused);
  const auto paused_at = rig.probe.clocks.back().stamp_ns;
  rig.steps(10);
  EXPECT_EQ(rig.probe.clocks.back().stamp_ns, paused_at);
  rig.probe.send(msg::ScenarioCommand::Resume);
  rig.steps(10);
  EXPECT_EQ(rig.twin.state(), "running");
  EXPECT_GT(rig.probe.clocks.back().stamp_ns, paused_at);
  EXPECT_EQ(rig.probe.statuses.back().last_command_result, "");
}

TEST(TwinNode, InvalidCommandsAreAnsweredNotFatal) {
  Rig rig("pick-and-place");
  struct Case {
    msg::ScenarioCommand command;
    std::string argument;
    std::string expected;
  };
  const std::vector<Case> cases{
      {msg::ScenarioCommand::SetSpeed, "fast", "not a factor"},
      {msg::ScenarioCommand::SetSpeed, "1000", "not a factor"},
      {msg::ScenarioCommand::Load, "no-such-scenario", "no scenario named"},
      {msg::ScenarioCommand::Load, "", "needs a scenario"},
      {msg::ScenarioCommand::Resume, "", "not paused"},
      {msg::ScenarioCommand::SetParameter, "twin.gravity=5", "twin.gravity"},
      {msg::ScenarioCommand::InjectEvent, "{}", "needs a string \"kind\""},
      {msg::ScenarioCommand::InjectEvent, R"({"kind":"look_away","human":"nobody"})", "no human \"nobody\""},
  };
  for (const auto& c : cases) {
    rig.probe.send(c.command, c.argument);
    rig.steps(1);
    ASSERT_FALSE(rig.probe.statuses.empty());
    const auto& status = rig.probe.statuses.back();
    EXPECT_EQ(status.last_command_id, rig.probe.next_id);
    EXPECT_NE(status.last_command_result.find(c.expected), std::string::npos)
        << c.argument << ": " << status.last_command_result;
    EXPECT_EQ(rig.twin.state(), "running");
  }
  rig.probe.send(msg::ScenarioCommand::SetSpeed, "2.5");
  rig.steps(1);
  EXPECT_EQ(rig.probe.statuses.back().last_command_result, "");
  EXPECT_DOUBLE_EQ(rig.probe.clocks.back().real_time_factor, 2.5);
  rig.probe.send(msg::ScenarioCommand::SetParameter, "clock.real_time_factor=0.5");
  rig.steps(1);
  EXPECT_EQ(rig.probe.statuses.back().last_command_result, "");
  EXPECT_DOUBLE_EQ(rig.probe.clocks.back().real_time_factor, 0.5) << "a live edit of the speed applies at once";
}

TEST(TwinNode, InjectedEventsActOnTheHumanAndAreLogged) {
  Rig rig("pick-and-give");
  rig.steps(700);  // bob has started walking up to the table (his walk_to at 0.5 s)
  rig.probe.send(msg::ScenarioCommand::InjectEvent, R"({"kind":"walk_out","human":"bob","speed":2})");
  rig.steps(2);
  ASSERT_FALSE(rig.probe.statuses.empty());
  EXPECT_EQ(rig.probe.statuses.back().last_command_id, rig.probe.next_id);
  EXPECT_EQ(rig.probe.statuses.back().last_command_result, "");
  bool logged = false;
  for (const auto& e : rig.probe.events) logged = logged || (e.kind == "injected" && e.detail.find("bob: walk_out") == 0);
  EXPECT_TRUE(logged) << "an \"injected\" event names bob and the kind";
  rig.steps(500);  // 0.5 s: bob walks away from the robot at 2 m/s
  ASSERT_FALSE(rig.probe.world_truths.empty());
  const auto& bob = rig.probe.world_truths.back().humans.at(0);
  EXPECT_EQ(bob.id, "bob");
  EXPECT_GT(bob.pelvis_velocity[0], 1.0) << "walking out along +x";
}

TEST(TwinNode, LoadAndResetStartANewSession) {
  Rig rig("pick-and-place");
  rig.steps(50);
  const auto first_session = rig.probe.statuses.back().session_id;
  rig.probe.send(msg::ScenarioCommand::Load, "receive-and-place");
  rig.steps(5);
  EXPECT_EQ(rig.twin.state(), "loaded");
  EXPECT_EQ(rig.probe.statuses.back().scenario, "receive-and-place");
  EXPECT_NE(rig.probe.statuses.back().session_id, first_session);
  EXPECT_EQ(rig.probe.clocks.back().stamp_ns, 0);  // loaded, not started
  rig.probe.send(msg::ScenarioCommand::Start);
  rig.steps(100);
  EXPECT_EQ(rig.probe.clocks.back().stamp_ns, 100'000'000);
  rig.probe.send(msg::ScenarioCommand::Reset);
  rig.steps(1);
  EXPECT_EQ(rig.twin.state(), "loaded");
  EXPECT_EQ(rig.twin.simulation().steps(), 0);
}

TEST(TwinNode, FinishesAtTheDurationLimitOrOnStop) {
  Rig rig("pick-and-place");
  rig.probe.send(msg::ScenarioCommand::Stop);
  rig.steps(2);
  EXPECT_TRUE(rig.twin.finished());
  rig.probe.send(msg::ScenarioCommand::Start);
  rig.steps(1);
  EXPECT_NE(rig.probe.statuses.back().last_command_result.find("finished"), std::string::npos);
}

TEST(TwinNode, MirrorRoleIsRefusedForNow) {
  auto bus = transport::make_bus();
  transport::InprocTransport t(bus, "twin");
  TwinNodeOptions options;
  options.role = TwinRole::Mirror;
  EXPECT_THROW(TwinNode(t, config::Config::load_default(), starter("pick-and-place"), options),
               std::invalid_argument);
}

// A deterministic stand-in controller: once the arm has moved, it commands a small
// oscillation around the posture it reads, and closes the gripper at step 500.
class FakeController final : public Node {
 public:
  explicit FakeController(transport::Transport& t) {
    commands_ = t.writer<msg::JointCommand>();
    gripper_ = t.writer<msg::GripperCommand>();
    reader_ = t.reader<msg::JointState>([this](const msg::JointState& s) { last_ = s; });
  }
  std::string_view name() const override { return "controller"; }
  void on_clock(const msg::Clock& clock) override {
    if (clock.step < 200) return;  // let the script run first
    msg::JointCommand c;
    c.stamp_ns = clock.stamp_ns;
    for (std::size_t i = 0; i < c.position.size(); ++i)
      c.position[i] = last_.position[i] + 0.02 * std::sin(static_cast<double>(clock.step) * 0.01 + static_cast<double>(i));
    c.source = "controller";
    commands_.publish(c);
    if (clock.step == 500) gripper_.publish({clock.stamp_ns, msg::GripperAction::Close, "controller"});
  }

 private:
  transport::Writer<msg::JointCommand> commands_;
  transport::Writer<msg::GripperCommand> gripper_;
  transport::Reader<msg::JointState> reader_;
  msg::JointState last_;
};

class Recorder final : public Node {
 public:
  explicit Recorder(transport::Transport& t) {
    reader_ = t.reader<msg::JointState>([this](const msg::JointState& s) { log.push_back(s); });
  }
  std::string_view name() const override { return "recorder"; }
  void on_clock(const msg::Clock&) override {}
  std::vector<msg::JointState> log;

 private:
  transport::Reader<msg::JointState> reader_;
};

std::vector<msg::JointState> lockstep_run(std::int64_t seed, int steps) {
  InprocSystem system;
  auto& twin_transport = system.make_transport("twin");
  TwinNodeOptions options;
  options.mode = msg::ClockMode::LockStep;
  options.seed = seed;
  TwinNode twin(twin_transport, config::Config::load_default(), starter("pick-and-give"), options);
  FakeController controller(system.make_transport("controller"));
  Recorder recorder(system.make_transport("recorder"));
  system.set_clock(twin, twin_transport);
  system.add_node(controller, system.transport("controller"));
  system.add_node(recorder, system.transport("recorder"));
  system.run(steps);
  system.shutdown();
  return recorder.log;
}

TEST(TwinNode, LockstepRunsOfTheSameScenarioAndSeedAreIdentical) {
  const std::int64_t seed = 7;
  std::cout << "seed " << seed << "\n";
  const auto a = lockstep_run(seed, 1500);
  const auto b = lockstep_run(seed, 1500);
  ASSERT_EQ(a.size(), 1500u);
  ASSERT_EQ(a.size(), b.size());
  double travel = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].stamp_ns, b[k].stamp_ns) << "sample " << k;
    for (std::size_t j = 0; j < msg::kArmJoints; ++j) {
      ASSERT_EQ(a[k].position[j], b[k].position[j]) << "sample " << k << " joint " << j;
      ASSERT_EQ(a[k].velocity[j], b[k].velocity[j]) << "sample " << k << " joint " << j;
      ASSERT_EQ(a[k].effort[j], b[k].effort[j]) << "sample " << k << " joint " << j;
    }
    ASSERT_EQ(a[k].gripper_opening, b[k].gripper_opening) << "sample " << k;
    travel = std::max(travel, std::abs(a[k].position[0] - a[0].position[0]));
  }
  EXPECT_GT(travel, 0.05);  // the log is not trivially constant
  EXPECT_LT(a.back().gripper_opening, 0.09);  // the controller's close arrived
}

}  // namespace
}  // namespace heed::twin

// The controller node end to end over the in-process transport, with test doubles
// for the rest of the cell: a clock owner that plays a perfectly tracking arm and a
// gripper, publishes scripted SpatialFacts, and a planner double that answers every
// request with a rest-to-rest quintic trajectory. The real twin, perception and
// planner are exercised by the scenario tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "heed/controller/attention_system.hpp"
#include "heed/controller/controller_node.hpp"
#include "heed/core/config.hpp"
#include "heed/core/inproc_system.hpp"
#include "heed/core/kinematics.hpp"

#include "cell_doubles.hpp"

using namespace heed;

namespace {

using test::FakeCell;
using test::PlannerDouble;

struct EventLog final : Node {
  explicit EventLog(transport::Transport& t) {
    reader = t.reader<msg::Event>([this](const msg::Event& e) { events.push_back(e.kind + ":" + e.detail); });
    states = t.reader<msg::AttentionState>([this](const msg::AttentionState& s) {
      if (seen.empty() || seen.back() != s.state) seen.push_back(s.state);
      ++attention_ticks;
      max_alpha_s = std::max(max_alpha_s, s.alpha_s);
    });
  }
  std::string_view name() const override { return "log"; }
  void on_clock(const msg::Clock&) override {}
  bool has(const std::string& prefix) const {
    return std::any_of(events.begin(), events.end(), [&](const std::string& e) { return e.rfind(prefix, 0) == 0; });
  }
  transport::Reader<msg::Event> reader;
  transport::Reader<msg::AttentionState> states;
  std::vector<std::string> events;
  std::vector<msg::ExecutiveState> seen;
  int attention_ticks = 0;
  double max_alpha_s = 0;
};

// The controller with the cell's doubles and an event log, wired on one in-process
// system (the cell owns the clock).
struct Rig {
  config::Config config = config::Config::load_default();
  InprocSystem system;
  FakeCell cell{system.make_transport("cell")};
  controller::ControllerNode controller{system.make_transport("controller"), config};
  PlannerDouble planner{system.make_transport("planner")};
  EventLog log{system.make_transport("log")};
  Rig() {
    system.set_clock(cell, system.transport("cell"));
    system.add_node(controller, system.transport("controller"));
    system.add_node(planner, system.transport("planner"));
    system.add_node(log, system.transport("log"));
  }
  struct Parts {
    InprocSystem& system;
    FakeCell& cell;
    controller::ControllerNode& controller;
    PlannerDouble& planner;
    EventLog& log;
  };
  Parts parts() { return {system, cell, controller, planner, log}; }
};

}  // namespace

TEST(ControllerNode, PicksTheObjectThenPlacesItInTheBasket) {
  Rig rig;
  auto [system, cell, controller, planner, log] = rig.parts();

  // The paper's PICK slows the arm as it nears the object (α_pk = p_pk / p_max):
  // the whole pick and place takes about a minute of simulated time.
  for (int i = 0; i < 150000 && !cell.object_in_basket; ++i) system.step();
  for (int i = 0; i < 5000; ++i) system.step();  // the retreat after the release

  std::string all;
  for (const auto& e : log.events) all += e + "\n";
  EXPECT_TRUE(cell.object_in_basket) << all;
  EXPECT_TRUE(log.has("task_start:pick")) << all;
  EXPECT_TRUE(log.has("grasp:box1")) << all;
  EXPECT_TRUE(log.has("task_done:pick box1")) << all;
  EXPECT_TRUE(log.has("task_start:place")) << all;
  EXPECT_TRUE(log.has("release")) << all;
  ASSERT_GE(cell.gripper_actions.size(), 3u);
  EXPECT_EQ(cell.gripper_actions[0], msg::GripperAction::Open);
  EXPECT_EQ(std::count(cell.gripper_actions.begin(), cell.gripper_actions.end(), msg::GripperAction::Close), 1);
  EXPECT_GE(planner.answered, 6) << "pre-grasp, grasp, lift, carry, above basket, down at least";
  // The executive went PICK → PLACE; AttentionState every 10 ms.
  ASSERT_GE(log.seen.size(), 2u);
  EXPECT_NE(std::find(log.seen.begin(), log.seen.end(), msg::ExecutiveState::Pick), log.seen.end());
  EXPECT_NE(std::find(log.seen.begin(), log.seen.end(), msg::ExecutiveState::Place), log.seen.end());
  EXPECT_GT(log.attention_ticks, 100);
  EXPECT_GT(log.max_alpha_s, 0.0) << "the executor moved";
  EXPECT_TRUE(controller.figures().failures.empty()) << controller.figures().failures.front();
  system.shutdown();
}

// A start that collides because a person touches the arm (a hand at the object PICK
// lifts) is waited out, plans retried 0.5 s apart (six refusals: 3 s); with nobody at
// the arm the usual three quick retries fail the task.
TEST(ControllerNode, WaitsOutAStartThatCollidesWithAPersonAtTheArm) {
  for (const bool person : {true, false}) {
    Rig rig;
    auto [system, cell, controller, planner, log] = rig.parts();
    // From the start: PICK's first plan is refused six times.
    const int before = planner.answered;
    cell.person_at_m = person ? 0.02 : 1.5;
    planner.refuse_starts = 6;
    for (int i = 0; i < 6000 && planner.answered < before + 7; ++i) system.step();
    std::string all;
    for (const auto& e : log.events) all += e + "\n";
    if (person) {
      EXPECT_FALSE(log.has("task_failed")) << all;
      EXPECT_GE(planner.answered, before + 7) << "planned again after the six refusals\n" << all;
    } else {
      EXPECT_TRUE(log.has("task_failed:pick box1: planning failed: start collides")) << all;
    }
    system.shutdown();
  }
}

// A live parameter edit (the dashboard's SetParameter, forwarded as ScenarioControl):
// the controller applies its own keys at the next step and says so; a bad or
// non-live one is refused with the reason and changes nothing; other modules' keys
// are left to them.
TEST(ControllerNode, AppliesLiveParameterEditsAndRefusesBadOnes) {
  Rig rig;
  auto [system, cell, controller, planner, log] = rig.parts();
  auto& control_transport = system.make_transport("dashboard");
  auto control = control_transport.writer<msg::ScenarioControl>();
  for (int i = 0; i < 2000; ++i) system.step();  // 2 s: PICK under way
  ASSERT_FALSE(controller.attention().fixed_rate());
  const auto before = controller.attention().state().state;
  const double beta = controller.attention().params().give.beta;
  std::int64_t id = 0;
  auto send = [&](const std::string& argument) {
    msg::ScenarioControl c;
    c.command = msg::ScenarioCommand::SetParameter;
    c.command_id = ++id;
    c.argument = argument;
    control.publish(c);
    for (int i = 0; i < 30; ++i) system.step();
  };
  send("attention.fixed_rate=true");
  EXPECT_TRUE(controller.attention().fixed_rate());
  EXPECT_TRUE(log.has("parameter:applied attention.fixed_rate=true"));
  EXPECT_EQ(controller.attention().state().state, before) << "the executive keeps its task";
  send("attention.give.beta=0.25");
  EXPECT_DOUBLE_EQ(controller.attention().params().give.beta, 0.25);
  send("attention.give.beta=7");  // outside [0, 1]
  EXPECT_TRUE(log.has("parameter:refused attention.give.beta=7: "));
  EXPECT_DOUBLE_EQ(controller.attention().params().give.beta, 0.25);
  send("attention.period_max=50");  // not live
  EXPECT_TRUE(log.has("parameter:refused attention.period_max=50: attention.period_max cannot be changed while running"));
  send("twin.gravity=-5");  // the twin's
  EXPECT_FALSE(log.has("parameter:refused twin.gravity"));
  EXPECT_NE(beta, 0.25);
  // The run goes on: every attention tick is now a sensing of every behaviour.
  const int ticks = log.attention_ticks;
  for (int i = 0; i < 500; ++i) system.step();
  EXPECT_GT(log.attention_ticks, ticks + 40);
  for (int b = 0; b < msg::kBehaviourCount; ++b)
    EXPECT_TRUE(controller.attention().state().behaviours[static_cast<std::size_t>(b)].activated) << "behaviour " << b;
  system.shutdown();
}

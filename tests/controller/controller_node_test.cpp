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

}  // namespace

TEST(ControllerNode, PicksTheObjectThenPlacesItInTheBasket) {
  const auto config = config::Config::load_default();
  InprocSystem system;
  FakeCell cell(system.make_transport("cell"));
  controller::ControllerNode controller(system.make_transport("controller"), config);
  PlannerDouble planner(system.make_transport("planner"));
  EventLog log(system.make_transport("log"));
  system.set_clock(cell, system.transport("cell"));
  system.add_node(controller, system.transport("controller"));
  system.add_node(planner, system.transport("planner"));
  system.add_node(log, system.transport("log"));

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

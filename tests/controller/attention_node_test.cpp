// AttentionNode over the in-process transport: Clock-paced ticks, facts in,
// AttentionState out.
#include <gtest/gtest.h>

#include <vector>

#include "heed/controller/attention_node.hpp"
#include "heed/core/inproc_transport.hpp"
#include "pick_and_give_script.hpp"
#include "scene.hpp"

using namespace heed;

namespace {

msg::Clock clock_at(std::int64_t step, bool paused = false) {
  msg::Clock c;
  c.step = step;
  c.stamp_ns = step * 1'000'000;  // 1 ms physics steps
  c.paused = paused;
  return c;
}

}  // namespace

TEST(AttentionNode, TicksEveryAttentionPeriodOfClockTimeAndPublishesTheState) {
  auto bus = transport::make_bus();
  transport::InprocTransport node_side(bus, "controller"), world(bus, "world");
  controller::AttentionNode node(node_side, test::project_config());
  EXPECT_EQ(node.name(), "attention");
  std::vector<msg::AttentionState> received;
  auto reader = world.reader<msg::AttentionState>([&](const msg::AttentionState& s) { received.push_back(s); });
  auto facts = world.writer<msg::SpatialFacts>();

  for (std::int64_t step = 0; step < 100; ++step) {
    if (step % 33 == 0) facts.publish(test::pick_and_give_facts(static_cast<int>(step / 10)));
    node_side.poll();
    node.on_clock(clock_at(step));
    EXPECT_EQ(node.ticked(), step % 10 == 0) << "step " << step;
    world.poll();
  }
  ASSERT_EQ(received.size(), 10u);
  for (std::size_t i = 0; i < received.size(); ++i) {
    EXPECT_EQ(received[i].tick, static_cast<std::int64_t>(i) + 1);
    EXPECT_EQ(received[i].stamp_ns, static_cast<std::int64_t>(i) * 10'000'000);
  }
  EXPECT_EQ(received.back().state, msg::ExecutiveState::Pick) << "the facts reached the system";
}

TEST(AttentionNode, PausedClockDoesNotTick) {
  auto bus = transport::make_bus();
  transport::InprocTransport side(bus, "controller");
  controller::AttentionNode node(side, test::project_config());
  for (std::int64_t step = 0; step < 50; ++step) node.on_clock(clock_at(step, true));
  EXPECT_EQ(node.ticks(), 0);
}

TEST(AttentionNode, TimeJumpSkipsTicksInsteadOfBursting) {
  auto bus = transport::make_bus();
  transport::InprocTransport side(bus, "controller");
  controller::AttentionNode node(side, test::project_config());
  node.on_clock(clock_at(0));
  node.on_clock(clock_at(1000));  // one second later
  node.on_clock(clock_at(1001));
  EXPECT_EQ(node.ticks(), 2);
  node.on_clock(clock_at(1010));
  EXPECT_EQ(node.ticks(), 3);
}

TEST(AttentionNode, EmptySceneBeforeAnyFacts) {
  auto bus = transport::make_bus();
  transport::InprocTransport side(bus, "controller");
  controller::AttentionNode node(side, test::project_config());
  node.on_clock(clock_at(0));
  const auto& s = node.system().state();
  EXPECT_EQ(s.state, msg::ExecutiveState::Idle);
  EXPECT_TRUE(s.behaviours[static_cast<std::size_t>(msg::BehaviourId::Search)].activated);
}

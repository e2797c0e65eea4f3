// The lock-step protocol of node.hpp over the in-process transport: InprocSystem's
// step order, the barrier's counts, wait_for_totals, and NodeRunner's lifecycle.
// (The same protocol across two processes over DDS is in dds_transport_test.cpp.)
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "heed/core/inproc_system.hpp"
#include "heed/core/lockstep.hpp"
#include "heed/core/node_runner.hpp"

using namespace heed;
using namespace std::chrono_literals;
using transport::Topic;

namespace {

// The clock owner: its state is the last command it applied plus the step.
class FakeTwin final : public ClockSource {
 public:
  explicit FakeTwin(transport::Transport& t, std::int64_t last_step = 1000)
      : clock_(t.writer<msg::Clock>()), state_(t.writer<msg::JointState>()),
        commands_(t.reader<msg::JointCommand>([this](const msg::JointCommand& c) { applied_ = c.stamp_ns; })),
        last_step_(last_step) {}
  std::string_view name() const override { return "twin"; }
  msg::Clock advance(const std::vector<std::int64_t>& totals) override {
    ++step_;
    msg::JointState s;
    s.stamp_ns = step_;
    s.position[0] = static_cast<double>(applied_);  // the command it applied
    state_.publish(s);
    msg::Clock c;
    c.step = step_;
    c.stamp_ns = step_ * 1000000;
    c.mode = msg::ClockMode::LockStep;
    c.topic_totals = totals;
    clock_.publish(c);
    return c;
  }
  bool finished() const override { return step_ >= last_step_; }
  std::int64_t applied() const { return applied_; }

 private:
  transport::Writer<msg::Clock> clock_;
  transport::Writer<msg::JointState> state_;
  transport::Reader<msg::JointCommand> commands_;
  std::int64_t step_ = 0;
  std::int64_t applied_ = -1;
  std::int64_t last_step_;
};

// Answers each JointState with a JointCommand stamped with the step.
class Commander final : public Node {
 public:
  explicit Commander(transport::Transport& t)
      : commands_(t.writer<msg::JointCommand>()),
        states_(t.reader<msg::JointState>([this](const msg::JointState& s) { seen_state = s.stamp_ns; })) {}
  std::string_view name() const override { return "commander"; }
  void on_clock(const msg::Clock& clock) override {
    states_at_clock.push_back(seen_state);
    msg::JointCommand c;
    c.stamp_ns = clock.step;
    commands_.publish(c);
  }
  void on_shutdown() override { ++shutdowns; }
  std::int64_t seen_state = -1;
  std::vector<std::int64_t> states_at_clock;
  int shutdowns = 0;

 private:
  transport::Writer<msg::JointCommand> commands_;
  transport::Reader<msg::JointState> states_;
};

// Watches the commander's output: at step k it must see the command of step k-1.
class Observer final : public Node {
 public:
  explicit Observer(transport::Transport& t)
      : commands_(t.reader<msg::JointCommand>([this](const msg::JointCommand& c) { seen_command = c.stamp_ns; })) {}
  std::string_view name() const override { return "observer"; }
  void on_clock(const msg::Clock&) override { commands_at_clock.push_back(seen_command); }
  std::int64_t seen_command = 0;
  std::vector<std::int64_t> commands_at_clock;

 private:
  transport::Reader<msg::JointCommand> commands_;
};

void expect_lockstep_views(bool observer_first) {
  InprocSystem system;
  auto& twin_t = system.make_transport("twin");
  auto& commander_t = system.make_transport("commander");
  auto& observer_t = system.make_transport("observer");
  FakeTwin twin(twin_t, 50);
  Commander commander(commander_t);
  Observer observer(observer_t);
  system.set_clock(twin, twin_t);
  if (observer_first) system.add_node(observer, observer_t);
  system.add_node(commander, commander_t);
  if (!observer_first) system.add_node(observer, observer_t);
  EXPECT_EQ(system.run(1000), 50);
  ASSERT_EQ(commander.states_at_clock.size(), 50u);
  ASSERT_EQ(observer.commands_at_clock.size(), 50u);
  for (std::int64_t k = 1; k <= 50; ++k) {
    const auto i = static_cast<std::size_t>(k - 1);
    EXPECT_EQ(commander.states_at_clock[i], k) << "a node sees the twin's state of the same step";
    EXPECT_EQ(observer.commands_at_clock[i], k - 1) << "and the other nodes' output of the step before";
  }
  system.shutdown();
  system.shutdown();
  EXPECT_EQ(commander.shutdowns, 1);
  const auto totals = system.totals();
  EXPECT_EQ(totals[static_cast<std::size_t>(Topic::Clock)], 50);
  EXPECT_EQ(totals[static_cast<std::size_t>(Topic::JointCommand)], 50);
}

}  // namespace

TEST(InprocSystem, EachNodeSeesTheTwinsStepAndTheOthersPreviousStep) { expect_lockstep_views(false); }

TEST(InprocSystem, TheViewDoesNotDependOnTheOrderOfTheNodes) { expect_lockstep_views(true); }

TEST(InprocSystem, TheTwinAppliesTheCommandOfThePreviousStep) {
  InprocSystem system;
  auto& twin_t = system.make_transport("twin");
  auto& commander_t = system.make_transport("commander");
  FakeTwin twin(twin_t, 10);
  Commander commander(commander_t);
  system.set_clock(twin, twin_t);
  system.add_node(commander, commander_t);
  system.step();
  EXPECT_EQ(twin.applied(), -1);
  system.step();
  EXPECT_EQ(twin.applied(), 1);
  system.step();
  EXPECT_EQ(twin.applied(), 2);
  EXPECT_EQ(&system.transport("twin"), &twin_t);
  EXPECT_THROW(system.transport("nobody"), std::out_of_range);
}

TEST(Lockstep, WaitForTotalsTimesOutWhileAnAnnouncedSampleIsMissing) {
  auto bus = transport::make_bus();
  transport::InprocTransport twin(bus, "twin"), node(bus, "node");
  int states = 0;
  auto reader = node.reader<msg::JointState>([&](const msg::JointState&) { ++states; });
  auto writer = twin.writer<msg::JointState>();
  writer.publish(msg::JointState{});
  writer.publish(msg::JointState{});
  msg::Clock clock;
  clock.topic_totals.assign(transport::kTopicCount, 0);
  clock.topic_totals[static_cast<std::size_t>(Topic::JointState)] = 3;  // one not written yet
  clock.topic_totals[static_cast<std::size_t>(Topic::Event)] = 9;       // a topic it does not read
  EXPECT_FALSE(lockstep::wait_for_totals(node, clock, 30ms));
  EXPECT_EQ(states, 2);
  writer.publish(msg::JointState{});
  EXPECT_TRUE(lockstep::wait_for_totals(node, clock, 1s));
  EXPECT_EQ(states, 3);
  msg::Clock real_time;  // no totals: nothing to wait for
  EXPECT_TRUE(lockstep::wait_for_totals(node, real_time, 0ms));
}

TEST(Lockstep, OwnSamplesAreNotAwaited) {
  auto bus = transport::make_bus();
  transport::InprocTransport node(bus, "node");
  auto reader = node.reader<msg::Event>([](const msg::Event&) {});
  auto writer = node.writer<msg::Event>();
  writer.publish(msg::Event{});
  msg::Clock clock;
  clock.topic_totals.assign(transport::kTopicCount, 0);
  clock.topic_totals[static_cast<std::size_t>(Topic::Event)] = 1;  // its own
  EXPECT_TRUE(lockstep::wait_for_totals(node, clock, 0ms));
}

TEST(Lockstep, BarrierWaitsForEveryAckAndEveryAnnouncedSample) {
  auto bus = transport::make_bus();
  transport::InprocTransport owner(bus, "twin"), node(bus, "node");
  lockstep::LockstepBarrier barrier(owner, {"node"});
  std::vector<std::int64_t> commands;
  auto reader = owner.reader<msg::JointCommand>([&](const msg::JointCommand& c) { commands.push_back(c.stamp_ns); });
  auto acks = node.writer<msg::StepAck>();
  auto out = node.writer<msg::JointCommand>();
  EXPECT_FALSE(barrier.wait_for_step(1, 10ms));
  EXPECT_EQ(barrier.missing(), std::vector<std::string>{"node"});
  out.publish(msg::JointCommand{});
  acks.publish(lockstep::make_ack(node, 1));
  EXPECT_TRUE(barrier.wait_for_step(1, 1s));
  EXPECT_TRUE(barrier.missing().empty());
  const auto totals = barrier.totals();
  EXPECT_EQ(totals[static_cast<std::size_t>(Topic::JointCommand)], 1);
  EXPECT_EQ(totals[static_cast<std::size_t>(Topic::StepAck)], 0) << "an ack does not count itself";
}

TEST(NodeRunner, LockStepNodeAcknowledgesEachClockOnceAfterItsSamples) {
  auto bus = transport::make_bus();
  transport::InprocTransport owner(bus, "twin"), node_t(bus, "commander");
  lockstep::LockstepBarrier barrier(owner, {"commander"});
  auto clock = owner.writer<msg::Clock>();
  auto state = owner.writer<msg::JointState>();
  Commander node(node_t);
  NodeRunnerOptions o;
  o.lockstep = true;
  o.step_timeout = 1s;
  NodeRunner runner(node_t, node, o);
  for (std::int64_t k = 1; k <= 20; ++k) {
    msg::JointState s;
    s.stamp_ns = k;
    state.publish(s);
    msg::Clock c;
    c.step = k;
    c.topic_totals = barrier.totals();
    clock.publish(c);
    if (k == 5) clock.publish(c);  // a repeated Clock is ignored
    ASSERT_TRUE(runner.spin_once(100ms));
    ASSERT_TRUE(barrier.wait_for_step(k, 1s)) << k;
  }
  EXPECT_EQ(runner.last_step(), 20);
  ASSERT_EQ(node.states_at_clock.size(), 20u);
  for (std::int64_t k = 1; k <= 20; ++k) EXPECT_EQ(node.states_at_clock[static_cast<std::size_t>(k - 1)], k);
}

TEST(NodeRunner, RunPublishesHeartbeatsAndShutsTheNodeDownWhenStopped) {
  auto bus = transport::make_bus();
  transport::InprocTransport watcher(bus, "watcher"), node_t(bus, "commander");
  Commander node(node_t);
  NodeRunnerOptions o;
  o.heartbeat_hz = 50;
  o.handle_signals = false;
  NodeRunner runner(node_t, node, o);
  std::atomic<int> result{-1};
  std::thread thread([&] { result = runner.run(); });
  std::this_thread::sleep_for(200ms);
  runner.request_stop();
  thread.join();
  EXPECT_EQ(result, 0);
  EXPECT_EQ(node.shutdowns, 1);
  std::vector<std::string> states;
  auto reader = watcher.reader<msg::Heartbeat>([&](const msg::Heartbeat& h) {
    EXPECT_EQ(h.node, "commander");
    EXPECT_GT(h.pid, 0);
    states.push_back(h.state);
  });
  watcher.poll();  // TRANSIENT_LOCAL keeps the last one: "stopping"
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back(), "stopping");
  EXPECT_GT(node_t.published_count(Topic::Heartbeat), 5) << "about 50 Hz for 0.2 s";
}

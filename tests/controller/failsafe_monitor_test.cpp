// The fail-safe monitor over the in-process transport with scripted statuses and a
// scripted monotonic clock: silence of perception (deadline, process death), of the
// twin (deadline, reported without a Clock), of the planner (liveliness, "stopping",
// hung), the Events it publishes, the resume, and that it stays passive in lock
// step, while paused and when disabled. No wall-clock waits: deterministic.
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <vector>

#include "heed/controller/failsafe_monitor.hpp"
#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"

using namespace heed;
using controller::FailsafeMonitor;
using controller::FailsafeParameters;
using controller::Watched;
using transport::ReaderStatus;
using transport::StatusKind;
using transport::Topic;

namespace {

msg::Clock clock_at(double t, msg::ClockMode mode = msg::ClockMode::RealTime, bool paused = false) {
  msg::Clock c;
  c.stamp_ns = static_cast<std::int64_t>(t * 1e9);
  c.step = static_cast<std::int64_t>(t * 1e3);
  c.mode = mode;
  c.paused = paused;
  return c;
}

// A node process stand-in: its own transport publishing heartbeats.
struct FakeNode {
  std::unique_ptr<transport::InprocTransport> transport;
  transport::Writer<msg::Heartbeat> beats;
  std::string name;
  std::int32_t pid;
  FakeNode(const std::shared_ptr<transport::Bus>& bus, std::string n, std::int32_t p)
      : transport(std::make_unique<transport::InprocTransport>(bus, n)), name(std::move(n)), pid(p) {
    beats = transport->writer<msg::Heartbeat>();
  }
  void beat(const std::string& state = "running") {
    msg::Heartbeat h;
    h.node = name;
    h.pid = pid;
    h.state = state;
    beats.publish(h);
  }
};

class FailsafeMonitorTest : public ::testing::Test {
 protected:
  std::shared_ptr<transport::Bus> bus = transport::make_bus();
  transport::InprocTransport controller{bus, "controller"};
  transport::InprocTransport web{bus, "web"};
  std::vector<msg::Event> events;
  transport::Reader<msg::Event> event_reader =
      web.reader<msg::Event>([this](const msg::Event& e) { events.push_back(e); });
  double now = 100.0;
  FailsafeParameters params;
  std::unique_ptr<FailsafeMonitor> monitor;

  void make(FailsafeParameters p = {}) {
    params = p;
    monitor = std::make_unique<FailsafeMonitor>(controller, params, [this] { return now; });
  }
  // Delivers everything pending to the monitor, then steps it at simulated time t.
  controller::FailsafeStep step(double t, msg::ClockMode mode = msg::ClockMode::RealTime, bool paused = false) {
    controller.poll();
    auto out = monitor->step(clock_at(t, mode, paused));
    web.poll();
    return out;
  }
  std::vector<std::string> kinds() {
    web.poll();
    std::vector<std::string> k;
    for (const auto& e : events) k.push_back(e.kind);
    return k;
  }
  static ReaderStatus status(StatusKind kind, Topic topic, int alive = 1) { return ReaderStatus{kind, topic, alive, 1}; }
};

TEST_F(FailsafeMonitorTest, PerceptionDeadlineMissedStopsTheArmUntilFactsReturn) {
  make();
  auto perception = std::make_unique<transport::InprocTransport>(bus, "perception");
  auto facts = perception->writer<msg::SpatialFacts>();
  facts.publish({});
  EXPECT_FALSE(step(1.0).stop);

  monitor->on_status(Watched::Perception, status(StatusKind::DeadlineMissed, Topic::SpatialFacts));
  EXPECT_TRUE(monitor->silent(Watched::Perception));
  const auto stopped = step(1.001);
  EXPECT_TRUE(stopped.stop);
  EXPECT_FALSE(stopped.resumed);
  EXPECT_NE(monitor->reason().find("perception silent (no SpatialFacts"), std::string::npos) << monitor->reason();
  ASSERT_EQ(kinds(), (std::vector<std::string>{"failsafe"}));
  EXPECT_EQ(events[0].level, msg::EventLevel::Warning);
  EXPECT_EQ(events[0].source, "controller");
  EXPECT_EQ(events[0].stamp_ns, 1'000'000'000);  // stamped with the last Clock's time

  EXPECT_TRUE(step(1.5).stop);  // still silent: no new event
  EXPECT_EQ(kinds().size(), 1u);

  facts.publish({});  // the stream is back
  const auto resumed = step(2.0);
  EXPECT_FALSE(resumed.stop);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_NEAR(resumed.stopped_for_s, 1.0, 1e-9);  // from the stop (1.0 s) to the resume (2.0 s)
  EXPECT_FALSE(step(2.001).resumed);              // reported once
  EXPECT_EQ(kinds(), (std::vector<std::string>{"failsafe", "failsafe_cleared"}));
  EXPECT_EQ(monitor->stops(), 1);
  EXPECT_TRUE(monitor->reason().empty());
}

TEST_F(FailsafeMonitorTest, AllWritersLostCountsAsSilentButOneOfTwoDoesNot) {
  make();
  (void)step(0.5);
  monitor->on_status(Watched::Perception, status(StatusKind::LivelinessLost, Topic::SpatialFacts, 1));
  EXPECT_FALSE(step(0.6).stop);
  monitor->on_status(Watched::Perception, status(StatusKind::LivelinessLost, Topic::SpatialFacts, 0));
  EXPECT_TRUE(step(0.7).stop);
}

TEST_F(FailsafeMonitorTest, TwinSilenceIsReportedAtOnceWithoutAClock) {
  make();
  auto twin = std::make_unique<transport::InprocTransport>(bus, "twin");
  auto joints = twin->writer<msg::JointState>();
  joints.publish({});
  EXPECT_FALSE(step(3.0).stop);
  // The twin is the clock owner: when it is silent no Clock comes, so the event must
  // go out from the status callback itself.
  monitor->on_status(Watched::Twin, status(StatusKind::DeadlineMissed, Topic::JointState));
  EXPECT_EQ(kinds(), (std::vector<std::string>{"failsafe"}));
  EXPECT_NE(events[0].detail.find("twin silent (no JointState"), std::string::npos) << events[0].detail;
  EXPECT_TRUE(monitor->stopped());
  joints.publish({});
  controller.poll();
  EXPECT_FALSE(monitor->stopped());
  EXPECT_EQ(kinds(), (std::vector<std::string>{"failsafe", "failsafe_cleared"}));
  EXPECT_TRUE(step(3.5).resumed);
}

TEST_F(FailsafeMonitorTest, KilledPlannerIsFoundThroughLivelinessAndItsHeartbeat) {
  FailsafeParameters p;
  p.liveliness_grace_s = 0.25;
  make(p);
  auto planner = std::make_unique<FakeNode>(bus, "planner", 4242);
  FakeNode perception(bus, "perception", 4243);
  planner->beat();
  perception.beat();
  EXPECT_FALSE(step(1.0).stop);

  planner.reset();  // the process dies: the in-process bus reports its writers' liveliness lost
  now += 0.1;
  perception.beat();  // perception lives on
  EXPECT_FALSE(step(1.1).stop) << "not before the grace period";
  now += 0.3;         // 0.3 s after the loss was reported: the planner has not beaten since
  perception.beat();
  const auto stopped = step(1.3);
  EXPECT_TRUE(stopped.stop);
  EXPECT_TRUE(monitor->silent(Watched::Planner));
  EXPECT_FALSE(monitor->silent(Watched::Perception));
  EXPECT_NE(monitor->reason().find("planner silent (its process lost liveliness)"), std::string::npos)
      << monitor->reason();

  // The supervisor restarts it: a new pid. The arm resumes and the controller learns
  // that the new planner never saw its pending request.
  FakeNode restarted(bus, "planner", 5151);
  now += 1.0;
  restarted.beat();
  const auto back = step(2.3);
  EXPECT_FALSE(back.stop);
  EXPECT_TRUE(back.resumed);
  EXPECT_TRUE(back.planner_restarted);
  // Noticed while delivering before the Clock of 1.3: the stop counts from the last
  // Clock the controller had seen (1.1) to the one it resumes at (2.3).
  EXPECT_NEAR(back.stopped_for_s, 1.2, 1e-9);
  EXPECT_EQ(kinds(), (std::vector<std::string>{"failsafe", "failsafe_cleared"}));
}

TEST_F(FailsafeMonitorTest, KilledPlannerIsFoundAtOnceThroughItsPlanResultWriter) {
  make();
  auto planner = std::make_unique<FakeNode>(bus, "planner", 4242);
  std::optional<transport::Writer<msg::PlanResult>> results(planner->transport->writer<msg::PlanResult>());
  planner->beat();
  EXPECT_FALSE(step(1.0).stop);
  // The process dies with its writers: the PlanResult writer's liveliness names the
  // planner, so no grace period is waited out.
  results.reset();
  planner.reset();
  EXPECT_TRUE(step(1.001).stop);
  EXPECT_NE(monitor->reason().find("planner silent (its PlanResult writer lost liveliness)"), std::string::npos)
      << monitor->reason();
  // The restarted planner's first beat ends it.
  FakeNode restarted(bus, "planner", 5151);
  restarted.beat();
  const auto back = step(1.5);
  EXPECT_FALSE(back.stop);
  EXPECT_TRUE(back.resumed);
}

TEST(FailsafeParameters, TheInputDeadlineIsTheReactionTimeLessOnePhysicsStep) {
  auto c = config::Config::load_default();
  const auto p = FailsafeParameters::from_config(c);
  EXPECT_NEAR(p.input_deadline_s, c.number("safety.ssm.reaction_time_s") - c.number("clock.physics_step_s"), 1e-12);
  // A reaction time no longer than one SpatialFacts period could not be kept.
  ASSERT_TRUE(c.set("safety.ssm.reaction_time_s=0.03").ok());
  EXPECT_THROW((void)FailsafeParameters::from_config(c), config::ConfigError);
  ASSERT_TRUE(c.set("failsafe.enabled=false").ok());
  EXPECT_NO_THROW((void)FailsafeParameters::from_config(c));
}

TEST_F(FailsafeMonitorTest, AnotherProcessDyingDoesNotStopTheArmWhileTheWatchedOnesBeat) {
  make();
  FakeNode planner(bus, "planner", 1);
  FakeNode perception(bus, "perception", 2);
  auto web_node = std::make_unique<FakeNode>(bus, "web", 3);
  planner.beat();
  perception.beat();
  web_node->beat();
  (void)step(1.0);
  web_node.reset();
  for (int i = 1; i <= 10; ++i) {
    now += 0.1;
    planner.beat();
    perception.beat();
    EXPECT_FALSE(step(1.0 + 0.1 * i).stop) << "step " << i;
  }
  EXPECT_TRUE(kinds().empty());
}

TEST_F(FailsafeMonitorTest, StoppingHeartbeatAndHungProcessAreSilent) {
  FailsafeParameters p;
  p.heartbeat_timeout_s = 4.0;
  make(p);
  FakeNode planner(bus, "planner", 7);
  FakeNode perception(bus, "perception", 8);
  planner.beat();
  perception.beat();
  EXPECT_FALSE(step(1.0).stop);
  planner.beat("stopping");  // a clean exit
  EXPECT_TRUE(step(1.1).stop);
  EXPECT_NE(monitor->reason().find("planner silent (its process stopped)"), std::string::npos);
  planner.beat();  // the same process beats "running" again: not a restart
  const auto back = step(1.2);
  EXPECT_TRUE(back.resumed);
  EXPECT_FALSE(back.planner_restarted);

  // Perception hangs (no beat, no lost liveliness): silent once its beat is 4 s old.
  now += 3.9;
  planner.beat();
  EXPECT_FALSE(step(5.0).stop);
  now += 0.2;
  planner.beat();
  EXPECT_TRUE(step(5.2).stop);
  EXPECT_NE(monitor->reason().find("perception silent (no heartbeat for 4.10 s)"), std::string::npos)
      << monitor->reason();
}

TEST_F(FailsafeMonitorTest, PassiveInLockStepWhilePausedAndWhenDisabled) {
  make();
  FakeNode planner(bus, "planner", 9);
  planner.beat();
  (void)step(1.0, msg::ClockMode::LockStep);
  monitor->on_status(Watched::Perception, status(StatusKind::DeadlineMissed, Topic::SpatialFacts));
  now += 100;  // a lock-step node waiting at the barrier does not beat
  EXPECT_FALSE(step(1.001, msg::ClockMode::LockStep).stop);
  planner.beat();

  // Paused: perception publishes no facts, so its missed deadlines mean nothing.
  EXPECT_FALSE(step(1.002, msg::ClockMode::RealTime, true).stop || monitor->silent(Watched::Perception));
  monitor->on_status(Watched::Perception, status(StatusKind::DeadlineMissed, Topic::SpatialFacts));
  planner.beat();
  EXPECT_FALSE(step(1.002, msg::ClockMode::RealTime, true).stop);
  EXPECT_FALSE(step(1.003).stop);
  EXPECT_TRUE(kinds().empty());

  FailsafeParameters off;
  off.enabled = false;
  make(off);
  (void)step(2.0);
  monitor->on_status(Watched::Twin, status(StatusKind::DeadlineMissed, Topic::JointState));
  planner.beat("stopping");
  EXPECT_FALSE(step(2.1).stop);
  EXPECT_TRUE(kinds().empty());
}

}  // namespace

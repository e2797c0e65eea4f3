// The fail-safe monitor's "degraded" indication (failsafe_monitor.hpp, "Degraded"):
// JointState samples never seen (gaps in their stamps) and deadline misses, counted
// per one-second window of a scripted monotonic clock; the Events "degraded" and
// "degraded_cleared"; passive in lock step. Deterministic: no wall-clock waits.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "heed/controller/failsafe_monitor.hpp"
#include "heed/core/inproc_transport.hpp"

using namespace heed;
using controller::FailsafeMonitor;
using controller::FailsafeParameters;
using controller::Watched;

namespace {

msg::Clock clock_at(double t, msg::ClockMode mode = msg::ClockMode::RealTime) {
  msg::Clock c;
  c.stamp_ns = static_cast<std::int64_t>(t * 1e9);
  c.step = static_cast<std::int64_t>(t * 1e3);
  c.mode = mode;
  return c;
}

class FailsafeDegradedTest : public ::testing::Test {
 protected:
  std::shared_ptr<transport::Bus> bus = transport::make_bus();
  transport::InprocTransport controller{bus, "controller"};
  transport::InprocTransport web{bus, "web"};
  std::vector<msg::Event> events;
  transport::Reader<msg::Event> event_reader =
      web.reader<msg::Event>([this](const msg::Event& e) { events.push_back(e); });
  double now = 100.0;  // monotonic seconds
  double sim = 0.0;    // simulated seconds
  std::int64_t step_index = 0;
  std::unique_ptr<FailsafeMonitor> monitor =
      std::make_unique<FailsafeMonitor>(controller, FailsafeParameters{}, [this] { return now; });

  // One second of 1 ms physics steps; every `drop_every`-th JointState is not seen
  // (0: all seen). The monitor is stepped every 10 ms.
  void run_second(int drop_every, msg::ClockMode mode = msg::ClockMode::RealTime) {
    for (int i = 0; i < 1000; ++i) {
      ++step_index;
      sim += 0.001;
      now += 0.001;
      if (drop_every == 0 || step_index % drop_every != 0) monitor->on_joint_state(clock_at(sim).stamp_ns);
      if (i % 10 == 9) (void)monitor->step(clock_at(sim, mode));
    }
    web.poll();
  }
  std::vector<std::string> kinds() const {
    std::vector<std::string> k;
    for (const auto& e : events) k.push_back(e.kind);
    return k;
  }
};

}  // namespace

TEST_F(FailsafeDegradedTest, FivePercentUnseenIsDegradedAndThreeCleanSecondsClearIt) {
  (void)monitor->step(clock_at(0.0));  // real time from now on
  run_second(0);
  run_second(0);
  EXPECT_FALSE(monitor->degraded());
  EXPECT_TRUE(events.empty());
  run_second(20);  // 5 % of the samples never arrive
  run_second(20);
  ASSERT_TRUE(monitor->degraded());
  ASSERT_EQ(kinds(), std::vector<std::string>{"degraded"});
  EXPECT_EQ(events[0].level, msg::EventLevel::Warning);
  EXPECT_EQ(events[0].source, "controller");
  // The first window: 999 steps after the first sample seen, every 20th missing.
  EXPECT_NE(events[0].detail.find("JointState 4.9 % unseen (49 of 999) in 1.0 s"), std::string::npos) << events[0].detail;
  EXPECT_FALSE(monitor->stopped());  // degraded alone never stops the arm
  EXPECT_NEAR(static_cast<double>(monitor->joint_states_unseen()), 100.0, 2.0);
  run_second(0);
  run_second(0);
  EXPECT_TRUE(monitor->degraded());  // two clean windows are not enough
  run_second(0);
  run_second(0);
  EXPECT_FALSE(monitor->degraded());
  EXPECT_EQ(kinds(), (std::vector<std::string>{"degraded", "degraded_cleared"}));
  EXPECT_EQ(events[1].level, msg::EventLevel::Info);
}

TEST_F(FailsafeDegradedTest, OnePercentUnseenIsNotDegraded) {
  (void)monitor->step(clock_at(0.0));
  for (int s = 0; s < 4; ++s) run_second(100);
  EXPECT_FALSE(monitor->degraded());
  EXPECT_TRUE(events.empty());
  EXPECT_NEAR(static_cast<double>(monitor->joint_states_unseen()), 40.0, 2.0);
}

TEST_F(FailsafeDegradedTest, DeadlineMissesAreCountedPerStreamAndMakeTheWindowDegraded) {
  (void)monitor->step(clock_at(0.0));
  run_second(0);
  transport::ReaderStatus missed{transport::StatusKind::DeadlineMissed, transport::Topic::SpatialFacts, 1, 1};
  monitor->on_status(Watched::Perception, missed);
  monitor->on_status(Watched::Perception, missed);
  EXPECT_EQ(monitor->deadline_misses(Watched::Perception), 2);
  EXPECT_EQ(monitor->deadline_misses(Watched::Twin), 0);
  run_second(0);
  EXPECT_TRUE(monitor->degraded());
  ASSERT_FALSE(events.empty());
  bool said = false;
  for (const auto& e : events)
    if (e.kind == "degraded") said = e.detail.find("perception 2, twin 0") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST_F(FailsafeDegradedTest, LockStepCountsNothing) {
  (void)monitor->step(clock_at(0.0, msg::ClockMode::LockStep));
  for (int s = 0; s < 3; ++s) run_second(5, msg::ClockMode::LockStep);
  EXPECT_FALSE(monitor->degraded());
  EXPECT_EQ(monitor->joint_states_unseen(), 0);
  EXPECT_TRUE(events.empty());
}

TEST_F(FailsafeDegradedTest, ARestartedClockIsNotALoss) {
  (void)monitor->step(clock_at(0.0));
  run_second(0);
  sim = 0.0;  // the twin restarted: stamps start again from 0
  run_second(0);
  sim += 30.0;  // a reload that jumps ahead
  run_second(0);
  EXPECT_EQ(monitor->joint_states_unseen(), 0);
  EXPECT_FALSE(monitor->degraded());
}

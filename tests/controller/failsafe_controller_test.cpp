// The controller's fail-safe hook end to end over the in-process transport: the
// cell and planner doubles of cell_doubles.hpp, in real-time clock mode so that the
// monitor is active, with the planner double publishing heartbeats. While the arm moves, the planner's heartbeat says
// "stopping": the commanded joint velocity must fall to 0 within the α_s filter's
// longest stop (a controlled stop: bounded change per step), the trajectory must not
// advance while stopped, and the motion must resume when the planner beats again.
// Simulated time only: deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "heed/controller/controller_node.hpp"
#include "heed/core/config.hpp"
#include "heed/core/inproc_system.hpp"
#include "heed/core/kinematics.hpp"

#include "cell_doubles.hpp"

using namespace heed;

namespace {

using test::FakeCell;
using test::PlannerDouble;

double norm(const msg::ArmVector& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

struct CommandLog final : Node {
  explicit CommandLog(transport::Transport& t) {
    commands = t.reader<msg::JointCommand>([this](const msg::JointCommand& c) {
      speed = norm(c.velocity);
      velocity = c.velocity;
      ++count;
    });
    events = t.reader<msg::Event>([this](const msg::Event& e) { kinds.push_back(e.kind + ": " + e.detail); });
  }
  std::string_view name() const override { return "log"; }
  void on_clock(const msg::Clock&) override {}
  bool has(const std::string& prefix) const {
    return std::any_of(kinds.begin(), kinds.end(), [&](const std::string& k) { return k.rfind(prefix, 0) == 0; });
  }
  transport::Reader<msg::JointCommand> commands;
  transport::Reader<msg::Event> events;
  double speed = 0;
  msg::ArmVector velocity{};
  std::int64_t count = 0;
  std::vector<std::string> kinds;
};

}  // namespace

TEST(ControllerFailsafe, SilentPlannerStopsTheMovingArmWithinTheFilterBoundsAndResumes) {
  const auto config = config::Config::load_default();
  InprocSystem system;
  FakeCell cell(system.make_transport("cell"));
  cell.clock_mode = msg::ClockMode::RealTime;  // the fail-safe watches real-time runs only
  controller::ControllerNode controller(system.make_transport("controller"), config);
  PlannerDouble planner(system.make_transport("planner"));
  planner.heartbeats = true;
  CommandLog log(system.make_transport("log"));
  system.set_clock(cell, system.transport("cell"));
  system.add_node(controller, system.transport("controller"));
  system.add_node(planner, system.transport("planner"));
  system.add_node(log, system.transport("log"));

  // Until the arm is commanded to move briskly.
  int step = 0;
  for (; step < 60000 && log.speed < 0.2; ++step) system.step();
  ASSERT_GE(log.speed, 0.2) << "the arm never moved";

  // The α_s filter's longest stop from full speed: rate_max ramp plus the time to
  // turn the rate around (motion.alpha_rate_max = 4 /s, alpha_accel_max = 40 /s²).
  const double rate = config.number("motion.alpha_rate_max"), accel = config.number("motion.alpha_accel_max");
  const int bound_steps = static_cast<int>(std::ceil((1.0 / rate + rate / accel) / 0.001)) + 20;  // + one tick and delivery
  planner.state = "stopping";
  msg::ArmVector previous = log.velocity;
  double max_change = 0;
  int stopped_after = -1;
  for (int i = 0; i < bound_steps + 100; ++i) {
    system.step();
    for (int j = 0; j < 7; ++j)
      max_change = std::max(max_change, std::abs(log.velocity[static_cast<std::size_t>(j)] - previous[static_cast<std::size_t>(j)]));
    previous = log.velocity;
    if (stopped_after < 0 && log.speed == 0.0) stopped_after = i;
  }
  std::string all;
  for (const auto& k : log.kinds) all += k + "\n";
  ASSERT_GE(stopped_after, 0) << "the commanded velocity never reached 0\n" << all;
  EXPECT_LE(stopped_after, bound_steps) << all;
  EXPECT_GT(stopped_after, 50) << "a controlled stop takes time: not a jump to 0";
  EXPECT_LT(max_change, 0.05) << "rad/s per ms: the stop is smooth";
  EXPECT_TRUE(log.has("failsafe: planner silent (its process stopped)")) << all;

  // Held for a second of simulated time: nothing moves.
  double moved = 0;
  for (int i = 0; i < 1000; ++i) {
    system.step();
    moved = std::max(moved, log.speed);
  }
  EXPECT_EQ(moved, 0.0);

  planner.state = "running";
  double resumed_speed = 0;
  for (int i = 0; i < 2000 && resumed_speed < 0.05; ++i) {
    system.step();
    resumed_speed = std::max(resumed_speed, log.speed);
  }
  EXPECT_GE(resumed_speed, 0.05) << "the motion did not resume\n" << all;
  EXPECT_TRUE(log.has("failsafe_cleared: planner is back")) << all;
  EXPECT_TRUE(controller.figures().failures.empty()) << controller.figures().failures.front();
  system.shutdown();
}

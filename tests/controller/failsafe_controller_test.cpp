// The controller's fail-safe hook end to end over the in-process transport: the
// cell and planner doubles of controller_node_test.cpp (copied; that file is another
// helper's), in real-time clock mode so that the monitor is active, with the planner
// double publishing heartbeats. While the arm moves, the planner's heartbeat says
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

using namespace heed;

namespace {

// Arm + gripper + facts. The object sits where the test says; the gripper holds it
// 0.2 s after a Close while the tcp is within 5 cm of it, and lets go on Open.
class FakeCell final : public ClockSource {
 public:
  FakeCell(transport::Transport& t) : transport_(t), model_(model::RobotModel::load_default()), kin_(model_) {
    clock_ = t.writer<msg::Clock>();
    joints_ = t.writer<msg::JointState>();
    facts_ = t.writer<msg::SpatialFacts>();
    commands_ = t.reader<msg::JointCommand>([this](const msg::JointCommand& c) {
      if (c.mode == msg::JointCommandMode::Position) state_.position = c.position;
    });
    gripper_ = t.reader<msg::GripperCommand>([this](const msg::GripperCommand& g) {
      gripper_actions.push_back(g.action);
      closing_since_ = g.action == msg::GripperAction::Close ? now_ : -1.0;
      if (g.action == msg::GripperAction::Open && state_.gripper_holding) {
        state_.gripper_holding = false;
        state_.held_object.clear();
        object_in_basket = true;
      }
    });
    const auto rest = kin_.rest_posture();
    for (int i = 0; i < 7; ++i) state_.position[static_cast<std::size_t>(i)] = rest[i];
  }
  std::string_view name() const override { return "cell"; }
  bool finished() const override { return false; }

  msg::Clock advance(const std::vector<std::int64_t>& totals) override {
    ++step_;
    now_ = step_ * 0.001;
    model::JointVector q;
    for (int i = 0; i < 7; ++i) q[i] = state_.position[static_cast<std::size_t>(i)];
    const Eigen::Vector3d tcp = kin_.tcp_pose(q).translation();
    if (closing_since_ >= 0 && now_ - closing_since_ > 0.2 && !state_.gripper_holding) {
      if ((tcp - object_).norm() < 0.05) {
        state_.gripper_holding = true;
        state_.held_object = "box1";
      }
      closing_since_ = -1;
    }
    if (state_.gripper_holding) object_ = tcp - Eigen::Vector3d(0, 0, 0.02);
    state_.stamp_ns = step_ * 1'000'000;
    joints_.publish(state_);
    if (step_ % 33 == 0) {  // about 30 Hz, as perception
      msg::SpatialFacts f;
      f.stamp_ns = state_.stamp_ns;
      f.end_effector = {tcp.x(), tcp.y(), tcp.z()};
      f.gripper = state_.gripper_holding ? msg::GripperState::Holding : msg::GripperState::Open;
      f.held_object = state_.held_object;
      if (!object_in_basket) {
        msg::ObjectFacts o;
        o.id = "box1";
        o.visible = true;
        o.pose.position = {object_.x(), object_.y(), object_.z()};
        o.distance_to_gripper = (tcp - object_).norm();
        o.robot_reach_cost = 0.2;
        o.holder = state_.gripper_holding ? "robot" : "";
        f.objects.push_back(o);
      }
      msg::TargetFacts basket;
      basket.id = "basket";
      basket.pose.position = {0.0, 0.5, 0.1};
      basket.distance_to_gripper = (tcp - Eigen::Vector3d(0.0, 0.5, 0.1)).norm();
      basket.robot_reach_cost = 0.2;
      f.targets.push_back(basket);
      facts_.publish(f);
    }
    msg::Clock c;
    c.step = step_;
    c.stamp_ns = state_.stamp_ns;
    c.mode = msg::ClockMode::RealTime;  // the fail-safe watches real-time runs only
    c.topic_totals = totals;
    clock_.publish(c);
    return c;
  }

  bool holding() const { return state_.gripper_holding; }
  std::vector<msg::GripperAction> gripper_actions;
  bool object_in_basket = false;

 private:
  transport::Transport& transport_;
  model::RobotModel model_;
  model::ArmKinematics kin_;
  transport::Writer<msg::Clock> clock_;
  transport::Writer<msg::JointState> joints_;
  transport::Writer<msg::SpatialFacts> facts_;
  transport::Reader<msg::JointCommand> commands_;
  transport::Reader<msg::GripperCommand> gripper_;
  msg::JointState state_;
  std::int64_t step_ = 0;
  double now_ = 0;
  double closing_since_ = -1;
  Eigen::Vector3d object_{0.45, -0.2, 0.05};
};

// Answers each PlanRequest with a straight quintic joint motion to goals[0].
class PlannerDouble final : public Node {
 public:
  explicit PlannerDouble(transport::Transport& t) {
    results_ = t.writer<msg::PlanResult>();
    requests_ = t.reader<msg::PlanRequest>([this](const msg::PlanRequest& r) { queue_.push_back(r); });
    beats_ = t.writer<msg::Heartbeat>();
  }
  std::string_view name() const override { return "planner"; }
  void on_clock(const msg::Clock& clock) override {
    if (clock.step % 50 == 0) {  // as NodeRunner does, about every 0.05 s
      msg::Heartbeat h;
      h.node = "planner";
      h.pid = 1234;
      h.state = state;
      beats_.publish(h);
    }
    for (const auto& r : queue_) {
      ++answered;
      msg::PlanResult out;
      out.request_id = r.request_id;
      if (r.goals.empty()) {
        out.status = msg::PlanStatus::InvalidRequest;
        out.reason = "no goal";
        results_.publish(out);
        continue;
      }
      double span = 0;
      for (int j = 0; j < 7; ++j) span = std::max(span, std::abs(r.goals[0][j] - r.start[j]));
      const double T = std::max(0.3, span / 0.6 * 1.875);
      for (int i = 0; i <= static_cast<int>(std::ceil(T / 0.01)); ++i) {
        const double t = std::min(T, i * 0.01), s = t / T;
        const double p = 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s;
        const double v = (30 * s * s - 60 * s * s * s + 30 * s * s * s * s) / T;
        const double a = (60 * s - 180 * s * s + 120 * s * s * s) / (T * T);
        msg::TrajectoryPoint pt;
        pt.time = t;
        for (int j = 0; j < 7; ++j) {
          const double d = r.goals[0][j] - r.start[j];
          pt.position[j] = r.start[j] + d * p;
          pt.velocity[j] = d * v;
          pt.acceleration[j] = d * a;
        }
        out.trajectory.push_back(pt);
        if (t >= T) break;
      }
      out.duration_s = T;
      results_.publish(out);
    }
    queue_.clear();
  }
  int answered = 0;
  std::string state = "running";  // what its heartbeat says

 private:
  transport::Writer<msg::Heartbeat> beats_;
  transport::Writer<msg::PlanResult> results_;
  transport::Reader<msg::PlanRequest> requests_;
  std::vector<msg::PlanRequest> queue_;
};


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
  controller::ControllerNode controller(system.make_transport("controller"), config);
  PlannerDouble planner(system.make_transport("planner"));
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

// Test doubles of the controller's cell, shared by controller_node_test.cpp and
// failsafe_controller_test.cpp: a clock owner that plays a perfectly tracking arm and
// a gripper and publishes scripted SpatialFacts (FakeCell), and a planner that
// answers every request with a rest-to-rest quintic trajectory (a stand-in goal for
// PICK and PLACE requests without goals) and may beat like NodeRunner (PlannerDouble).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/node.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/transport.hpp"

namespace heed::test {

// Arm + gripper + facts. The object sits where the test says; the gripper holds it
// 0.2 s after a Close while the tcp is within 5 cm of it, and lets go on Open.
class FakeCell final : public ClockSource {
 public:
  msg::ClockMode clock_mode = msg::ClockMode::LockStep;  // what its Clock says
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
      if (person_at_m > 0) {  // a person beside the table, this far from the arm
        msg::HumanFacts h;
        h.id = "pat";
        h.tracked = true;
        h.pelvis = {1.0, -0.6, 0.2};
        h.distance_human_robot = person_at_m;
        h.distance_robot_pelvis = 1.0;
        h.hands[0].position = h.hands[1].position = {1.0, -0.6, 0.0};
        h.hands[0].distance_to_ee = h.hands[1].distance_to_ee = 1.0;
        h.hands[0].reach_cost = h.hands[1].reach_cost = 1.0;
        f.humans.push_back(h);
      }
      facts_.publish(f);
    }
    msg::Clock c;
    c.step = step_;
    c.stamp_ns = state_.stamp_ns;
    c.mode = clock_mode;
    c.topic_totals = totals;
    clock_.publish(c);
    return c;
  }

  bool holding() const { return state_.gripper_holding; }
  double person_at_m = -1;  // > 0: the facts have a person this far from the arm (c_dist)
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

// Answers each PlanRequest with a straight quintic joint motion to goals[0]. A PICK
// or PLACE without goals (the grasp and place planners' own) gets a stand-in goal from
// the latest facts: PICK's pre-grasp 12 cm above the grasp point of a top-down grasp
// (2 cm above the object's centre), PLACE's pre-place 25 cm above the target with the
// tcp's orientation kept.
class PlannerDouble final : public Node {
 public:
  explicit PlannerDouble(transport::Transport& t) : model_(model::RobotModel::load_default()), kin_(model_) {
    results_ = t.writer<msg::PlanResult>();
    requests_ = t.reader<msg::PlanRequest>([this](const msg::PlanRequest& r) { queue_.push_back(r); });
    facts_ = t.reader<msg::SpatialFacts>([this](const msg::SpatialFacts& f) { facts_seen_ = f; });
    beats_ = t.writer<msg::Heartbeat>();
  }
  std::string_view name() const override { return "planner"; }
  void on_clock(const msg::Clock& clock) override {
    if (heartbeats && clock.step % 50 == 0) {  // as NodeRunner does, about every 0.05 s
      msg::Heartbeat h;
      h.node = "planner";
      h.pid = 1234;
      h.state = state;
      beats_.publish(h);
    }
    for (auto r : queue_) {
      ++answered;
      msg::PlanResult out;
      out.request_id = r.request_id;
      if (r.goals.empty() && (r.task == msg::PlanTask::Pick || r.task == msg::PlanTask::Place))
        if (const auto goal = stand_in(r)) r.goals.push_back(*goal);
      if (r.goals.empty()) {
        out.status = msg::PlanStatus::InvalidRequest;
        out.reason = "no goal";
        results_.publish(out);
        continue;
      }
      if (refuse_starts > 0) {  // a person touches the arm: its start collides
        --refuse_starts;
        out.status = msg::PlanStatus::StartInCollision;
        out.reason = "start collides";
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
  int refuse_starts = 0;           // the next requests answered StartInCollision
  bool heartbeats = false;         // publish a Heartbeat about every 0.05 s
  std::string state = "running";  // what its heartbeat says

 private:
  std::optional<msg::ArmVector> stand_in(const msg::PlanRequest& r) const {
    const Eigen::Map<const model::JointVector> start(r.start.data());
    Eigen::Isometry3d pose = kin_.tcp_pose(start);
    if (r.task == msg::PlanTask::Pick) {
      const auto it = std::find_if(facts_seen_.objects.begin(), facts_seen_.objects.end(),
                                   [&](const msg::ObjectFacts& o) { return o.id == r.object; });
      if (it == facts_seen_.objects.end()) return std::nullopt;
      pose.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
      pose.translation() = Eigen::Vector3d(it->pose.position[0], it->pose.position[1], it->pose.position[2] + 0.02 + 0.12);
    } else {
      pose.translation() = Eigen::Vector3d(r.target.position[0], r.target.position[1], r.target.position[2] + 0.25);
    }
    model::IkOptions options;
    options.position_tolerance = 1e-3;
    options.orientation_tolerance = 1e-2;
    const auto ik = kin_.solve_pose(pose, start, options);
    if (!ik.converged) return std::nullopt;
    msg::ArmVector q{};
    for (int j = 0; j < 7; ++j) q[static_cast<std::size_t>(j)] = ik.q[j];
    return q;
  }

  model::RobotModel model_;
  model::ArmKinematics kin_;
  msg::SpatialFacts facts_seen_;
  transport::Writer<msg::Heartbeat> beats_;
  transport::Writer<msg::PlanResult> results_;
  transport::Reader<msg::PlanRequest> requests_;
  transport::Reader<msg::SpatialFacts> facts_;
  std::vector<msg::PlanRequest> queue_;
};

}  // namespace heed::test

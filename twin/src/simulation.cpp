// The simulated cell (see simulation.hpp).
#include "heed/twin/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "heed/core/config.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/robot_model.hpp"

namespace heed::twin {
namespace {

double distance(const msg::Vec3& a, const msg::Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
const char* hand_name(Hand hand) { return hand == Hand::Left ? "left" : "right"; }
msg::Quat yaw_quat(double yaw) { return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}; }

}  // namespace

std::string_view to_string(ArmSource source) {
  switch (source) {
    case ArmSource::Script: return "script";
    case ArmSource::Controller: return "controller";
    case ArmSource::Hold: return "hold";
  }
  return "?";
}

SimulationOptions SimulationOptions::from_config(const config::Config& c) {
  SimulationOptions o;
  o.physics.step_s = c.number("clock.physics_step_s");
  o.physics.gravity = c.number("twin.gravity");
  o.physics.motor_max_force = c.number("twin.motor.max_force");
  o.physics.motor_position_gain = c.number("twin.motor.position_gain");
  o.physics.motor_velocity_gain = c.number("twin.motor.velocity_gain");
  o.physics.gripper_close_speed = c.number("twin.gripper.close_speed");
  o.physics.gripper_max_opening = c.number("twin.gripper.max_opening_m");
  o.handover_distance = c.number("twin.handover.grasp_distance_m");
  o.command_timeout_s = c.number("twin.command_timeout_s");
  o.human_jitter.time_s = c.number("twin.human.timing_jitter_s");
  o.human_jitter.speed_fraction = c.number("twin.human.speed_jitter");
  return o;
}

Simulation::Simulation(const model::RobotModel& robot, Scenario scenario, const SimulationOptions& options)
    : scenario_(std::move(scenario)), options_(options) {
  const auto lower = robot.lower_limits(), upper = robot.upper_limits();
  auto check = [&](const msg::ArmVector& q, const std::string& key) {
    for (int i = 0; i < msg::kArmJoints; ++i) {
      const double v = q[static_cast<std::size_t>(i)];
      if (v < lower[i] || v > upper[i])
        throw std::invalid_argument(config::describe_error(
            scenario_.file.empty() ? scenario_.name : scenario_.file.string(), key + "[" + std::to_string(i) + "]",
            std::to_string(v),
            "expected a joint angle within " + robot.arm_joint(i).name + "'s limits [" + std::to_string(lower[i]) + ", " +
                std::to_string(upper[i]) + "]"));
    }
  };
  check(scenario_.robot.initial_posture, "robot.initial_posture");
  if (scenario_.robot.script)
    for (std::size_t p = 0; p < scenario_.robot.script->trajectory.size(); ++p)
      check(scenario_.robot.script->trajectory[p].q, "robot.script.trajectory[" + std::to_string(p) + "].q");

  physics_ = std::make_unique<PhysicsWorld>(robot, scenario_.scene, static_cast<int>(scenario_.humans.size()),
                                            options_.physics);
  for (const auto& link : robot.links()) link_names_.push_back(link.name);
  physics_->reset_arm(scenario_.robot.initial_posture, scenario_.robot.gripper_open);
  gripper_ = scenario_.robot.gripper_open ? msg::GripperAction::Open : msg::GripperAction::Close;
  hold_position_ = scenario_.robot.initial_posture;
  hand_holds_.resize(scenario_.scene.objects.size());
  humans_.reserve(scenario_.humans.size());
  for (const auto& h : scenario_.humans)
    humans_.emplace_back(jitter_timeline(h, static_cast<std::uint64_t>(scenario_.seed), options_.human_jitter),
                         scenario_.scene.floor_z);
  for (int h = 0; h < human_count(); ++h)
    physics_->set_human_body(h, humans_[static_cast<std::size_t>(h)].state().capsules, true);
  arm_source_ = scenario_.robot.script && !scenario_.robot.script->trajectory.empty() ? ArmSource::Script
                                                                                     : ArmSource::Hold;
  events_.reserve(16);
}

Simulation::~Simulation() = default;

std::int64_t Simulation::stamp_ns() const {
  return static_cast<std::int64_t>(std::llround(time() * 1e9));
}

void Simulation::command_arm(const msg::JointCommand& command) {
  last_command_ = command;
  last_command_time_ = time();
  controller_seen_ = true;
}

void Simulation::command_gripper(msg::GripperAction action) {
  controller_seen_ = true;
  if (action != gripper_) {
    gripper_ = action;
    gripper_changed_ = true;
  }
}

void Simulation::event(std::string kind, std::string detail) {
  events_.push_back({stamp_ns(), std::move(kind), std::move(detail)});
}

std::string Simulation::holder(int object) const {
  if (object == robot_object_ && !robot_shared_) return "robot";
  const auto& hold = hand_holds_.at(static_cast<std::size_t>(object));
  if (hold.human >= 0) return humans_[static_cast<std::size_t>(hold.human)].id() + "/" + hand_name(hold.hand);
  return "";
}

void Simulation::apply_arm_command() {
  const double t = time();
  const bool fresh = last_command_time_ >= 0 && t - last_command_time_ <= options_.command_timeout_s + 1e-9;
  ArmSource source = ArmSource::Hold;
  if (fresh && last_command_.mode == msg::JointCommandMode::Position) {
    source = ArmSource::Controller;
  } else if (!controller_seen_ && scenario_.robot.script && !scenario_.robot.script->trajectory.empty()) {
    source = ArmSource::Script;
  }
  switch (source) {
    case ArmSource::Controller:
      physics_->set_arm_target(last_command_.position, last_command_.velocity);
      holding_still_ = false;
      break;
    case ArmSource::Script: {
      const auto& traj = scenario_.robot.script->trajectory;
      msg::ArmVector q = traj.front().q, v{};
      if (t >= traj.back().t) {
        q = traj.back().q;
      } else if (t > traj.front().t) {
        const auto next = std::upper_bound(traj.begin(), traj.end(), t,
                                           [](double time, const ScriptPoint& p) { return time < p.t; });
        const auto& b = *next;
        const auto& a = *(next - 1);
        const double s = (t - a.t) / (b.t - a.t);
        // Smoothstep between points: starts and stops at rest, so the motors track it.
        const double w = s * s * (3 - 2 * s);
        const double dw = 6 * s * (1 - s) / (b.t - a.t);
        for (std::size_t i = 0; i < q.size(); ++i) {
          q[i] = a.q[i] + (b.q[i] - a.q[i]) * w;
          v[i] = (b.q[i] - a.q[i]) * dw;
        }
      }
      physics_->set_arm_target(q, v);
      holding_still_ = false;
      const auto& grip = scenario_.robot.script->gripper;
      while (next_gripper_script_ < grip.size() && grip[next_gripper_script_].t <= t + 1e-9) {
        if (grip[next_gripper_script_].action != gripper_) {
          gripper_ = grip[next_gripper_script_].action;
          gripper_changed_ = true;
        }
        ++next_gripper_script_;
      }
      break;
    }
    case ArmSource::Hold:
      if (!holding_still_) {
        hold_position_ = physics_->joint_positions();
        physics_->set_arm_target(hold_position_, msg::ArmVector{});
        holding_still_ = true;
      }
      break;
  }
  arm_source_ = source;
  if (gripper_changed_) physics_->set_gripper(gripper_);
}

void Simulation::put_in_hand(int object, int human, Hand hand, bool keep_relative) {
  auto& hold = hand_holds_[static_cast<std::size_t>(object)];
  if (hold.human >= 0) humans_[static_cast<std::size_t>(hold.human)].set_holding(hold.hand, "");
  const auto& motion = humans_[static_cast<std::size_t>(human)];
  const msg::Vec3 hand_point = motion.state().hand[static_cast<std::size_t>(hand)];
  const msg::Pose pose = physics_->object_pose(object);
  hold.human = human;
  hold.hand = hand;
  if (keep_relative) {
    hold.offset = {pose.position[0] - hand_point[0], pose.position[1] - hand_point[1], pose.position[2] - hand_point[2]};
    hold.orientation = pose.orientation;
  } else {
    // On the palm: the object sits just above the hand point, upright, facing as the human.
    hold.offset = {0, 0, physics_->object_spec(object).size[2] * 0.5 + 0.03};
    hold.orientation = yaw_quat(motion.state().yaw);
  }
  physics_->set_object_kinematic(object, true);
  humans_[static_cast<std::size_t>(human)].set_holding(hand, physics_->object_spec(object).id);
}

void Simulation::process_human_requests() {
  for (int h = 0; h < human_count(); ++h) {
    auto& motion = humans_[static_cast<std::size_t>(h)];
    for (const auto& request : motion.hold_requests()) {
      const int object = physics_->object_index(request.object);
      if (object < 0) continue;
      if (object == robot_object_) {
        event("human_hold", motion.id() + " cannot hold " + request.object + ": the robot holds it");
        continue;
      }
      put_in_hand(object, h, request.hand, false);
      event("human_hold", motion.id() + "/" + hand_name(request.hand) + " holds " + request.object);
    }
    for (const Hand hand : motion.release_requests()) {
      const std::string id = motion.holding(hand);
      if (id.empty()) continue;
      const int object = physics_->object_index(id);
      auto& hold = hand_holds_[static_cast<std::size_t>(object)];
      hold.human = -1;
      motion.set_holding(hand, "");
      if (object == robot_object_ && robot_shared_) {
        // The gripper has it: from now on the gripper alone holds it.
        physics_->set_object_kinematic(object, false);
        physics_->attach_to_gripper(object);
        robot_shared_ = false;
        event("handover", motion.id() + "/" + hand_name(hand) + " gave " + id + " to the robot");
      } else {
        physics_->set_object_kinematic(object, false,
                                       motion.state().hand_velocity[static_cast<std::size_t>(hand)]);
        event("human_release", motion.id() + "/" + hand_name(hand) + " let go of " + id);
      }
    }
    motion.clear_requests();
  }
}

void Simulation::update_held_objects() {
  for (std::size_t o = 0; o < hand_holds_.size(); ++o) {
    const auto& hold = hand_holds_[o];
    if (hold.human < 0) continue;
    const auto& state = humans_[static_cast<std::size_t>(hold.human)].state();
    const msg::Vec3& hand = state.hand[static_cast<std::size_t>(hold.hand)];
    msg::Pose pose;
    pose.position = {hand[0] + hold.offset[0], hand[1] + hold.offset[1], hand[2] + hold.offset[2]};
    pose.orientation = hold.orientation;
    physics_->set_object_pose(static_cast<int>(o), pose);
  }
}

void Simulation::apply_grasp_rules() {
  const bool closing = gripper_ == msg::GripperAction::Close;
  if (closing && robot_object_ < 0) {
    if (auto object = physics_->finger_contact_object()) {
      robot_object_ = *object;
      const auto& id = physics_->object_spec(*object).id;
      auto& hold = hand_holds_[static_cast<std::size_t>(*object)];
      if (hold.human >= 0) {
        robot_shared_ = true;
        humans_[static_cast<std::size_t>(hold.human)].notify_robot_grasped(hold.hand, time());
        event("grasp", "robot closed on " + id + " held by " + holder(*object));
      } else {
        physics_->attach_to_gripper(*object);
        robot_shared_ = false;
        event("grasp", "robot grasped " + id);
      }
    }
  } else if (!closing && robot_object_ >= 0) {
    const int object = robot_object_;
    const auto& id = physics_->object_spec(object).id;
    robot_object_ = -1;
    if (robot_shared_) {
      robot_shared_ = false;
      event("release", "robot let go of " + id + " (still held by " + holder(object) + ")");
      return;
    }
    const msg::Vec3 centre = physics_->object_pose(object).position;
    // A hand that is taking, close enough: the handover.
    int best_human = -1;
    Hand best_hand = Hand::Right;
    double best = options_.handover_distance;
    for (int h = 0; h < human_count(); ++h) {
      const auto& state = humans_[static_cast<std::size_t>(h)].state();
      if (!state.present) continue;
      for (int k = 0; k < 2; ++k) {
        if (state.hand_mode[static_cast<std::size_t>(k)] != HandMode::Take) continue;
        if (!humans_[static_cast<std::size_t>(h)].holding(k == 0 ? Hand::Left : Hand::Right).empty()) continue;
        const double d = distance(state.hand[static_cast<std::size_t>(k)], centre);
        if (d <= best) {
          best = d;
          best_human = h;
          best_hand = k == 0 ? Hand::Left : Hand::Right;
        }
      }
    }
    physics_->detach_from_gripper();
    if (best_human >= 0) {
      put_in_hand(object, best_human, best_hand, true);
      event("handover", "robot gave " + id + " to " + holder(object));
    } else {
      event("release", "robot released " + id);
    }
  }
}

void Simulation::step() {
  const double t = time();
  const double dt = options_.physics.step_s;
  apply_arm_command();

  HumanWorldView view;
  const msg::Pose tcp = physics_->tcp_pose();
  view.robot_tcp = tcp.position;
  {
    const auto& q = tcp.orientation;  // x, y, z, w: the tcp's z axis is the approach
    view.robot_tcp_approach = msg::Vec3{2 * (q[0] * q[2] + q[3] * q[1]), 2 * (q[1] * q[2] - q[3] * q[0]),
                                        1 - 2 * (q[0] * q[0] + q[1] * q[1])};
  }
  view.gripper_opening = physics_->gripper_opening();
  if (robot_object_ >= 0) view.robot_held_object = physics_->object_pose(robot_object_).position;
  view.object_position = [this](std::string_view id) -> std::optional<msg::Vec3> {
    const int index = physics_->object_index(id);
    if (index < 0) return std::nullopt;
    return physics_->object_pose(index).position;
  };
  for (auto& human : humans_) human.step(t, dt, view);
  process_human_requests();
  for (int h = 0; h < human_count(); ++h) {
    const auto& state = humans_[static_cast<std::size_t>(h)].state();
    physics_->set_human_body(h, state.capsules, state.present);
  }
  update_held_objects();

  physics_->step();
  ++steps_;
  if (gripper_changed_ || gripper_ == msg::GripperAction::Close || robot_object_ >= 0) apply_grasp_rules();
  gripper_changed_ = false;
}

void Simulation::fill_joint_state(msg::JointState& out) const {
  out.stamp_ns = stamp_ns();
  out.position = physics_->joint_positions();
  out.velocity = physics_->joint_velocities();
  out.effort = physics_->joint_efforts();
  out.gripper_opening = physics_->gripper_opening();
  out.gripper_holding = robot_object_ >= 0;
  out.held_object = robot_object_ >= 0 ? physics_->object_spec(robot_object_).id : std::string();
}

void Simulation::fill_world_truth(msg::WorldTruth& out) const {
  out.stamp_ns = stamp_ns();
  out.scenario = scenario_.name;
  out.humans.clear();
  const auto& names = human_joint_names();
  for (const auto& motion : humans_) {
    const auto& s = motion.state();
    if (!s.present) continue;
    msg::HumanTruth h;
    h.id = motion.id();
    h.pelvis.position = s.pelvis;
    h.pelvis.orientation = yaw_quat(s.yaw);
    h.pelvis_velocity = s.velocity;
    h.head = s.head;
    h.gaze = s.gaze;
    h.hands = s.hand;
    h.hand_velocity = s.hand_velocity;
    h.hand_holding = {motion.holding(Hand::Left), motion.holding(Hand::Right)};
    h.joints.reserve(names.size());
    for (std::size_t j = 0; j < names.size(); ++j) h.joints.push_back({std::string(names[j]), s.joints[j]});
    out.humans.push_back(std::move(h));
  }
  out.objects.clear();
  for (int o = 0; o < physics_->object_count(); ++o) {
    const auto& spec = physics_->object_spec(o);
    msg::ObjectTruth obj;
    obj.id = spec.id;
    obj.shape = spec.shape;
    obj.size = spec.size;
    obj.pose = physics_->object_pose(o);
    obj.velocity = physics_->object_velocity(o);
    obj.holder = holder(o);
    obj.mass = spec.mass;
    out.objects.push_back(std::move(obj));
  }
  out.contacts.clear();
  for (const HumanContact& c : physics_->contact_log()) {
    msg::ContactTruth t;
    t.human = humans_.at(static_cast<std::size_t>(c.human)).id();
    t.segment = std::string(model::name(static_cast<model::HumanSegment>(c.segment)));
    t.robot_link = link_names_.at(static_cast<std::size_t>(c.robot_link));
    if (c.object >= 0) t.object = physics_->object_spec(c.object).id;
    t.position = c.position;
    t.normal = c.normal;
    t.depth = c.depth;
    t.segment_radius = c.segment_radius;
    t.human_velocity = c.human_velocity;
    t.began_ns = std::llround(c.began_s * 1e9);
    out.contacts.push_back(std::move(t));
  }
  out.fixtures.clear();
  if (scenario_.scene.table) {
    const auto& t = *scenario_.scene.table;
    out.fixtures.push_back({"table", "table",
                            {{t.top.position[0], t.top.position[1], t.top.position[2] - t.size[2] * 0.5},
                             yaw_quat(t.top.yaw)},
                            t.size});
  }
  if (scenario_.scene.basket) {
    const auto& b = *scenario_.scene.basket;
    out.fixtures.push_back({b.id, "basket",
                            {{b.pose.position[0], b.pose.position[1], b.pose.position[2] + b.size[2] * 0.5},
                             yaw_quat(b.pose.yaw)},
                            b.size});
  }
  physics_->link_poses(out.robot_links);
}

}  // namespace heed::twin

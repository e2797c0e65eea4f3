// The simulated cell: a scenario played in the Bullet world, without any transport.
//
// Simulation owns the PhysicsWorld and one HumanMotion per human and applies the
// rules that connect them, once per physics step:
//   - the arm follows the controller's JointCommand while one arrived within
//     twin.command_timeout_s; when they stop it holds its position; with no
//     controller at all it plays the scenario's scripted trajectory (if any);
//   - grasp: while the gripper closes, an object both fingers touch is fixed to the
//     hand (a constraint); opening releases it (it falls);
//   - handover to a human: opening while a hand in `take` mode is within
//     twin.handover.grasp_distance_m of the held object puts it in that hand;
//   - handover from a human: closing on an object a hand offers shares it until the
//     hand lets go (per its timeline), then the gripper alone holds it.
// TwinNode wraps it with the transport; tests and the benchmark use it directly.
// step() is real-time safe apart from event strings (rare).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/twin/human_motion.hpp"
#include "heed/twin/physics_world.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::config {
class Config;
}

namespace heed::twin {

struct SimulationOptions {
  PhysicsOptions physics;
  double handover_distance = 0.08;  // twin.handover.grasp_distance_m
  double command_timeout_s = 0.1;   // twin.command_timeout_s
  TimelineJitter human_jitter;      // twin.human.*: seeded timeline variation (scenario seed)
  // Reads clock.physics_step_s and twin.* from the configuration.
  static SimulationOptions from_config(const config::Config& config);
};

// Who drives the arm this step.
enum class ArmSource : std::uint8_t { Script, Controller, Hold };
std::string_view to_string(ArmSource source);

struct SimEvent {
  std::int64_t stamp_ns = 0;
  std::string kind;    // "grasp", "release", "handover", "human_release", "human_hold"
  std::string detail;
};

class Simulation {
 public:
  // Throws std::invalid_argument when the scenario does not fit the robot (a posture
  // outside the joint limits), naming the scenario key.
  Simulation(const model::RobotModel& robot, Scenario scenario, const SimulationOptions& options);
  ~Simulation();

  const Scenario& scenario() const { return scenario_; }
  const SimulationOptions& options() const { return options_; }

  // Inputs (applied on the next step).
  void command_arm(const msg::JointCommand& command);
  void command_gripper(msg::GripperAction action);
  // The controller is gone (its JointCommand writer lost liveliness): hold the arm at
  // the next step, as when JointCommands stop for command_timeout_s.
  void controller_lost() { last_command_time_ = -1.0; }

  void step();
  double time() const { return static_cast<double>(steps_) * options_.physics.step_s; }
  std::int64_t steps() const { return steps_; }
  std::int64_t stamp_ns() const;
  bool time_limit_reached() const { return time() >= scenario_.duration_limit_s - 1e-9; }
  ArmSource arm_source() const { return arm_source_; }

  void fill_joint_state(msg::JointState& out) const;
  // With the robot-human contacts logged since the last clear_contact_log().
  void fill_world_truth(msg::WorldTruth& out) const;
  void clear_contact_log() { physics_->clear_contact_log(); }

  // Events since the last clear_events().
  const std::vector<SimEvent>& events() const { return events_; }
  void clear_events() { events_.clear(); }

  PhysicsWorld& physics() { return *physics_; }
  const PhysicsWorld& physics() const { return *physics_; }
  const HumanMotion& human(int index) const { return humans_.at(static_cast<std::size_t>(index)); }
  int human_count() const { return static_cast<int>(humans_.size()); }
  // Who holds an object: "" (nobody), "robot", or "<human>/left|right".
  std::string holder(int object) const;

  // An event injected while the scenario runs (ScenarioControl InjectEvent, the
  // dashboard's controls): a JSON object {"kind": K, "human": id, ...} with K one of
  // look_away, look_at_robot, walk_in, walk_out, offer_object, take_object, stop
  // (injected_event.cpp lists the keys of each). It acts on that human now, as a
  // timeline action would, and is logged as an "injected" event. Returns "" or the
  // reason it was refused (nothing changes then).
  [[nodiscard]] std::string inject_event(std::string_view json_text);

 private:
  struct HandHold {
    int human = -1;
    Hand hand = Hand::Right;
    msg::Vec3 offset{0, 0, 0};  // object centre minus hand point, world frame
    msg::Quat orientation{0, 0, 0, 1};
  };
  void apply_arm_command();
  void process_human_requests();
  void update_held_objects();
  void apply_grasp_rules();
  void put_in_hand(int object, int human, Hand hand, bool keep_relative);
  void event(std::string kind, std::string detail);

  Scenario scenario_;
  SimulationOptions options_;
  std::unique_ptr<PhysicsWorld> physics_;
  std::vector<std::string> link_names_;  // the robot's URDF link names, by index
  std::vector<HumanMotion> humans_;
  std::int64_t steps_ = 0;

  msg::JointCommand last_command_;
  double last_command_time_ = -1.0;  // s, < 0 = never
  bool controller_seen_ = false;
  ArmSource arm_source_ = ArmSource::Hold;
  msg::ArmVector hold_position_{};
  bool holding_still_ = false;
  std::size_t next_gripper_script_ = 0;
  msg::GripperAction gripper_ = msg::GripperAction::Open;
  bool gripper_changed_ = false;

  int robot_object_ = -1;      // the object the gripper holds (attached or shared)
  bool robot_shared_ = false;  // closed on an object a hand still holds
  std::vector<HandHold> hand_holds_;  // per object
  std::vector<SimEvent> events_;
};

}  // namespace heed::twin

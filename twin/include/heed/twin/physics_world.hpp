// The Bullet world of the twin: the arm plant, the fixtures, the objects and the
// humans' bodies, stepped at the physics step (1 ms).
//
// The arm is a fixed-base btMultiBody built from heed's RobotModel (the URDF): one
// Bullet link per movable joint (fixed links such as the flange, palm and tcp are
// merged into their parent), revolute arm joints driven by btMultiBodyJointMotor
// (position and velocity targets, gains and max force from twin.motor.*), the two
// prismatic fingers by velocity motors, every joint within its URDF limits. Tables and
// baskets are static boxes; objects are dynamic boxes and cylinders; human body
// segments are kinematic capsules posed from outside each step. Human bodies touch
// the robot and the object it holds only (a contact is a safety event, logged by
// contact_log()), without contact response: a person's animated body of unbounded force would shove
// the arm (it did, up to 2.5 m/s), so it pushes nothing. They pass through objects, so
// a hand under an object it is about to take does not push it out of the gripper.
//
// Grasping is physical: `finger_contact_object()` reports an object both fingers
// touch; `attach_to_gripper()` then fixes it to the hand with a
// btMultiBodyFixedConstraint at its current relative pose, and `detach_from_gripper()`
// lets it go. An object in a human's hand is kinematic (`set_object_kinematic`) and
// posed from outside. Which rule applies when (grasp, release, handover) is the
// Simulation's business (simulation.hpp), not this class's.
//
// No Bullet type appears here (pimpl). Not thread-safe; step() does not allocate.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/twin/human_motion.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::model {
class RobotModel;
}

namespace heed::twin {

// A human body segment touching a robot link or the object the gripper holds, at one
// physics step (Bullet's deepest contact point of the pair).
struct HumanContact {
  int human = -1;
  int segment = -1;     // index of the capsule (heed::model::HumanSegment)
  int robot_link = -1;  // URDF link index of the robot part (the holding part for an object)
  int object = -1;      // the held object touching it, -1 for a link
  msg::Vec3 position{0, 0, 0};  // world, midway between the surfaces
  msg::Vec3 normal{0, 0, 1};    // unit, from the robot into the human
  double depth = 0.0;           // overlap (m)
  double segment_radius = 0.0;  // the capsule's radius (m)
  msg::Vec3 human_velocity{0, 0, 0};  // of the segment's point in contact, from its last two poses
  double began_s = 0.0;         // when this pair began touching (simulated time)
  double at_s = 0.0;            // the step of this sample
};

struct PhysicsOptions {
  double step_s = 0.001;
  double gravity = -9.81;
  double motor_max_force = 300.0;   // N m, also capped by each joint's URDF effort
  double motor_position_gain = 0.3;
  double motor_velocity_gain = 1.0;
  double gripper_close_speed = 0.1;  // m/s of the opening
  double gripper_max_opening = 0.1;  // m
  // A plant that differs from the model (side-by-side runs, mirror.hpp): every arm
  // link's mass and inertia times this, and a Coulomb friction torque on each arm
  // joint (a velocity motor to zero with that much torque). 1 and 0: the URDF's arm.
  double link_mass_scale = 1.0;
  double joint_friction = 0.0;  // N m
};

class PhysicsWorld {
 public:
  PhysicsWorld(const model::RobotModel& robot, const SceneSpec& scene, int human_count,
               const PhysicsOptions& options);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // --- arm ---
  // Puts the arm at `q` at rest (start, reset); the motors then hold it there.
  void reset_arm(const msg::ArmVector& q, bool gripper_open);
  void set_arm_target(const msg::ArmVector& position, const msg::ArmVector& velocity);
  // Puts the arm joints at `q` moving at `velocity` (a mirror re-synchronising to a
  // reported state); the motor targets and the gripper are left as they are.
  void set_arm_state(const msg::ArmVector& q, const msg::ArmVector& velocity);
  void set_gripper(msg::GripperAction action);
  msg::GripperAction gripper_action() const;
  msg::ArmVector joint_positions() const;
  msg::ArmVector joint_velocities() const;
  msg::ArmVector joint_efforts() const;  // N m, from the motors' impulses of the last step
  double gripper_opening() const;        // m between the fingers
  msg::Pose tcp_pose() const;
  // World pose of each robot link of the URDF that has a body (base first).
  void link_poses(std::vector<msg::Pose>& out) const;

  // --- objects ---
  int object_count() const;
  int object_index(std::string_view id) const;  // -1 if unknown
  const ObjectSpec& object_spec(int index) const;
  msg::Pose object_pose(int index) const;
  msg::Vec3 object_velocity(int index) const;
  // Kinematic: moved only by set_object_pose (held by a human); dynamic otherwise.
  void set_object_kinematic(int index, bool kinematic, const msg::Vec3& release_velocity = {0, 0, 0});
  bool object_kinematic(int index) const;
  void set_object_pose(int index, const msg::Pose& pose);

  // --- gripper grasp ---
  // The object both fingers touch (contact points within 2 mm), if any.
  std::optional<int> finger_contact_object() const;
  void attach_to_gripper(int index);
  void detach_from_gripper();
  int gripper_attached() const;  // object index or -1

  // --- humans ---
  void set_human_body(int human, const std::array<Capsule, kHumanCapsuleCount>& capsules, bool present);

  void step();
  double time() const;  // simulated seconds since construction

  // Number of contact points between the robot and any human body in the last step.
  int robot_human_contacts() const;
  // Every pair (human segment, robot link or held object) that touched since the last
  // clear_contact_log(), with its last sample in contact; one entry per pair.
  const std::vector<HumanContact>& contact_log() const;
  void clear_contact_log();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::twin

// Side-by-side runs: a `sim` twin that plays "the real robot" with a plant
// that differs from the model, and the `mirror` twin that follows it and publishes
// how far its own model's prediction drifts from what the robot reports.
//
// Perturbation (twin.perturbation.*): one level L scales four differences from the
// model, so that L = 0 is the model itself and the divergence should grow with L:
//   link masses and inertias  × (1 + L · mass_fraction)          (PhysicsOptions)
//   Coulomb joint friction      L · friction_nm N m on each arm joint (PhysicsOptions)
//   command latency             L · latency_s before a JointCommand or GripperCommand
//                               reaches the plant                  (PlantPerturbation)
//   joint sensor noise          Gaussian, σ = L · noise_rad on each reported position,
//                               σ / (10 · step) on each velocity  (PlantPerturbation)
// TwinNode (role Sim) applies them when the level is > 0.
//
// MirrorNode (the twin's `mirror` role) is a lock-step node, not a clock owner: it
// reads the robot's JointState, the JointCommands and GripperCommands it is sent, and
// the tracked humans (HumanSkeleton; or WorldTruth in tests without perception), and
// keeps an arm-only Bullet world of the unperturbed model (PhysicsWorld, no objects).
// It predicts in windows of twin.mirror.horizon_s (100 ms): at a window's start it
// puts its arm at the reported joint positions and velocities, then steps its model
// alone, open loop, with each command at the step the robot should have applied it
// (the step after the command's stamp; with the robot's hold-on-timeout rule). At the
// window's end it publishes TwinDivergence (one per horizon: 10 Hz):
//   joint_error            model − reported joint positions at the window's end (rad)
//   max_joint_error        max |joint_error| (rad)
//   end_effector_error     |tcp(model) − tcp(reported)| (m, forward kinematics)
//   predicted_min_separation / actual_min_separation: over the window, the smallest
//       distance between the model's (resp. the reported) arm and the tracked humans,
//       both against the same human positions (so that their difference is the arm
//       prediction's effect on the safety distance); -1 when no human was tracked.
//       Geometry: the arm as capsules of radius kArmRadius through its joint origins
//       and the tcp, a person as capsules between skeleton joints (mirror.cpp).
//   predicted_links        the model's arm (Bullet link poses) for the dashboard.
// It then re-synchronises and starts the next window. A reported stamp that goes
// back (reset, new scenario) restarts it. With twin.mirror.source = ros2 the robot's
// state comes from a ROS 2 robot's sensor_msgs/JointState instead (Ros2Follower,
// ros2_robot.hpp, calls report() for each; deploy/ROS2.md), and each one, not the
// Clock, moves the model on.
//
// Not modelled by the mirror: a held object's mass and contacts with the table or
// objects (its world has the arm only: in pick-and-give at level 0 that leaves
// 0.02 mrad mean, 0.1 mrad max joint error); a scripted arm (no commands) shows up
// as divergence. Not real-time safe (it queues commands and copies skeletons): it
// runs beside the robot, not in its control loop. Its own process: heed-mirror
// (twin/app/mirror_main.cpp); in process: InprocSystem::add_node (heed eval mirror).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"
#include "heed/twin/physics_world.hpp"

namespace heed::config {
class Config;
}
namespace heed::model {
class RobotModel;
class ArmKinematics;
}  // namespace heed::model

namespace heed::twin {

class Simulation;

struct Perturbation {
  double level = 0.0;
  double mass_fraction = 0.2;
  double friction_nm = 1.0;
  double latency_s = 0.004;
  double noise_rad = 0.0005;
  // twin.perturbation.*.
  static Perturbation from_config(const config::Config& config);
  bool active() const { return level > 0; }
  double mass_scale() const { return 1.0 + level * mass_fraction; }
  double friction() const { return level * friction_nm; }
  double latency() const { return level * latency_s; }
  double noise() const { return level * noise_rad; }
  // Sets link_mass_scale and joint_friction.
  void apply(PhysicsOptions& physics) const;
};

// The plant side of a perturbation (latency and sensor noise) in front of a
// Simulation. Seeded: the same seed gives the same noise.
class PlantPerturbation {
 public:
  PlantPerturbation(const Perturbation& perturbation, double step_s, std::uint64_t seed);

  // A command that arrived now (simulated ns); it reaches the plant latency later.
  void joint_command(const msg::JointCommand& command, std::int64_t now_ns);
  void gripper_command(msg::GripperAction action, std::int64_t now_ns);
  // Before the step at now_ns: hands every command whose time has come to `sim`.
  void release(std::int64_t now_ns, Simulation& sim);
  // Adds the sensor noise to a reported state.
  void corrupt(msg::JointState& state);

 private:
  std::int64_t latency_ns_ = 0;
  double position_sigma_ = 0.0;
  double velocity_sigma_ = 0.0;
  std::deque<std::pair<std::int64_t, msg::JointCommand>> joint_;
  std::deque<std::pair<std::int64_t, msg::GripperAction>> gripper_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// What the mirror follows (twin.mirror.source): heed's JointState (a heed twin, or a
// robot driver speaking heed's types), or a ROS 2 robot's sensor_msgs/JointState
// (ros2_robot.hpp hands each accepted one to MirrorNode::report).
enum class MirrorSource { Heed, Ros2 };

struct MirrorOptions {
  MirrorSource source = MirrorSource::Heed;  // twin.mirror.source
  double horizon_s = 0.1;           // twin.mirror.horizon_s
  double command_timeout_s = 0.1;   // twin.command_timeout_s: the robot's hold rule
  PhysicsOptions physics;           // the model (twin.motor.*, gravity, step): unperturbed
  bool humans_from_truth = false;   // WorldTruth instead of HumanSkeleton (no perception)
  double track_timeout_s = 0.5;     // a skeleton older than this is gone
  int separation_every = 10;        // steps between separation samples within a window
  bool keep_history = true;         // history(): every published divergence (no links)
  // Reads clock.physics_step_s, twin.motor.*, twin.gravity, twin.gripper.*,
  // twin.command_timeout_s, twin.mirror.horizon_s and twin.mirror.source (throws
  // std::invalid_argument for a source other than heed or ros2); never
  // twin.perturbation.*.
  static MirrorOptions from_config(const config::Config& config);
};

// Radius of the arm's capsules for the mirror's separation (m).
inline constexpr double kArmRadius = 0.06;

// Divergence statistics over a run (heed eval mirror, the tests).
struct DivergenceStats {
  int windows = 0;
  int separation_windows = 0;  // windows with a tracked human
  double joint_mean = 0, joint_p95 = 0, joint_max = 0;  // of max_joint_error, rad
  double ee_mean = 0, ee_p95 = 0, ee_max = 0;           // m
  double separation_mean = 0, separation_p95 = 0, separation_max = 0;  // |predicted − actual|, m
};
DivergenceStats summarise(const std::vector<msg::TwinDivergence>& history);

class MirrorNode final : public Node {
 public:
  MirrorNode(transport::Transport& transport, const model::RobotModel& robot, MirrorOptions options);
  ~MirrorNode() override;
  MirrorNode(const MirrorNode&) = delete;
  MirrorNode& operator=(const MirrorNode&) = delete;

  std::string_view name() const override { return "mirror"; }
  // Source heed: follows the last JointState received. Source ros2: nothing (the
  // robot's messages drive the mirror through report()).
  void on_clock(const msg::Clock& clock) override;
  // Source ros2: the robot's state now (stamp = its header.stamp); the model catches
  // up to it at once, as on_clock does for heed's JointState.
  void report(const msg::JointState& state);
  // The last state followed (either source); nullptr before the first.
  const msg::JointState* reported() const { return have_reported_ ? &reported_ : nullptr; }

  const std::vector<msg::TwinDivergence>& history() const { return history_; }
  std::int64_t model_steps() const { return model_steps_; }
  const MirrorOptions& options() const { return options_; }

 private:
  struct Human {
    std::string id;
    std::int64_t stamp_ns = 0;
    std::vector<msg::HumanJoint> joints;
  };
  void follow();
  void restart(const msg::JointState& state);
  void step_model();
  void sample_separation(const msg::JointState& reported);
  void finish_window(const msg::JointState& reported);
  double separation(const msg::ArmVector& q) const;
  void update_human(const std::string& id, std::int64_t stamp_ns, const std::vector<msg::HumanJoint>& joints);

  transport::Transport& transport_;
  MirrorOptions options_;
  std::unique_ptr<model::ArmKinematics> kinematics_;
  std::unique_ptr<PhysicsWorld> model_;
  std::int64_t step_ns_ = 1'000'000;
  std::int64_t horizon_steps_ = 100;

  msg::JointState reported_;
  bool have_reported_ = false;
  std::deque<msg::JointCommand> commands_;  // not yet applied, by stamp
  std::deque<msg::GripperCommand> gripper_commands_;
  msg::JointCommand active_;
  std::int64_t active_stamp_ns_ = -1;  // < 0: none yet
  bool holding_ = false;

  bool running_ = false;           // a window is open
  std::int64_t model_ns_ = 0;      // the model's time
  std::int64_t window_start_ns_ = 0;
  std::int64_t window_steps_ = 0;
  double predicted_separation_ = -1, actual_separation_ = -1;
  std::int64_t model_steps_ = 0;

  std::vector<Human> humans_;
  std::vector<msg::TwinDivergence> history_;
  msg::TwinDivergence divergence_;

  transport::Reader<msg::JointState> joint_state_reader_;
  transport::Reader<msg::JointCommand> joint_command_reader_;
  transport::Reader<msg::GripperCommand> gripper_command_reader_;
  transport::Reader<msg::HumanSkeleton> skeleton_reader_;
  transport::Reader<msg::WorldTruth> truth_reader_;
  transport::Writer<msg::TwinDivergence> divergence_writer_;
};

}  // namespace heed::twin

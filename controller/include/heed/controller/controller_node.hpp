// The controller: the attention tick (10 ms), the task phases, and the 1 ms
// trajectory execution with time scaling, joined into one node (SPEC §4–§7).
//
// Every Clock step (1 ms) the node:
//   1. on an attention tick: runs the AttentionSystem on the latest SpatialFacts
//      (AVOID's stop reaches the executor before the executive decides: the
//      StopListener), the speed and separation monitor, then acts on the
//      executive's command (start, replan, abort, hold) and advances the current
//      task's phases (plan requests, gripper commands, waiting for the human);
//   2. steps the trajectory executor with α = min(α_executive, α_separation) and
//      publishes the JointCommand.
// It publishes AttentionState every attention tick (with α_s, τ and progress from
// the executor), PlanRequest, GripperCommand and Event (task starts, switches,
// grasps, releases, failures, protective stops).
//
// Task phases (SPEC §4):
//   PICK    open, pre-grasp above the object, straight down, close (until the
//           gripper holds), lift, carry posture
//   PLACE   above the target, down, open (until released), up, rest posture
//   GIVE    present the object in front of the human (0.55 m from the pelvis toward
//           the robot, 1.15 m above the floor; replanned when the person moves),
//           hold still, open when a hand has grasped it (it stays at the object),
//           rest posture
//   RECEIVE open, the open gripper above and in front of the offered object, hold
//           still until the human has put the object into it, close and wait
//           until the human lets go, back up (then PLACE)
// The separation monitor (SPEC §7) never lets the arm move toward a hand nearer than
// the protective separation distance, so the human closes the last gap of a handover
// to a stopped robot (controller_node.cpp, kHandoverForward).
// The steps after the grasp or release (lift, carry, rest) finish before the next
// task starts: the arm never leaves a half-finished motion.
//
// Not thread-safe: the node runs in its runner's thread.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"

namespace heed::config {
class Config;
}

namespace heed::controller {

class AttentionSystem;

// What a run measured (SPEC §8) that the controller can see.
struct ControllerFigures {
  double min_separation_m = 1e9;              // min c_dist(h, r) over the run
  double max_ee_speed_near_human = 0.0;       // m/s, while a human is within 1 m
  std::int64_t task_switches = 0;
  std::int64_t protective_stops = 0;          // ticks on which the separation monitor stopped the arm
  std::vector<std::string> completed;         // "pick box1", "place basket", "give alice", ...
  std::vector<std::string> failures;          // reasons
};

class ControllerNode final : public Node {
 public:
  ControllerNode(transport::Transport& transport, const config::Config& config);
  ~ControllerNode() override;
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  std::string_view name() const override { return "controller"; }
  void on_clock(const msg::Clock& clock) override;
  void on_shutdown() override;

  const AttentionSystem& attention() const;
  const ControllerFigures& figures() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::controller

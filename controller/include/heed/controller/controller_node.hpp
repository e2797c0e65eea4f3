// The controller: the attention tick (10 ms), the task phases, and the 1 ms
// trajectory execution with time scaling, joined into one node (SPEC §4–§7). The node
// is the wiring; the logic is in its units: AttentionSystem (attention_system.hpp),
// TaskSequencer (task_sequencer.hpp: the task phases, grasp and handover geometry),
// SeparationMonitor and RetreatCheck (separation_monitor.hpp), TrajectoryExecutor
// (trajectory_executor.hpp) and FailsafeMonitor (failsafe_monitor.hpp).
//
// Every Clock step (1 ms) the node:
//   1. hands the fail-safe's news (a stop lifted, a restarted planner) to the
//      sequencer;
//   2. on an attention tick: runs the AttentionSystem on the latest SpatialFacts
//      (AVOID's stop reaches the executor before the executive decides: the
//      StopListener), the speed and separation monitor, then the sequencer with the
//      executive's command (start, replan, abort, hold), which advances the current
//      task's phases (plan requests, gripper commands, waiting for the human);
//   3. steps the trajectory executor with α = min(α_executive, α_separation) (0 while
//      the sequencer decelerates), tells the sequencer, and publishes the JointCommand.
// It publishes AttentionState every attention tick (with α_s, τ and progress from
// the executor), and what the sequencer asks for: PlanRequest, GripperCommand and
// Event (task starts, switches, grasps, releases, failures); its own Events are the
// protective stops, the retreats and the parameter edits.
//
// The separation monitor (SPEC §7) never lets the arm move toward a hand nearer than
// the protective separation distance, so the human closes the last gap of a handover
// to a stopped robot (task_geometry.hpp).
//
// Not thread-safe: the node runs in its runner's thread.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"

namespace heed::perception {
class Costmaps;
}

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
  std::int64_t target_switches = 0;           // the same task for another object, human or hand
  std::int64_t protective_stops = 0;          // ticks on which the separation monitor stopped the arm
  std::vector<std::string> completed;         // "pick box1", "place basket", "give alice", ...
  std::vector<std::string> failures;          // reasons
};

class ControllerNode final : public Node {
 public:
  // `costmaps`: the human reach grids GIVE's handover pose is scored with (as
  // perception and the planner load them); without them, the stand-in of
  // handover_pose.hpp.
  ControllerNode(transport::Transport& transport, const config::Config& config,
                 std::shared_ptr<const perception::Costmaps> costmaps = nullptr);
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

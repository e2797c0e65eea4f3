// The task layer (SPEC §4 "Task phases"): turns the executive's task triple into
// the steps of PICK, PLACE, GIVE and RECEIVE, and drives them with plan requests,
// gripper commands and executor commands.
//
//   PICK    open, pre-grasp (the planner chooses the grasp from the object's shape
//           and size: the request names the object and where it goes next),
//           straight along the grasp's approach, close (until the gripper holds),
//           lift, carry posture
//   PLACE   the pre-place pose (the planner chooses the place pose inside the target
//           from the held object and its grasp, or on the table), straight down,
//           open (until released), up, rest posture
//   GIVE    present the object where the chosen hand reaches it comfortably
//           (HandoverPlanner, handover_pose.hpp: several goals; replanned when the
//           person moves or the hand changes), hold still, open when a hand has
//           grasped it, rest posture
//   RECEIVE open, the open gripper above and in front of the offered object, hold
//           still until the human has put the object into it, close and wait
//           until the human lets go, back up (then PLACE)
// The steps after the grasp or release (lift, carry, rest) are the task's tail: they
// finish before the next task starts, so the arm never leaves a half-finished motion.
//
// Use (Ruckig-style): the owner (ControllerNode) fills a TaskInput with what happened
// since its last call and calls update(in, out); out says what to publish and what
// to tell the executor. Within one clock step there are three moments the task layer
// acts at, and an input may carry any of them; they are handled in this order:
//   1. `failsafe`: the fail-safe's news of this step (a stop lifted: the phase timers
//      skip the stop; a restarted planner is asked again);
//   2. `tick`: an attention tick, with the executive's output (start, replan, abort,
//      hold) and the separation monitor's state; the current task advances;
//   3. `stepped`: the executor has stepped; a deceleration that reached rest starts
//      what the executive chose (or plans the current step again).
// The node calls update at each of these moments, so that the separation monitor
// (between 1 and 2) and the executor step (between 2 and 3) see the task layer as it
// is then; the results are the same as one call would give if nothing came between.
//
// Every number is a registered parameter (task.*, core/src/parameters.cpp), read by
// TaskParameters::from_config; the candidate grids of RECEIVE's pre-receive pose are
// documented constants of task_geometry.hpp.
//
// Not real-time safe: a task start allocates its steps; a plan request copies the
// humans' facts. Not thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "heed/controller/executive.hpp"
#include "heed/controller/handover_pose.hpp"
#include "heed/controller/task_parameters.hpp"
#include "heed/controller/trajectory_executor.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/messages.hpp"

namespace heed::controller {

// The separation monitor's state on this tick (separation_monitor.hpp).
struct TaskSeparation {
  bool demand = false;       // the monitor demands a protective stop
  bool retreating = false;   // the arm moves away during it (the retreat rule)
  double demand_since_s = 0; // when the demand began
};

struct TaskInput {
  double now_s = 0;                        // simulated time of this clock step
  const msg::SpatialFacts* facts = nullptr;  // the latest facts (required)
  const msg::JointState* joints = nullptr;   // the latest joint state (required)
  msg::ArmVector q_command{};              // the executor's commanded position now
  std::span<const msg::PlanResult> plan_results;  // received since the last call

  struct Failsafe {
    bool resumed = false;            // the fail-safe stop was lifted this step
    double stopped_for_s = 0.0;      // how long it lasted
    bool planner_restarted = false;  // the planner is a new process: ask again
  };
  std::optional<Failsafe> failsafe;

  struct Tick {
    const ExecutiveOutput* executive = nullptr;  // this tick's output (required)
    ExecutorOutput motion;                       // the executor before this step
    TaskSeparation separation;
    bool hold = false;  // the fail-safe holds the task: no phase advances
  };
  std::optional<Tick> tick;

  struct Stepped {
    bool at_rest = false;  // α_s reached 0 in this step
  };
  std::optional<Stepped> stepped;
};

// What the executor is told, in order.
struct ExecutorCommand {
  // Clear: hold in.q_command (the arm at rest); StopSmoothly: bring the moving arm to
  // rest within the motion limits and hold where it stops; Load: a new trajectory.
  enum class Kind { Clear, StopSmoothly, Load } kind = Kind::Clear;
  SampledTrajectory trajectory;  // for Load
};

// A task given up (its plans, grasp or handover failed): the executive's recovery
// (task_recovery.hpp) makes the triple wait, ranked below other work.
struct TaskFailure {
  msg::ExecutiveState state = msg::ExecutiveState::Idle;
  std::string human, object;
  std::string reason;
};

struct TaskOutput {
  std::vector<msg::PlanRequest> plan_requests;
  std::vector<msg::GripperCommand> gripper_commands;
  std::vector<msg::Event> events;
  std::vector<ExecutorCommand> executor_commands;  // Clear holds in.q_command
  std::vector<std::string> completed;  // tasks that ended this call: "pick box1", "give alice"
  std::vector<std::string> failures;   // why tasks failed this call
  std::vector<TaskFailure> failed_tasks;  // ... and which: the owner tells the executive
  int task_switches = 0;               // replans for another task this call
  int target_switches = 0;             // replans of the same task for another target this call

  void clear();
};

class TaskSequencer {
 public:
  // `handover` places GIVE's handover pose; without one the sequencer builds its own
  // from the default robot model, the default separation parameters and no costmaps.
  TaskSequencer(const model::ArmKinematics& kinematics, const TaskParameters& parameters,
                const model::HumanModel& human = model::HumanModel(),
                std::shared_ptr<HandoverPlanner> handover = nullptr);
  ~TaskSequencer();

  // One call per moment (see above). Throws std::invalid_argument when in.facts or
  // in.joints (or in.tick->executive) is missing: misuse.
  void update(const TaskInput& in, TaskOutput& out);

  // A scenario reset: no task, nothing pending.
  void reset();

  // The state after the last call.
  bool aborting() const { return aborting_; }  // decelerating to rest: the node commands α = 0
  bool active() const { return task_.active(); }  // a task runs
  // On GIVE's or RECEIVE's way to the person (not its tail): there the separation
  // monitor's stop is the handover (docs/handover.md: the person closes the gap to the
  // stopped arm), not a stop to move away from.
  bool handover_approach() const;

  const TaskParameters& parameters() const { return p_; }
  void set_parameters(const TaskParameters& parameters) {
    p_ = parameters;
    handover_->set_parameters(p_.handover);
  }

 private:
  enum class StepKind { MovePose, MoveRest, Open, Close, WaitGrasped, WaitReleased, WaitTaken, WaitInGripper };
  struct Step {
    StepKind kind;
    bool tail = false;  // runs to its end even when the executive has moved on
  };
  enum class Phase { Ready, Planning, Moving, Gripper, Waiting };
  struct Task {
    msg::ExecutiveState state = msg::ExecutiveState::Idle;
    std::string human, object;
    int hand = -1;
    std::vector<Step> steps;
    std::size_t index = 0;
    Phase phase = Phase::Ready;
    double phase_start_s = 0;
    double grasped_since_s = -1;
    std::int64_t request_id = 0;
    Eigen::Vector3d planned_hand = Eigen::Vector3d::Zero();  // where the handover point was when planned
    Eigen::Vector3d handover_offset = Eigen::Vector3d::Zero();  // GIVE: the handover point from the pelvis
    int planned_hand_index = -1;  // GIVE: the hand the handover point was planned for
    int plan_failures = 0;       // of the task: its retry budget
    int step_plan_failures = 0;  // of the current step: its goal planned again shorter, or IK from rest
    int rest_replans = 0;  // MoveRest planned again because a person blocked the way
    bool active() const { return state != msg::ExecutiveState::Idle && index < steps.size(); }
    bool in_tail() const { return active() && steps[index].tail; }
  };

  const msg::ObjectFacts* object(const std::string& id) const;
  const msg::TargetFacts* target(const std::string& id) const;
  const msg::HumanFacts* human(const std::string& id) const;
  bool hand_at_object(const msg::HumanFacts* h) const;
  bool person_within(double d) const;
  std::optional<Eigen::Vector3d> follow_point() const;
  Result<Eigen::Isometry3d> pose_for_step(std::size_t index) const;

  void emit(msg::EventLevel level, const char* kind, std::string detail);
  void gripper(msg::GripperAction action);
  void clear_executor();
  void stop_executor_smoothly();
  void handle_command(const ExecutiveOutput& e);
  void start_task(const ExecutiveOutput& e);
  bool yield_tail_to(const ExecutiveOutput& next);
  void fail_task(const std::string& why);
  void next_step();
  void request_plan(const model::JointVector& goal, const Eigen::Isometry3d* pose);
  // Several goals (any of them; the planner drops those that collide), or none: a
  // PICK or PLACE whose goals the planner derives from the object and `target`.
  void request_plan(std::span<const model::JointVector> goals, const Eigen::Isometry3d* target);
  std::optional<Eigen::Isometry3d> next_pose_of_pick() const;
  void begin_give();
  void begin_step();
  void advance_task(const ExecutorOutput& motion, const TaskSeparation& separation);
  void after_step(bool at_rest);

  const model::ArmKinematics& kinematics_;
  TaskParameters p_;
  double pelvis_height_;               // of heed's human model: the floor is this far below a pelvis
  model::HumanDimensions human_body_;  // its arm, for RECEIVE's pre-receive pose
  double hand_radius_;                 // of its hand capsule, for RECEIVE's clearance
  std::unique_ptr<model::RobotModel> own_robot_;  // for a handover planner of its own
  std::shared_ptr<HandoverPlanner> handover_;

  // Valid during update().
  const TaskInput* in_ = nullptr;
  TaskOutput* out_ = nullptr;

  Task task_;
  std::optional<ExecutiveOutput> pending_;  // a start or replan waiting for the current motion
  std::optional<msg::PlanResult> plan_result_;
  bool aborting_ = false;      // decelerating before a new task or a hold
  bool restart_step_ = false;  // after the deceleration, plan the current step again
  std::string last_released_;  // the object the gripper let go of last
  std::int64_t next_request_id_ = 1;
};

}  // namespace heed::controller

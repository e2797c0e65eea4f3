#include "heed/controller/task_sequencer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "heed/controller/task_geometry.hpp"
#include "heed/core/geometry.hpp"

namespace heed::controller {
namespace {

using geometry::to_eigen;
using geometry::to_msg;
using model::JointVector;

msg::PlanTask plan_task(msg::ExecutiveState s) {
  switch (s) {
    case msg::ExecutiveState::Pick: return msg::PlanTask::Pick;
    case msg::ExecutiveState::Place: return msg::PlanTask::Place;
    case msg::ExecutiveState::Give: return msg::PlanTask::Give;
    case msg::ExecutiveState::Receive: return msg::PlanTask::Receive;
    default: return msg::PlanTask::MoveTo;
  }
}

bool handover(msg::ExecutiveState s) { return s == msg::ExecutiveState::Give || s == msg::ExecutiveState::Receive; }

model::IkOptions ik_options() {
  model::IkOptions options;
  options.position_tolerance = 1e-3;
  options.orientation_tolerance = 1e-2;
  return options;
}

}  // namespace

void TaskOutput::clear() {
  plan_requests.clear();
  gripper_commands.clear();
  events.clear();
  executor_commands.clear();
  completed.clear();
  failures.clear();
  failed_tasks.clear();
  task_switches = 0;
  target_switches = 0;
}

TaskSequencer::TaskSequencer(const model::ArmKinematics& kinematics, const TaskParameters& parameters,
                             const model::HumanModel& human, std::shared_ptr<HandoverPlanner> handover)
    : kinematics_(kinematics),
      p_(parameters),
      pelvis_height_(human.pelvis_height()),
      human_body_(human.dimensions()),
      hand_radius_(human.compute(human.rest_posture()).capsule(model::HumanSegment::RightHand).radius),
      handover_(std::move(handover)) {
  if (!handover_) {
    own_robot_ = std::make_unique<model::RobotModel>(model::RobotModel::load_default());
    handover_ = std::make_shared<HandoverPlanner>(*own_robot_, kinematics_, SeparationMonitor(SeparationParameters{}),
                                                  p_.handover, human);
  }
  handover_->set_parameters(p_.handover);
}

TaskSequencer::~TaskSequencer() = default;

void TaskSequencer::reset() {
  task_ = Task{};
  pending_.reset();
  aborting_ = false;
  plan_result_.reset();
}

void TaskSequencer::update(const TaskInput& in, TaskOutput& out) {
  if (!in.facts || !in.joints) throw std::invalid_argument("TaskSequencer::update: TaskInput without facts or joints");
  if (in.tick && !in.tick->executive)
    throw std::invalid_argument("TaskSequencer::update: TaskInput::tick without the executive's output");
  in_ = &in;
  out_ = &out;
  out.clear();
  for (const auto& r : in.plan_results)
    if (r.request_id == task_.request_id) plan_result_ = r;
  if (in.failsafe) {
    // While a stream is silent the arm stops and the task waits; its timers skip the
    // stop, and a restarted planner is asked again.
    if (in.failsafe->resumed && task_.active()) task_.phase_start_s += in.failsafe->stopped_for_s;
    if (in.failsafe->planner_restarted && task_.active() && task_.phase == Phase::Planning) begin_step();
  }
  if (in.tick) {
    handle_command(*in.tick->executive);
    if (!aborting_ && !in.tick->hold) advance_task(in.tick->motion, in.tick->separation);
  }
  if (in.stepped) after_step(in.stepped->at_rest);
  in_ = nullptr;
  out_ = nullptr;
}

bool TaskSequencer::handover_approach() const {
  return task_.active() && !task_.in_tail() && handover(task_.state);
}

// --- facts about the task's targets -------------------------------------------

const msg::ObjectFacts* TaskSequencer::object(const std::string& id) const {
  for (const auto& o : in_->facts->objects)
    if (o.id == id) return &o;
  return nullptr;
}

const msg::TargetFacts* TaskSequencer::target(const std::string& id) const {
  const auto& targets = in_->facts->targets;
  for (const auto& t : targets)
    if (t.id == id) return &t;
  return targets.empty() ? nullptr : &targets.front();
}

const msg::HumanFacts* TaskSequencer::human(const std::string& id) const {
  for (const auto& h : in_->facts->humans)
    if (h.id == id) return &h;
  return nullptr;
}

// Either hand of `h` within grasped_distance_m of the end effector.
bool TaskSequencer::hand_at_object(const msg::HumanFacts* h) const {
  return h && (h->hands[0].distance_to_ee < p_.grasped_distance_m || h->hands[1].distance_to_ee < p_.grasped_distance_m);
}

// Whether a tracked person is within `d` of the robot (c_dist(h, r), the facts).
bool TaskSequencer::person_within(double d) const {
  const auto& humans = in_->facts->humans;
  return std::any_of(humans.begin(), humans.end(),
                     [&](const msg::HumanFacts& h) { return h.tracked && h.distance_human_robot < d; });
}

// The point a GIVE or RECEIVE follows: the handover point or the offered object.
std::optional<Eigen::Vector3d> TaskSequencer::follow_point() const {
  if (task_.state == msg::ExecutiveState::Give) {
    // The handover point moves with the person (planned relative to the pelvis).
    if (const auto* h = human(task_.human)) return to_eigen(h->pelvis) + task_.handover_offset;
    return std::nullopt;
  }
  if (task_.state == msg::ExecutiveState::Receive) {
    if (const auto* o = object(task_.object); o && o->holder != "robot") return to_eigen(o->pose.position);
  }
  return std::nullopt;
}

// Where the object PICK grasps goes next, for the planner to keep only the grasps
// that can put it there: the handover point when the pick is for a person (the
// executive names them), else the place target.
std::optional<Eigen::Isometry3d> TaskSequencer::next_pose_of_pick() const {
  if (const auto* h = task_.human.empty() ? nullptr : human(task_.human)) {
    if (const auto point = handover_->point(*h, HandoverPlanner::chosen_hand(*h, task_.hand))) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = *point;
      return pose;
    }
  }
  if (const auto* t = target(task_.object)) return geometry::to_eigen(t->pose);
  return std::nullopt;
}

// GIVE's way to the person: several handover poses where the chosen hand reaches
// comfortably and the arm may stop (handover_pose.hpp), each a goal.
void TaskSequencer::begin_give() {
  const auto& joints = *in_->joints;
  const auto* h = human(task_.human);
  if (!h) return fail_task("human '" + task_.human + "' is not seen");
  const auto* o = object(joints.gripper_holding ? joints.held_object : task_.object);
  if (!o) return fail_task("object '" + task_.object + "' is not seen");
  const JointVector q = to_eigen(in_->q_command);
  const int hand = HandoverPlanner::chosen_hand(*h, task_.hand);
  const Eigen::Isometry3d object_in_tcp = kinematics_.tcp_pose(q).inverse() * geometry::to_eigen(o->pose);
  const auto candidates = handover_->give(*h, hand, *o, object_in_tcp, q);
  if (candidates.empty()) {
    // The person is out of the arm's reach, or too near to stop beside (walking up):
    // try again every retry period; the executive aborts if they leave.
    task_.phase = Phase::Ready;
    task_.phase_start_s = in_->now_s;
    return;
  }
  std::vector<JointVector> goals;
  for (const auto& c : candidates) goals.push_back(c.q);
  const auto& best = candidates.front();
  char detail[200];
  std::snprintf(detail, sizeof detail,
                "%s hand, object at (%.2f, %.2f, %.2f), reach cost %.2f, separation %.2f m (S_p %.2f m), %zu goals",
                hand == 0 ? "left" : "right", best.point.x(), best.point.y(), best.point.z(), best.reach_cost,
                best.separation_m, best.protective_m, candidates.size());
  emit(msg::EventLevel::Info, "handover_pose", detail);
  task_.handover_offset = best.point - to_eigen(h->pelvis);
  task_.planned_hand_index = hand;
  request_plan(std::span<const JointVector>(goals), &best.tcp);
}

// The tcp pose of the current task's MovePose step `index`, or the reason there is none.
Result<Eigen::Isometry3d> TaskSequencer::pose_for_step(std::size_t index) const {
  // Count which MovePose of the task this is: 0, 1, 2 ...
  int nth = 0;
  for (std::size_t i = 0; i < index; ++i)
    if (task_.steps[i].kind == StepKind::MovePose) ++nth;
  const auto tcp = kinematics_.tcp_pose(to_eigen(in_->q_command));
  switch (task_.state) {
    case msg::ExecutiveState::Pick:
    case msg::ExecutiveState::Receive: {
      const auto* o = object(task_.object);
      if (nth <= 1 && !o) return Error{"object '" + task_.object + "' is not seen"};
      if (task_.state == msg::ExecutiveState::Receive && nth >= 1) {
        // Back toward the robot and a little up, the grasp kept: away from the hand.
        Eigen::Vector3d back(-tcp.translation().x(), -tcp.translation().y(), 0.0);
        back = back.norm() > 1e-6 ? back.normalized() : Eigen::Vector3d(-1, 0, 0);
        Eigen::Isometry3d pose = tcp;
        pose.translation() += back * p_.receive_retreat_m + Eigen::Vector3d(0, 0, 0.05);
        return pose;
      }
      if (nth >= 2) {  // lift straight up from where the tcp is, the grasp kept
        Eigen::Isometry3d up = tcp;
        up.translation().z() += p_.lift_height_m;
        return up;
      }
      if (task_.state == msg::ExecutiveState::Receive || nth == 0) {
        // begin_step asks receive_pose() itself; PICK's pre-grasp is the planner's.
        return Error{nth == 0 ? "the pre-grasp is the planner's" : "no pre-receive pose"};
      }
      // From the pre-grasp the planner chose, straight along its approach (the tcp's z).
      Eigen::Isometry3d grasp = tcp;
      grasp.translation() += tcp.linear().col(2) * p_.pre_grasp_height_m;
      return grasp;
    }
    case msg::ExecutiveState::Place: {
      if (nth == 0) return Error{"the pre-place pose is the planner's"};
      // From the pre-place pose the planner chose, straight down to the release, and
      // back up after it, the grasp kept. A descent whose goal collides (the object
      // sits lower in the gripper than when the place pose was chosen) is planned
      // again shorter, by an equal share each time, over the plan retries.
      Eigen::Isometry3d pose = tcp;
      const double share = 1.0 - static_cast<double>(std::min(task_.step_plan_failures, p_.plan_retries)) /
                                     static_cast<double>(p_.plan_retries + 1);
      pose.translation().z() += nth == 1 ? -p_.above_place_m * share : p_.above_place_m;
      return pose;
    }
    default: return Error{"no task"};
  }
}

// --- outputs ---------------------------------------------------------------------

void TaskSequencer::emit(msg::EventLevel level, const char* kind, std::string detail) {
  msg::Event e;
  e.stamp_ns = static_cast<std::int64_t>(in_->now_s * 1e9);
  e.source = "controller";
  e.level = level;
  e.kind = kind;
  e.detail = std::move(detail);
  out_->events.push_back(std::move(e));
}

void TaskSequencer::gripper(msg::GripperAction action) {
  msg::GripperCommand g;
  g.stamp_ns = static_cast<std::int64_t>(in_->now_s * 1e9);
  g.action = action;
  g.source = "controller";
  out_->gripper_commands.push_back(std::move(g));
}

// The executor forgets its trajectory and holds the commanded position.
void TaskSequencer::clear_executor() { out_->executor_commands.push_back({ExecutorCommand::Kind::Clear, {}}); }
void TaskSequencer::stop_executor_smoothly() {
  out_->executor_commands.push_back({ExecutorCommand::Kind::StopSmoothly, {}});
}

// --- starting, advancing and ending tasks ----------------------------------------

void TaskSequencer::handle_command(const ExecutiveOutput& e) {
  switch (e.command) {
    case Command::None: return;
    case Command::StartTask:
    case Command::Replan:
      if (e.command == Command::Replan && handover(e.state)) {
        // Only the hand changed: the task goes on with it (GIVE's way to the person
        // is planned again for that hand's reach, see advance_task).
        if (pending_ && pending_->state == e.state && pending_->human == e.human && pending_->object == e.object) {
          pending_->hand = e.hand;
          ++out_->target_switches;
          emit(msg::EventLevel::Info, "target_switch", std::string(e.reason_text()));
          return;
        }
        if (!pending_ && task_.active() && e.state == task_.state && e.human == task_.human &&
            e.object == task_.object) {
          task_.hand = e.hand;
          ++out_->target_switches;
          emit(msg::EventLevel::Info, "target_switch", std::string(e.reason_text()));
          return;
        }
      }
      if (e.command == Command::Replan) {
        // The same task for another object, human or hand is a target switch; a
        // switch of task or an abort-and-reselect is a task switch.
        const bool retarget = e.ended == TaskOutcome::Running;
        ++(retarget ? out_->target_switches : out_->task_switches);
        emit(msg::EventLevel::Info, retarget ? "target_switch" : "task_switch", std::string(e.reason_text()));
      }
      pending_ = e;
      // A tail (lift, retreat) finishes first; any other motion decelerates first.
      if (!task_.in_tail()) aborting_ = true;
      else yield_tail_to(e);
      return;
    case Command::Abort:
    case Command::Hold:
      emit(msg::EventLevel::Info, e.command == Command::Abort ? "abort" : "hold", std::string(e.reason_text()));
      pending_.reset();
      // Stop smoothly where we are; the executive selects again.
      if (!task_.in_tail()) {
        aborting_ = true;
        task_ = Task{};
      }
      return;
  }
}

void TaskSequencer::start_task(const ExecutiveOutput& e) {
  task_ = Task{};
  task_.state = e.state;
  task_.human = e.human;
  task_.object = e.object;
  task_.hand = e.hand;
  using K = StepKind;
  switch (e.state) {
    case msg::ExecutiveState::Pick:
      // From the close on the pick runs to its end: the executive sees the gripper
      // holding (PICK done) while the object still rests on the table.
      task_.steps = {{K::Open}, {K::MovePose}, {K::MovePose}, {K::Close, true}, {K::MovePose, true}, {K::MoveRest, true}};
      break;
    case msg::ExecutiveState::Place:
      // From the open on the place runs to its end: the executive sees the gripper
      // empty (PLACE done) while the gripper is still in the basket beside the object.
      task_.steps = {{K::MovePose}, {K::MovePose}, {K::Open, true}, {K::MovePose, true}, {K::MoveRest, true}};
      break;
    case msg::ExecutiveState::Give:
      // Once the hand holds the object the rest runs to its end: the executive sees
      // the gripper empty (GIVE no longer released) before the robot is done.
      task_.steps = {{K::MovePose}, {K::WaitGrasped}, {K::Open, true}, {K::WaitTaken, true}, {K::MoveRest, true}};
      // A hand already at the object (the person reached for it while the arm was
      // stopped on its way, e.g. by the separation monitor) is taking it: wait for
      // the grasp where the object is, as when the hand comes during the approach.
      if (hand_at_object(human(e.human))) task_.index = 1;
      break;
    case msg::ExecutiveState::Receive:
      // The second MovePose of PICK (down onto the object) is the human's here:
      // the robot presents its open gripper and waits until the object is in it.
      // From the close on the receive runs to its end: the executive sees the
      // gripper holding (RECEIVE no longer released) while the hand still holds it.
      task_.steps = {{K::Open}, {K::MovePose}, {K::WaitInGripper}, {K::Close, true}, {K::WaitReleased, true},
                     {K::MovePose, true}};
      break;
    default: task_.state = msg::ExecutiveState::Idle; return;
  }
  emit(msg::EventLevel::Info, "task_start",
       std::string(msg::state_name(e.state)) + " human=" + e.human + " object=" + e.object +
           (e.reason_text().empty() ? "" : " (" + std::string(e.reason_text()) + ")"));
  if (e.retry > 0)
    emit(msg::EventLevel::Info, "task_retry",
         std::string(msg::state_name(e.state)) + " human=" + e.human + " object=" + e.object + " after " +
             std::to_string(e.retry) + " failure" + (e.retry == 1 ? "" : "s"));
  begin_step();
}

// GIVE does not wait for PICK's retreat to the carry pose: the retreat would take
// the object away from the person who asked for it (and, with them standing at the
// table, the separation monitor holds it, with their hand reaching for the object).
// The pick is done once lifted; the arm stops and GIVE starts from there. A hand of
// that person already at the object during the lift is a take too (the monitor
// holds the arm while it is there, so the lift would never end). Returns whether it
// yielded (the pick is then completed and the arm decelerates).
bool TaskSequencer::yield_tail_to(const ExecutiveOutput& next) {
  if (!task_.active() || task_.state != msg::ExecutiveState::Pick || next.state != msg::ExecutiveState::Give ||
      !in_->joints->gripper_holding)
    return false;
  const StepKind kind = task_.steps[task_.index].kind;
  const bool taking = hand_at_object(human(next.human));
  if (kind != StepKind::MoveRest && !(kind == StepKind::MovePose && taking)) return false;
  out_->completed.push_back(std::string(msg::state_name(task_.state)) + " " + task_.object);
  emit(msg::EventLevel::Info, "task_done", out_->completed.back() + " (lifted; GIVE starts from here)");
  task_ = Task{};
  aborting_ = true;
  return true;
}

void TaskSequencer::fail_task(const std::string& why) {
  const std::string what = std::string(msg::state_name(task_.state)) + " " + task_.object + ": " + why;
  emit(msg::EventLevel::Error, "task_failed", what);
  out_->failures.push_back(what);
  out_->failed_tasks.push_back({task_.state, task_.human, task_.object, why});
  task_ = Task{};
}

void TaskSequencer::next_step() {
  ++task_.index;
  task_.step_plan_failures = 0;
  if (task_.index >= task_.steps.size()) {
    out_->completed.push_back(std::string(msg::state_name(task_.state)) + " " +
                              (handover(task_.state) ? task_.human : task_.object));
    emit(msg::EventLevel::Info, "task_done", out_->completed.back());
    task_ = Task{};
    return;
  }
  begin_step();
}

void TaskSequencer::request_plan(const JointVector& goal, const Eigen::Isometry3d* pose) {
  request_plan(std::span<const JointVector>(&goal, 1), pose);
}

void TaskSequencer::request_plan(std::span<const JointVector> goals, const Eigen::Isometry3d* pose) {
  const msg::SpatialFacts& facts = *in_->facts;
  const msg::JointState& joints = *in_->joints;
  msg::PlanRequest r;
  r.stamp_ns = static_cast<std::int64_t>(in_->now_s * 1e9);
  r.request_id = task_.request_id = next_request_id_++;
  const bool after_release = task_.steps[task_.index].tail &&
                             (task_.state == msg::ExecutiveState::Place || task_.state == msg::ExecutiveState::Give);
  r.task = after_release || task_.steps[task_.index].kind == StepKind::MoveRest ? msg::PlanTask::Retreat
                                                                                : plan_task(task_.state);
  r.start = in_->q_command;
  for (const auto& goal : goals) r.goals.push_back(to_msg(goal));
  if (pose) {
    r.target.position = {pose->translation().x(), pose->translation().y(), pose->translation().z()};
    const Eigen::Quaterniond q(pose->linear());
    r.target.orientation = {q.x(), q.y(), q.z(), q.w()};
  }
  r.object = joints.gripper_holding ? joints.held_object : after_release ? last_released_ : task_.object;
  r.human = task_.human;
  r.humans = facts.humans;
  r.use_cost = false;
  for (const auto& h : facts.humans)
    if (h.tracked && h.distance_robot_pelvis <= p_.interaction_max_m) r.use_cost = true;
  plan_result_.reset();
  out_->plan_requests.push_back(std::move(r));
  task_.phase = Phase::Planning;
  task_.phase_start_s = in_->now_s;
  if (const auto point = follow_point()) task_.planned_hand = *point;
}

void TaskSequencer::begin_step() {
  const Step& step = task_.steps[task_.index];
  const auto& joints = *in_->joints;
  task_.phase_start_s = in_->now_s;
  switch (step.kind) {
    case StepKind::MoveRest:
      request_plan(kinematics_.rest_posture(), nullptr);
      return;
    case StepKind::MovePose: {
      if (task_.state == msg::ExecutiveState::Receive && !step.tail) {
        const auto* o = object(task_.object);
        if (!o) return fail_task("object '" + task_.object + "' is not seen");
        const auto* person = human(task_.human);
        const bool standing = person && to_eigen(person->pelvis_velocity).norm() < p_.receive_standing_mps;
        const auto present =
            standing ? receive_pose(*o, *person, p_, human_body_, hand_radius_, handover_->protective_distance(), kinematics_,
                                   to_eigen(in_->q_command))
                     : std::nullopt;
        if (!present) {
          // No pose yet outside the protective distance and within both arms' reach
          // (the person is walking up): try again every retry period; the executive
          // aborts if the person leaves or stops offering.
          task_.phase = Phase::Ready;
          task_.phase_start_s = in_->now_s;
          return;
        }
        char detail[160];
        std::snprintf(detail, sizeof detail, "pre-receive tcp (%.2f, %.2f, %.2f), hand clearance %.2f m",
                      present->pose.translation().x(), present->pose.translation().y(),
                      present->pose.translation().z(), present->clearance);
        emit(msg::EventLevel::Info, "receive_pose", detail);
        request_plan(present->q, &present->pose);
        return;
      }
      if (task_.state == msg::ExecutiveState::Give && !step.tail) return begin_give();
      const bool first_move = std::none_of(task_.steps.begin(), task_.steps.begin() + static_cast<std::ptrdiff_t>(task_.index),
                                           [](const Step& s) { return s.kind == StepKind::MovePose; });
      if (first_move && task_.state == msg::ExecutiveState::Pick) {
        // The planner chooses the grasp (task_goals.hpp): the request names the object
        // and where it goes next.
        if (!object(task_.object)) return fail_task("object '" + task_.object + "' is not seen");
        const auto next = next_pose_of_pick();
        request_plan(std::span<const JointVector>(), next ? &*next : nullptr);
        return;
      }
      if (first_move && task_.state == msg::ExecutiveState::Place) {
        // The planner chooses the place pose inside the target, or on the table.
        const auto* t = target(task_.object);
        if (!t) return fail_task("no place target");
        const Eigen::Isometry3d at = geometry::to_eigen(t->pose);
        request_plan(std::span<const JointVector>(), &at);
        return;
      }
      const auto pose = pose_for_step(task_.index);
      if (!pose) return fail_task(pose.message());
      const auto options = ik_options();
      // After a failed plan (e.g. a goal that collides), the IK is seeded from the rest
      // posture: a task begun away from rest (rest_skipped) may otherwise land on an
      // arm configuration that reaches the pose through the basket or the table.
      const bool descent = task_.state == msg::ExecutiveState::Place && !step.tail;  // from the planner's pre-place
      const JointVector seed =
          task_.step_plan_failures > 0 && !descent ? kinematics_.rest_posture() : to_eigen(in_->q_command);
      auto ik = kinematics_.solve_pose(*pose, seed, options);
      if (!ik.converged && task_.step_plan_failures > 0) ik = kinematics_.solve_pose(*pose, to_eigen(in_->q_command), options);
      if (!ik.converged && handover(task_.state) && !step.tail) {
        // The hand is still out of the arm's reach (the human is walking up): wait
        // for it, trying again every retry period; the executive aborts if the
        // human leaves.
        task_.phase = Phase::Ready;
        task_.phase_start_s = in_->now_s;
        return;
      }
      if (!ik.converged) {
        char buffer[160];
        std::snprintf(buffer, sizeof buffer, "no IK for the tcp at (%.2f, %.2f, %.2f): error %.3f m",
                      pose->translation().x(), pose->translation().y(), pose->translation().z(), ik.position_error);
        return fail_task(buffer);
      }
      request_plan(ik.q, &*pose);
      return;
    }
    case StepKind::Open:
    case StepKind::Close: {
      if (step.kind == StepKind::Open && joints.gripper_holding) last_released_ = joints.held_object;
      gripper(step.kind == StepKind::Open ? msg::GripperAction::Open : msg::GripperAction::Close);
      task_.phase = Phase::Gripper;
      return;
    }
    case StepKind::WaitGrasped:
    case StepKind::WaitReleased:
    case StepKind::WaitTaken:
    case StepKind::WaitInGripper:
      task_.phase = Phase::Waiting;
      task_.grasped_since_s = -1;
      return;
  }
}

// Called every attention tick while a task runs.
void TaskSequencer::advance_task(const ExecutorOutput& motion, const TaskSeparation& separation) {
  if (!task_.active()) return;
  const Step& step = task_.steps[task_.index];
  const auto& joints = *in_->joints;
  const double now_s = in_->now_s;
  const double elapsed = now_s - task_.phase_start_s;
  switch (task_.phase) {
    case Phase::Ready:
      if (elapsed >= p_.retry_period_s) begin_step();
      return;
    case Phase::Planning:
      if (plan_result_) {
        const auto r = *plan_result_;
        plan_result_.reset();
        if (r.status != msg::PlanStatus::Ok) {
          emit(msg::EventLevel::Warning, "plan_failed",
               std::string(msg::state_name(task_.state)) + " step " + std::to_string(task_.index) + ": " + r.reason);
          const bool with_human = handover(task_.state);
          // Any task: a start that collides because a person touches the arm (a hand
          // reaching for the object PICK has just lifted, heed eval paper p3-give-t3)
          // is waited out the same way; the person draws back, or GIVE takes over.
          const bool person_at_arm = r.status == msg::PlanStatus::StartInCollision && person_within(p_.person_at_arm_m);
          if ((with_human || person_at_arm) && task_.plan_failures < p_.handover_plan_retries) {
            // Next to a person the start or the goal may touch their hand for a
            // moment (a hand that has just taken or given the object): wait for it
            // to draw back, then plan again.
            ++task_.plan_failures;
            ++task_.step_plan_failures;
            emit(msg::EventLevel::Info, "plan_retry",
                 std::string(msg::state_name(task_.state)) + " step " + std::to_string(task_.index) +
                     ": waiting a retry period (a person at the arm or the handover): " + r.reason);
            task_.phase = Phase::Ready;
            task_.phase_start_s = now_s;
            return;
          }
          ++task_.step_plan_failures;
          if (++task_.plan_failures > p_.plan_retries + (with_human || person_at_arm ? p_.handover_plan_retries : 0))
            return fail_task("planning failed: " + r.reason);
          emit(msg::EventLevel::Info, "plan_retry",
               std::string(msg::state_name(task_.state)) + " step " + std::to_string(task_.index) + ": the next candidate, " +
                   std::to_string(task_.plan_failures) + " of " + std::to_string(p_.plan_retries) + ": " + r.reason);
          begin_step();  // try again from where we are, with the next candidate
          return;
        }
        // A start that collided is left along the way out of contact (the planner's
        // note says how deep it was): a recovery, logged as such.
        if (!r.reason.empty()) emit(msg::EventLevel::Info, "start_escape", r.reason);
        if (r.trajectory.size() == 1) {
          // The arm is at the goal already (a step tried again from where the last
          // attempt left it): nothing to move, the step is done.
          next_step();
          return;
        }
        auto trajectory = SampledTrajectory::from_points(r.trajectory);
        if (!trajectory) return fail_task("planner returned a bad trajectory: " + trajectory.message());
        {
          char detail[160];
          std::snprintf(detail, sizeof detail, "%s step %zu: %.2f s trajectory, planned in %.3f s",
                        msg::state_name(task_.state).data(), task_.index, r.duration_s, r.planning_time_s);
          emit(msg::EventLevel::Info, "plan", detail);
        }
        out_->executor_commands.push_back({ExecutorCommand::Kind::Load, std::move(*trajectory)});
        task_.phase = Phase::Moving;
        task_.phase_start_s = now_s;
      } else if (elapsed > p_.planner_timeout_s + p_.planner_grace_s) {
        fail_task("the planner did not answer within " + std::to_string(p_.planner_timeout_s + p_.planner_grace_s) +
                  " s");
      }
      return;
    case Phase::Moving: {
      const Eigen::Vector3d tcp = kinematics_.tcp_pose(to_eigen(in_->q_command)).translation();
      // GIVE and RECEIVE follow the hand: a hand that moved replans the approach.
      if (!step.tail && task_.state == msg::ExecutiveState::Give) {
        // The person reached for the object before the arm arrived (the monitor
        // slows the last centimetres, and stops the arm for a hand that comes
        // close): it is presented where it is.
        if (hand_at_object(human(task_.human))) {
          stop_executor_smoothly();  // the arm moves: it comes to rest within its limits
          next_step();
          return;
        }
      }
      if (!step.tail && task_.state == msg::ExecutiveState::Receive) {
        // The person brings the object to the gripper before the arm stopped (the
        // monitor slows the last centimetres): it is presented where it is.
        if (const auto* o = object(task_.object)) {
          if ((grasp_point(*o, p_) - tcp).norm() < p_.receive_arrived_m) {
            stop_executor_smoothly();  // the arm moves: it comes to rest within its limits
            next_step();
            return;
          }
        }
      }
      if (!step.tail && task_.state == msg::ExecutiveState::Give && task_.hand >= 0 &&
          task_.planned_hand_index >= 0 && task_.hand != task_.planned_hand_index) {
        // The executive chose the other hand: the handover point is that arm's.
        aborting_ = true;
        restart_step_ = true;
        return;
      }
      if (!step.tail && handover(task_.state)) {
        const auto point = follow_point();
        // RECEIVE: an object coming toward the gripper is the person handing it over.
        const bool coming = point && task_.state == msg::ExecutiveState::Receive &&
                            (task_.planned_hand - tcp).norm() - (*point - tcp).norm() >
                                0.7 * (*point - task_.planned_hand).norm();
        if (point && !coming && (*point - task_.planned_hand).norm() > p_.follow_threshold_m) {
          aborting_ = true;  // decelerate along the path, then plan again to the hand
          restart_step_ = true;
          return;
        }
      }
      if (step.kind == StepKind::MoveRest && separation.demand && !separation.retreating && motion.at_rest &&
          now_s - separation.demand_since_s >= p_.rest_blocked_s * (1 + task_.rest_replans)) {
        // A person stands in the way to rest: the monitor holds the arm, and no motion
        // along the path is away from them. Plan the way to rest again from here (the
        // planner's human cost sees where they stand now), a few times; then, if the
        // executive has chosen the next task, the rest pose is not needed: the task
        // ends here (MoveRest is every task's last step) and the next one plans from
        // where the arm stands.
        if (task_.rest_replans < p_.max_rest_replans) {
          ++task_.rest_replans;
          emit(msg::EventLevel::Info, "rest_replan", "a person blocks the way to rest");
          clear_executor();
          begin_step();
          return;
        }
        if (pending_) {
          emit(msg::EventLevel::Info, "rest_skipped",
               "a person blocks the way to rest; " + std::string(msg::state_name(pending_->state)) + " follows");
          clear_executor();
          next_step();
          return;
        }
      }
      if (motion.finished) {
        clear_executor();
        next_step();
      }
      return;
    }
    case Phase::Gripper: {
      const bool want_holding = step.kind == StepKind::Close;
      if (step.kind == StepKind::Close && task_.state == msg::ExecutiveState::Receive) {
        next_step();  // RECEIVE: closed around the object; WaitReleased checks the hand
        return;
      }
      if (joints.gripper_holding == want_holding) {
        const bool releasing = task_.state == msg::ExecutiveState::Place || task_.state == msg::ExecutiveState::Give;
        if (want_holding || releasing)
          emit(msg::EventLevel::Info, want_holding ? "grasp" : "release", want_holding ? joints.held_object : task_.object);
        next_step();
      } else if (elapsed > p_.gripper_timeout_s) {
        fail_task(want_holding ? "the gripper closed on nothing" : "the object did not leave the gripper");
      }
      return;
    }
    case Phase::Waiting: {
      if (step.kind == StepKind::WaitGrasped) {
        // Either hand of the human may take it (the executive's choice of hand is
        // where the robot looked; the human decides).
        if (hand_at_object(human(task_.human))) {
          if (task_.grasped_since_s < 0) task_.grasped_since_s = now_s;
          if (now_s - task_.grasped_since_s >= p_.grasped_time_s) next_step();
        } else {
          task_.grasped_since_s = -1;
        }
      } else if (step.kind == StepKind::WaitInGripper) {
        // The object within grasp tolerance of the open gripper and kept there for
        // in_gripper_dwell_s (the person has stopped moving it): close.
        const auto* o = object(task_.object);
        const bool open = joints.gripper_opening >= p_.open_gripper_m;
        bool in = false;
        if (o && open) {
          const Eigen::Vector3d tcp = kinematics_.tcp_pose(to_eigen(in_->q_command)).translation();
          in = (grasp_point(*o, p_) - tcp).norm() < p_.in_gripper_tolerance_m;
        }
        if (!in) {
          task_.grasped_since_s = -1;
        } else {
          if (task_.grasped_since_s < 0) task_.grasped_since_s = now_s;
          if (now_s - task_.grasped_since_s >= p_.in_gripper_dwell_s) next_step();
        }
      } else if (step.kind == StepKind::WaitTaken) {
        if (!joints.gripper_holding) next_step();
      } else if (step.kind == StepKind::WaitReleased) {
        const auto* o = object(task_.object);
        const bool ours = joints.gripper_holding && (!o || o->holder == "robot" || o->holder.empty());
        if (ours) {
          emit(msg::EventLevel::Info, "grasp", task_.object);
          next_step();
        } else if (!joints.gripper_holding && elapsed > p_.gripper_timeout_s) {
          // Closed beside the object: open again and wait for it (a few times).
          if (++task_.plan_failures > p_.max_missed_grasps) return fail_task("the gripper closed on nothing");
          emit(msg::EventLevel::Warning, "grasp_missed", task_.object);
          gripper(msg::GripperAction::Open);
          for (std::size_t i = 0; i < task_.steps.size(); ++i)
            if (task_.steps[i].kind == StepKind::WaitInGripper) task_.index = i;
          task_.phase = Phase::Waiting;
          task_.phase_start_s = now_s;
          task_.grasped_since_s = -1;
          return;
        }
      }
      if (task_.active() && task_.phase == Phase::Waiting && elapsed > p_.handover_timeout_s)
        fail_task("the human did not complete the handover within " + std::to_string(p_.handover_timeout_s) + " s");
      return;
    }
  }
}

// After the executor's step: a deceleration that reached rest starts what the
// executive chose (or plans the current step again); a finished tail starts it too.
void TaskSequencer::after_step(bool at_rest) {
  if (aborting_ && at_rest) {
    aborting_ = false;
    clear_executor();
    if (restart_step_ && !pending_ && task_.active()) {
      restart_step_ = false;
      begin_step();
    } else if (pending_) {
      restart_step_ = false;
      const auto next = *pending_;
      pending_.reset();
      start_task(next);
    }
  } else if (pending_ && !task_.active() && !aborting_) {
    const auto next = *pending_;  // the tail finished: start what the executive chose
    pending_.reset();
    start_task(next);
  } else if (pending_ && task_.active() && !task_.in_tail() && !aborting_) {
    aborting_ = true;
  } else if (pending_ && task_.in_tail() && !aborting_) {
    yield_tail_to(*pending_);
  }
}

}  // namespace heed::controller

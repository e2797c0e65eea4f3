// The task sequencer alone, phase by phase (task_sequencer.hpp): a scripted cell
// drives it tick by tick, with no transport, and the tests assert on what it asks
// for (plan targets, gripper commands, events) and when.
//
// Each scenario is a function of the parameters that returns the failed
// expectations (empty: the behaviour is as specified at the default parameters).
// The phase tests run them with the defaults of config/heed.json. The sensitivity
// test shifts every registered task.* parameter by -20 % and by +20 % (an integer by
// at least 1) and checks that some scenario's expectations then fail.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <type_traits>
#include <string>
#include <vector>

#include "heed/controller/handover_pose.hpp"
#include "heed/controller/task_geometry.hpp"
#include "heed/controller/task_sequencer.hpp"
#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"

namespace heed::controller {
namespace {

using geometry::to_eigen;

const model::ArmKinematics& kinematics() {
  static const model::RobotModel robot = model::RobotModel::load_default();
  static const model::ArmKinematics kin(robot);
  return kin;
}

// GIVE's handover poses from the human reach grid, built once coarse (10 cm) in a
// temporary folder: the cost the controller node gives the sequencer.
std::shared_ptr<HandoverPlanner> handover_planner(const TaskParameters& p) {
  static const model::RobotModel robot = model::RobotModel::load_default();
  static const std::shared_ptr<const perception::Costmaps> maps = [] {
    auto c = config::Config::load_default();
    EXPECT_TRUE(c.set("costmap.grid.resolution_m=0.1").ok());
    EXPECT_TRUE(c.set("costmap.grid.cache_dir=" +
                       (std::filesystem::temp_directory_path() / "heed_task_sequencer_test").string()).ok());
    perception::LoadOptions o;
    o.write_files = false;
    auto loaded = perception::Costmaps::load(c, o);
    EXPECT_TRUE(loaded.costmaps) << loaded.message;
    return std::shared_ptr<const perception::Costmaps>(std::move(loaded.costmaps));
  }();
  return std::make_shared<HandoverPlanner>(robot, kinematics(), SeparationMonitor(SeparationParameters{}), p.handover,
                                           model::HumanModel(), maps);
}

constexpr double kTick = 0.01;
constexpr double kMotionS = 0.3;  // every planned motion takes this long
constexpr double kFloorZ = -0.72;

// A cell for the sequencer: the planner answers each request on the next tick (Ok, a
// kMotionS straight joint motion, unless `plan_statuses` says otherwise; a PICK or
// PLACE without goals, whose goals the planner's grasp and place planners would
// choose, goes to a stand-in: PICK's pre-grasp 12 cm above the grasp point of a
// top-down grasp, PLACE's pre-place 25 cm above the target with the tcp's present
// orientation); the arm is at
// its goal kMotionS after the load and stops at once when the sequencer decelerates;
// the gripper holds the nearest object within 5 cm of the tcp 0.05 s after a Close,
// and lets go on an Open.
class Cell {
 public:
  explicit Cell(const TaskParameters& p) : tasks(kinematics(), p, model::HumanModel(), handover_planner(p)) {
    const auto rest = kinematics().rest_posture();
    for (int i = 0; i < 7; ++i) q[static_cast<std::size_t>(i)] = rest[i];
    joints.position = q;
    joints.gripper_opening = 0.1;
  }

  TaskSequencer tasks;
  msg::SpatialFacts facts;
  msg::JointState joints;
  msg::ArmVector q{};
  double now = 0;
  ExecutiveOutput executive;              // said on the next tick (a command only once)
  std::vector<msg::PlanStatus> plan_statuses;  // the next answers (then Ok)
  bool planner_answers = true;
  bool gripper_works = true;
  double open_width = 0.1;                // the opening an Open reaches
  TaskSeparation separation;              // the separation monitor's state, as the test sets it
  int clears_while_moving = 0;            // the sequencer stopped a motion before its end
  int hard_clears_while_moving = 0;       // ... by a Clear, which zeroes the velocity at once (never allowed)
  std::function<void(Cell&)> script;      // moves the world before each tick

  struct Plan {
    double t;
    msg::PlanTask task;
    Eigen::Vector3d target;
    bool has_target;
    Eigen::Vector3d approach;  // the target's tcp z axis
    std::size_t goals;         // how many goal configurations
    std::string object;
  };
  std::vector<Plan> plans;
  std::vector<std::pair<double, msg::GripperAction>> gripper;
  std::vector<msg::Event> events;
  std::vector<TaskFailure> failed;  // the failures the owner tells the executive of

  Eigen::Vector3d tcp() const { return kinematics().tcp_pose(to_eigen(q)).translation(); }

  void command(Command c, msg::ExecutiveState state, std::string human, std::string object) {
    executive.command = c;
    executive.state = state;
    executive.human = std::move(human);
    executive.object = std::move(object);
  }

  msg::ObjectFacts* object(const std::string& id) {
    for (auto& o : facts.objects)
      if (o.id == id) return &o;
    return nullptr;
  }

  void run_until(double t_end) {
    while (now < t_end - 1e-9) tick();
  }
  // Runs until the event `kind` (true) or t_end (false).
  bool run_until_event(const std::string& kind, double t_end) {
    const std::size_t seen = events.size();
    while (now < t_end - 1e-9) {
      tick();
      for (std::size_t i = seen; i < events.size(); ++i)
        if (events[i].kind == kind) return true;
    }
    return false;
  }

  double event_time(const std::string& kind, int nth = 0) const {
    for (const auto& e : events)
      if (e.kind == kind && nth-- == 0) return static_cast<double>(e.stamp_ns) * 1e-9;
    return -1;
  }
  int count(const std::string& kind) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == kind;
    return n;
  }

  void tick() {
    now += kTick;
    if (script) script(*this);
    if (moving_ && separation.demand) arrive_s_ += kTick;  // the monitor holds the arm
    if (moving_ && now >= arrive_s_ - 1e-9) {
      q = goal_;
      moving_ = false;
      finished_ = true;
    }
    if (closing_s_ >= 0 && now - closing_s_ >= 0.05 - 1e-9) {
      closing_s_ = -1;
      for (auto& o : facts.objects)
        if (gripper_works && (to_eigen(o.pose.position) + Eigen::Vector3d(0, 0, 0.02) - tcp()).norm() < 0.05) {
          joints.gripper_holding = true;
          joints.held_object = o.id;
          o.holder = "robot";
        }
    }
    joints.position = q;
    if (joints.gripper_holding)
      if (auto* o = object(joints.held_object)) {
        const Eigen::Vector3d c = tcp() - Eigen::Vector3d(0, 0, 0.02);
        o->pose.position = {c.x(), c.y(), c.z()};
      }
    const Eigen::Vector3d ee = tcp();
    facts.end_effector = {ee.x(), ee.y(), ee.z()};
    for (auto& h : facts.humans)
      for (auto& hand : h.hands) hand.distance_to_ee = (to_eigen(hand.position) - ee).norm();

    TaskInput in;
    in.now_s = now;
    in.facts = &facts;
    in.joints = &joints;
    in.q_command = q;
    in.plan_results = answers_;
    TaskInput::Tick t;
    t.executive = &executive;
    t.motion.at_rest = !moving_ || separation.demand;
    t.separation = separation;
    t.motion.finished = finished_;
    in.tick = t;
    tasks.update(in, out_);
    answers_.clear();
    take(out_);
    executive.command = Command::None;

    if (tasks.aborting()) moving_ = false;  // a deceleration to rest, at once
    TaskInput after;
    after.now_s = now;
    after.facts = &facts;
    after.joints = &joints;
    after.q_command = q;
    after.stepped = TaskInput::Stepped{!moving_};
    tasks.update(after, out_);
    take(out_);
  }

 private:
  // The grasp or place planner's stand-in (see the top of the class).
  std::optional<msg::ArmVector> planner_stand_in(const msg::PlanRequest& r) {
    model::IkOptions options;
    options.position_tolerance = 1e-3;
    options.orientation_tolerance = 1e-2;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    if (r.task == msg::PlanTask::Pick) {
      const auto* o = object(r.object);
      if (!o) return std::nullopt;
      pose = top_down_pose(to_eigen(o->pose.position) + Eigen::Vector3d(0, 0, 0.02 + 0.12));
    } else {
      pose = kinematics().tcp_pose(to_eigen(r.start));
      pose.translation() = to_eigen(r.target.position) + Eigen::Vector3d(0, 0, 0.25);
    }
    const auto ik = kinematics().solve_pose(pose, to_eigen(r.start), options);
    if (!ik.converged) return std::nullopt;
    return geometry::to_msg(ik.q);
  }
  static Eigen::Isometry3d top_down_pose(const Eigen::Vector3d& at) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    pose.translation() = at;
    return pose;
  }

  void take(TaskOutput& out) {
    for (const auto& e : out.events) events.push_back(e);
    for (const auto& t : out.failed_tasks) failed.push_back(t);
    for (const auto& g : out.gripper_commands) {
      gripper.emplace_back(now, g.action);
      if (g.action == msg::GripperAction::Close) {
        closing_s_ = now;
        joints.gripper_opening = 0.0;
      } else {
        closing_s_ = -1;
        joints.gripper_opening = open_width;
        if (joints.gripper_holding)
          if (auto* o = object(joints.held_object)) o->holder = "";
        joints.gripper_holding = false;
        joints.held_object.clear();
      }
    }
    for (const auto& r : out.plan_requests) {
      const auto& p = r.target.position;
      const auto& o = r.target.orientation;
      const Eigen::Vector3d approach = Eigen::Quaterniond(o[3], o[0], o[1], o[2]).toRotationMatrix().col(2);
      plans.push_back({now, r.task, Eigen::Vector3d(p[0], p[1], p[2]), r.task != msg::PlanTask::Retreat || p[2] != 0.0,
                       approach, r.goals.size(), r.object});
      if (!planner_answers) continue;
      msg::PlanResult result;
      result.request_id = r.request_id;
      if (!plan_statuses.empty()) {
        result.status = plan_statuses.front();
        plan_statuses.erase(plan_statuses.begin());
        result.reason = "scripted";
        answers_.push_back(result);
        continue;
      }
      msg::ArmVector goal = r.goals.empty() ? r.start : r.goals[0];
      if (r.goals.empty()) {
        const auto stand_in = planner_stand_in(r);
        if (!stand_in) {
          result.status = msg::PlanStatus::NoIk;
          result.reason = "stand-in: no IK";
          answers_.push_back(result);
          continue;
        }
        goal = *stand_in;
      }
      for (int i = 0; i <= 1; ++i) {
        msg::TrajectoryPoint point;
        point.time = i * kMotionS;
        point.position = i == 0 ? r.start : goal;
        result.trajectory.push_back(point);
      }
      result.duration_s = kMotionS;
      answers_.push_back(result);
    }
    for (const auto& c : out.executor_commands) {
      if (c.kind == ExecutorCommand::Kind::Load) {
        moving_ = true;
        finished_ = false;
        goal_ = c.trajectory.back().position;
        arrive_s_ = now + c.trajectory.duration();
      } else {
        clears_while_moving += moving_;
        if (c.kind == ExecutorCommand::Kind::Clear) hard_clears_while_moving += moving_;
        moving_ = false;
        finished_ = false;
      }
    }
  }

  TaskOutput out_;
  std::vector<msg::PlanResult> answers_;
  bool moving_ = false, finished_ = false;
  msg::ArmVector goal_{};
  double arrive_s_ = 0, closing_s_ = -1;
};

// A 5 × 5 × 10 cm box.
msg::ObjectFacts box(const Eigen::Vector3d& at) {
  msg::ObjectFacts o;
  o.id = "box1";
  o.visible = true;
  o.pose.position = {at.x(), at.y(), at.z()};
  o.shape = msg::ObjectShape::Box;
  o.size = {0.05, 0.05, 0.1};
  return o;
}

msg::TargetFacts basket() {
  msg::TargetFacts t;
  t.id = "basket";
  t.pose.position = {0.0, 0.5, 0.1};
  return t;
}

// A person standing on the floor with the pelvis at (x, y), hands down at the sides.
msg::HumanFacts person(double x, double y) {
  msg::HumanFacts h;
  h.id = "bob";
  h.tracked = true;
  const double z = kFloorZ + model::HumanModel().pelvis_height();
  h.pelvis = {x, y, z};
  h.distance_human_robot = std::hypot(x, y);
  h.distance_robot_pelvis = std::hypot(x, y);
  const Eigen::Vector3d gaze = Eigen::Vector3d(-x, -y, -0.5).normalized();  // at the robot
  h.gaze = {gaze.x(), gaze.y(), gaze.z()};
  h.hands[0].position = {x, y + 0.2, z - 0.1};
  h.hands[1].position = {x, y - 0.2, z - 0.1};
  return h;
}

// Failed expectations, each naming what was expected and what happened.
using Failures = std::vector<std::string>;

void expect_near(Failures& f, const std::string& what, double got, double want, double tolerance) {
  if (!(std::abs(got - want) <= tolerance)) {
    std::ostringstream s;
    s << what << ": got " << got << ", expected " << want << " +- " << tolerance;
    f.push_back(s.str());
  }
}
void expect_true(Failures& f, const std::string& what, bool ok) {
  if (!ok) f.push_back(what);
}

// --- the scenarios ------------------------------------------------------------------

const Eigen::Vector3d kBoxAt(0.45, -0.2, 0.05);

// PICK: open, pre-grasp (the planner's), along the approach, close, lift, rest.
Failures pick_runs_its_steps(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.facts.targets.push_back(basket());
  cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  expect_true(f, "pick completes", cell.run_until_event("task_done", 10.0));
  expect_true(f, "four plans (pre-grasp, down, lift, rest)", cell.plans.size() == 4);
  expect_true(f, "open then close", cell.gripper.size() == 2 && cell.gripper[0].second == msg::GripperAction::Open &&
                                        cell.gripper[1].second == msg::GripperAction::Close);
  if (f.size() > 1) return f;
  // The open gripper holds nothing: the first plan follows the Open on the next tick.
  expect_near(f, "first plan after the open (s)", cell.plans[0].t - cell.gripper[0].first, 0.01, 0.005);
  // The pre-grasp is the planner's: the request names the object and where it goes
  // next (the place target), with no goals. The stand-in's pre-grasp is 19 cm up; the
  // grasp 12 cm further along the approach (down), the lift 15 cm above it.
  expect_true(f, "the pre-grasp request names box1, no goals", cell.plans[0].object == "box1" && cell.plans[0].goals == 0);
  expect_near(f, "next pose: the basket's x", cell.plans[0].target.x(), 0.0, 1e-9);
  expect_near(f, "next pose: the basket's y", cell.plans[0].target.y(), 0.5, 1e-9);
  expect_near(f, "grasp z", cell.plans[1].target.z(), 0.07, 0.002);
  expect_near(f, "grasp x", cell.plans[1].target.x(), 0.45, 0.002);
  expect_near(f, "lift z", cell.plans[2].target.z(), 0.22, 0.004);
  expect_near(f, "the lift keeps the approach", cell.plans[2].approach.z(), -1.0, 1e-3);
  expect_true(f, "the lift is a Pick, the last plan the way to rest",
              cell.plans[2].task == msg::PlanTask::Pick && cell.plans[3].task == msg::PlanTask::Retreat);
  return f;
}

// PICK whose close catches nothing fails after the gripper timeout (2.5 s), and says
// which triple failed; the sequencer gives nothing up for good: each start the
// executive commands is tried (the executive's recovery decides when, task_recovery.hpp).
Failures pick_missing_the_object_is_given_up(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.gripper_works = false;
  cell.facts.objects.push_back(box(kBoxAt));
  std::vector<double> failed_after_close;
  for (int attempt = 0; attempt < 5; ++attempt) {
    cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
    const std::size_t closes = cell.gripper.size();
    const bool failed = cell.run_until_event("task_failed", cell.now + 10.0);
    if (!failed) break;
    for (std::size_t i = closes; i < cell.gripper.size(); ++i)
      if (cell.gripper[i].second == msg::GripperAction::Close)
        failed_after_close.push_back(cell.event_time("task_failed", attempt) - cell.gripper[i].first);
  }
  expect_true(f, "five attempts, five failures (task_start count " + std::to_string(cell.count("task_start")) + ")",
              cell.count("task_start") == 5 && cell.count("task_failed") == 5);
  expect_true(f, "each failure names its triple and reason",
              cell.failed.size() == 5 && std::all_of(cell.failed.begin(), cell.failed.end(), [](const TaskFailure& t) {
                return t.state == msg::ExecutiveState::Pick && t.object == "box1" &&
                       t.reason == "the gripper closed on nothing";
              }));
  expect_true(f, "each attempt closes once", failed_after_close.size() == 5);
  for (const double d : failed_after_close) expect_near(f, "failure after the close (s)", d, 2.51, 0.005);
  return f;
}

// A failed plan is planned again from where the arm is, twice, then the task fails.
Failures pick_fails_after_plan_retries(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.plan_statuses.assign(10, msg::PlanStatus::GoalInCollision);
  cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  expect_true(f, "the pick fails", cell.run_until_event("task_failed", 10.0));
  expect_true(f, "three plans, then the failure (got " + std::to_string(cell.plans.size()) + ")",
              cell.plans.size() == 3);
  return f;
}

// A Replan of the same task for another object is a target switch, one for another
// task a task switch (the run report counts them apart); each failed plan that is
// planned again is logged as a retry, and the failure names its reason.
Failures replans_and_retries_are_told_apart(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  auto other = box(Eigen::Vector3d(0.45, 0.1, 0.05));
  other.id = "box2";
  cell.facts.objects.push_back(other);
  cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  cell.run_until(0.1);
  cell.command(Command::Replan, msg::ExecutiveState::Pick, "", "box2");  // ended: Running
  cell.run_until(0.2);
  expect_true(f, "another object: one target switch, no task switch",
              cell.count("target_switch") == 1 && cell.count("task_switch") == 0);
  cell.command(Command::Replan, msg::ExecutiveState::Receive, "alice", "cup");
  cell.executive.ended = TaskOutcome::Switched;
  cell.run_until(0.3);
  cell.executive.ended = TaskOutcome::Running;
  expect_true(f, "another task: a task switch", cell.count("task_switch") == 1 && cell.count("target_switch") == 1);
  Cell failing(p);
  failing.facts.objects.push_back(box(kBoxAt));
  failing.plan_statuses.assign(10, msg::PlanStatus::GoalInCollision);
  failing.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  failing.run_until_event("task_failed", 10.0);
  expect_true(f, "each plan planned again is a retry (plan_retries of them), got " +
                     std::to_string(failing.count("plan_retry")),
              failing.count("plan_retry") == p.plan_retries);
  expect_true(f, "the failure names its triple and reason",
              failing.failed.size() == 1 && failing.failed[0].object == "box1" &&
                  failing.failed[0].reason == "planning failed: scripted");
  return f;
}

// A plan whose start collides while a person touches the arm (c_dist below 5 cm) is
// waited out like a handover's: retried every 0.5 s, 20 times, then the usual 2.
Failures colliding_start_with_a_person_at_the_arm(const TaskParameters& p, double person_m, bool touching) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  auto h = person(0.8, -0.5);
  h.distance_human_robot = person_m;
  cell.facts.humans.push_back(h);
  cell.plan_statuses.assign(40, msg::PlanStatus::StartInCollision);
  cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  expect_true(f, "the pick fails", cell.run_until_event("task_failed", 30.0));
  const std::size_t want = touching ? 23 : 3;
  expect_true(f, "plans before the failure: " + std::to_string(cell.plans.size()) + ", expected " + std::to_string(want),
              cell.plans.size() == want);
  if (touching && cell.plans.size() >= 3)
    expect_near(f, "retry period (s)", cell.plans[2].t - cell.plans[1].t, 0.51, 0.005);
  return f;
}
Failures start_collides_with_a_person_touching(const TaskParameters& p) {
  return colliding_start_with_a_person_at_the_arm(p, 0.045, true);
}
Failures start_collides_with_a_person_near(const TaskParameters& p) {
  return colliding_start_with_a_person_at_the_arm(p, 0.055, false);
}

// The planner never answers: the task fails planner.timeout_s + 1 s after the request.
Failures planner_silence_fails_the_task(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.planner_answers = false;
  cell.facts.objects.push_back(box(kBoxAt));
  cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  expect_true(f, "the pick fails", cell.run_until_event("task_failed", 20.0));
  if (!cell.plans.empty())
    expect_near(f, "failure after the request (s)", cell.event_time("task_failed") - cell.plans[0].t,
                p.planner_timeout_s + 1.01, 0.005);
  return f;
}

// A cell whose gripper holds box1, the basket on the table.
void hold_box_above_basket(Cell& cell) {
  cell.facts.targets.push_back(basket());
  cell.facts.objects.push_back(box(kBoxAt));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.facts.objects[0].holder = "robot";
}

// PLACE of an object held top-down: the pre-place pose (the planner's, from the
// target), down, open, up, rest.
Failures place_top_down(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  hold_box_above_basket(cell);
  cell.command(Command::StartTask, msg::ExecutiveState::Place, "", "basket");
  expect_true(f, "place completes", cell.run_until_event("task_done", 10.0));
  expect_true(f, "four plans", cell.plans.size() == 4);
  if (!f.empty()) return f;
  // The request carries the basket's pose and no goals; the stand-in's pre-place is
  // 25 cm above the target (z 0.35), the release 12 cm below it, and back up.
  expect_true(f, "the pre-place request has no goals", cell.plans[0].goals == 0 && cell.plans[0].task == msg::PlanTask::Place);
  expect_near(f, "target z", cell.plans[0].target.z(), 0.10, 1e-9);
  expect_near(f, "release z", cell.plans[1].target.z(), 0.23, 0.002);
  expect_near(f, "up z", cell.plans[2].target.z(), 0.35, 0.004);
  expect_true(f, "released", cell.count("release") == 1);
  return f;
}

// A pre-place plan that fails once (its path collides) and succeeds when planned again
// leaves the descent whole: only the descent's own failures shorten it.
Failures place_descent_after_a_failed_pre_place(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  hold_box_above_basket(cell);
  cell.plan_statuses = {msg::PlanStatus::Timeout};
  cell.command(Command::StartTask, msg::ExecutiveState::Place, "", "basket");
  expect_true(f, "place completes", cell.run_until_event("task_done", 10.0));
  expect_true(f, "five plans (the first failed)", cell.plans.size() == 5);
  if (!f.empty()) return f;
  expect_near(f, "release z", cell.plans[2].target.z(), 0.23, 0.002);
  expect_near(f, "up z", cell.plans[3].target.z(), 0.35, 0.004);
  return f;
}

// PLACE of an object held from the side (received): the grasp is kept on the way down.
Failures place_side_held(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  model::IkOptions options;
  options.position_tolerance = 1e-3;
  options.orientation_tolerance = 1e-2;
  // Where RECEIVE leaves the arm: the fingers horizontal, the approach toward a person.
  model::IkResult ik;
  for (const double z : {0.3, 0.2, 0.4, 0.1})
    for (const double x : {0.5, 0.6, 0.4}) {
      if (ik.converged) break;
      ik = kinematics().solve_pose(facing(Eigen::Vector3d(x, 0.0, z), Eigen::Vector3d(1, 0, 0)),
                                   kinematics().rest_posture(), options);
    }
  if (!ik.converged) return {"no IK for the side grasp's start pose"};
  cell.q = geometry::to_msg(ik.q);
  cell.facts.targets.push_back(basket());
  cell.facts.objects.push_back(box(kBoxAt));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.command(Command::StartTask, msg::ExecutiveState::Place, "", "basket");
  expect_true(f, "place completes", cell.run_until_event("task_done", 10.0));
  expect_true(f, "at least two plans", cell.plans.size() >= 2);
  if (!f.empty()) return f;
  expect_near(f, "release z", cell.plans[1].target.z(), 0.23, 0.002);
  expect_near(f, "the approach stays horizontal", cell.plans[1].approach.z(), 0.0, 1e-3);
  return f;
}

// GIVE: the object presented where the chosen hand reaches it (handover_pose.hpp;
// here without costmaps, the stand-in cost) and the arm may stop; the hand at the
// object for 0.25 s opens the gripper.
// The handover tcp for bob at (1, 0), hands at his sides, measured at the defaults
// (handover_pose.hpp: the right hand's most comfortable band of the 10 cm reach grid,
// nearest his left hand's reach; 2 cm above the box's centre); printed when it differs.
void expect_handover_point(Failures& f, const Eigen::Vector3d& tcp) {
  const Eigen::Vector3d want(0.4970, -0.1091, 0.4315);
  if ((tcp - want).norm() > 0.002) std::printf("handover tcp (%.4f, %.4f, %.4f)\n", tcp.x(), tcp.y(), tcp.z());
  for (int i = 0; i < 3; ++i) expect_near(f, std::string("handover tcp ") + "xyz"[i], tcp[i], want[i], 0.002);
}

Failures give_presents_and_releases(const TaskParameters& p, double hand_gap, bool released) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.facts.humans.push_back(person(1.0, 0.0));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.facts.objects[0].holder = "robot";
  double hand_at = -1;
  cell.script = [&](Cell& c) {
    // Once the arm has stopped at the handover point, the right hand comes to
    // `hand_gap` from the tcp.
    if (hand_at < 0 && c.count("plan") == 1 && c.now > c.plans[0].t + kMotionS + 0.1) hand_at = c.now;
    if (hand_at >= 0 && c.joints.gripper_holding) {
      const Eigen::Vector3d at = c.tcp() + Eigen::Vector3d(hand_gap, 0, 0);
      c.facts.humans[0].hands[0].position = {at.x(), at.y(), at.z()};
    }
  };
  cell.command(Command::StartTask, msg::ExecutiveState::Give, "bob", "box1");
  cell.run_until(3.0);
  expect_true(f, "one plan to the handover point", !cell.plans.empty() && cell.plans[0].task == msg::PlanTask::Give);
  if (!f.empty()) return f;
  expect_true(f, "a handover pose event", cell.count("handover_pose") == 1);
  expect_true(f, "the four best handover poses as goals: " + std::to_string(cell.plans[0].goals),
              cell.plans[0].goals == 4);
  expect_handover_point(f, cell.plans[0].target);
  const bool opened = !cell.gripper.empty() && cell.gripper[0].second == msg::GripperAction::Open;
  expect_true(f, std::string("the gripper ") + (released ? "opens" : "stays closed"), opened == released);
  if (opened && released) expect_near(f, "open after the hand came (s)", cell.gripper[0].first - hand_at, 0.25, 0.005);
  return f;
}
Failures give_hand_at_9cm_takes(const TaskParameters& p) { return give_presents_and_releases(p, 0.09, true); }
Failures give_hand_at_11cm_does_not(const TaskParameters& p) { return give_presents_and_releases(p, 0.11, false); }

// GIVE to a person who never takes the object fails after the handover timeout.
Failures give_times_out(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.facts.humans.push_back(person(1.0, 0.0));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.command(Command::StartTask, msg::ExecutiveState::Give, "bob", "box1");
  expect_true(f, "the give fails", cell.run_until_event("task_failed", 40.0));
  if (cell.plans.empty()) return f;
  // The wait began when the arm arrived: the plan, one tick for the answer, the motion.
  const double waiting_from = cell.plans[0].t + kTick + kMotionS;
  expect_near(f, "failure after the arrival (s)", cell.event_time("task_failed") - waiting_from, 20.01, 0.015);
  return f;
}

// GIVE follows the person: a handover point moved more than 5 cm during the approach
// is planned again.
Failures give_follows_the_person(const TaskParameters& p, double shift, bool replans) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.facts.humans.push_back(person(1.0, 0.0));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.script = [&](Cell& c) {
    // A step back, away from the robot: the handover point moves as far.
    if (c.plans.size() == 1 && c.now > c.plans[0].t + 0.1) c.facts.humans[0].pelvis[0] = 1.0 + shift;
  };
  cell.command(Command::StartTask, msg::ExecutiveState::Give, "bob", "box1");
  cell.run_until(0.8);
  int gives = 0;
  for (const auto& plan : cell.plans) gives += plan.task == msg::PlanTask::Give;
  expect_true(f, "plans to the handover point: " + std::to_string(gives) + ", expected " + (replans ? "2" : "1"),
              gives == (replans ? 2 : 1));
  return f;
}
Failures give_ignores_a_small_step(const TaskParameters& p) { return give_follows_the_person(p, 0.045, false); }
Failures give_follows_a_larger_step(const TaskParameters& p) { return give_follows_the_person(p, 0.056, true); }


// --- RECEIVE --------------------------------------------------------------------------

// A person standing 0.9 m in front of the robot, offering box1 in the right hand.
// `hand` is the offering hand's offset from the pelvis; the object sits on it.
void offer(Cell& cell, double pelvis_speed = 0.0, const Eigen::Vector3d& hand_offset = {-0.35, -0.15, 0.1}) {
  auto h = person(0.9, 0.0);
  h.pelvis_velocity = {pelvis_speed, 0.0, 0.0};
  const Eigen::Vector3d hand = to_eigen(h.pelvis) + hand_offset;
  h.hands[1].position = {hand.x(), hand.y(), hand.z()};
  h.hands[1].holding = "box1";
  auto o = box(hand + Eigen::Vector3d(0, 0, 0.1));
  o.holder = "bob";
  cell.facts.objects.push_back(o);
  cell.facts.humans.push_back(h);
}

// Puts box1's grasp point `gap` from the tcp (along x), as a hand would.
void bring_object(Cell& c, double gap) {
  const Eigen::Vector3d centre = c.tcp() + Eigen::Vector3d(gap, 0, 0) - Eigen::Vector3d(0, 0, 0.02);
  if (auto* o = c.object("box1")) o->pose.position = {centre.x(), centre.y(), centre.z()};
}

// RECEIVE: open, present the open gripper, wait until the object has stayed within
// 3 cm of the tcp for 0.2 s, close, wait for the let-go, back away 12 cm.
Failures receive_takes_the_object(const TaskParameters& p, double gap, double width, bool closes) {
  Failures f;
  Cell cell(p);
  cell.open_width = width;
  offer(cell);
  double brought = -1;
  cell.script = [&](Cell& c) {
    // Once the arm has stopped at the pre-receive pose, the object is put into the gripper.
    if (brought < 0 && c.count("plan") == 1 && c.now > c.plans[0].t + kMotionS + 0.1) brought = c.now;
    if (brought >= 0 && !c.joints.gripper_holding && c.gripper.size() == 1) bring_object(c, gap);
    if (c.joints.gripper_holding && c.facts.humans[0].hands[1].holding == "box1") {
      c.facts.humans[0].hands[1].holding.clear();  // the person lets go
      c.object("box1")->holder = "robot";
    }
  };
  cell.command(Command::StartTask, msg::ExecutiveState::Receive, "bob", "box1");
  cell.run_until(3.0);
  expect_true(f, "a pre-receive pose", cell.count("receive_pose") == 1 && !cell.plans.empty() &&
                                           cell.plans[0].task == msg::PlanTask::Receive);
  if (!f.empty()) return f;
  const bool closed = cell.gripper.size() >= 2 && cell.gripper[1].second == msg::GripperAction::Close;
  expect_true(f, std::string("the gripper ") + (closes ? "closes" : "stays open"), closed == closes);
  if (!closed || !closes) return f;
  expect_near(f, "close after the object came (s)", cell.gripper[1].first - brought, 0.2, 0.005);
  expect_true(f, "grasped, then backed away", cell.count("grasp") == 1 && cell.plans.size() == 2);
  if (cell.plans.size() < 2) return f;
  const Eigen::Vector3d back = cell.plans[1].target - cell.plans[0].target;
  expect_near(f, "back toward the robot (m)", std::hypot(back.x(), back.y()), 0.12, 0.003);
  expect_near(f, "and up (m)", back.z(), 0.05, 0.003);
  return f;
}
Failures receive_object_at_27mm_is_taken(const TaskParameters& p) { return receive_takes_the_object(p, 0.027, 0.1, true); }
Failures receive_object_at_33mm_is_not(const TaskParameters& p) { return receive_takes_the_object(p, 0.033, 0.1, false); }
Failures receive_gripper_open_95mm_takes(const TaskParameters& p) { return receive_takes_the_object(p, 0.0, 0.095, true); }
Failures receive_gripper_open_80mm_does_not(const TaskParameters& p) { return receive_takes_the_object(p, 0.0, 0.08, false); }

// Where RECEIVE presents the open gripper, for offers that put the candidates' limits
// to the test (task_geometry.hpp: the hand's clearance, the person's reach, the
// distance from the pelvis, the pitch): the first candidate that meets them all.
Failures receive_presents_at(const TaskParameters& p, const Eigen::Vector3d& hand, const Eigen::Vector3d& want,
                             double want_approach_z) {
  Failures f;
  Cell cell(p);
  offer(cell, 0.0, hand);
  cell.command(Command::StartTask, msg::ExecutiveState::Receive, "bob", "box1");
  cell.run_until(0.1);
  expect_true(f, "a pre-receive pose", !cell.plans.empty() && cell.plans[0].task == msg::PlanTask::Receive);
  if (!f.empty()) return f;
  for (int i = 0; i < 3; ++i)
    expect_near(f, std::string("pre-receive tcp ") + "xyz"[i], cell.plans[0].target[i], want[i], 0.002);
  expect_near(f, "approach z (-sin pitch)", cell.plans[0].approach.z(), want_approach_z, 0.002);
  return f;
}
// Held low and to the side: pitched down 0.5 rad, 0.48 m in front of the pelvis.
Failures receive_low_offer_to_the_side(const TaskParameters& p) {
  return receive_presents_at(p, {-0.45, -0.25, -0.10}, {0.42, -0.25, 0.4775}, -std::sin(0.5));
}
// Held high, near the middle: horizontal, 0.56 m in front.
Failures receive_high_offer(const TaskParameters& p) {
  return receive_presents_at(p, {-0.45, -0.15, 0.10}, {0.34, -0.15, 0.6775}, 0.0);
}
// Held low, closer to the body: horizontal, 0.44 m in front.
Failures receive_low_offer_near_the_body(const TaskParameters& p) {
  return receive_presents_at(p, {-0.35, -0.25, -0.10}, {0.46, -0.25, 0.4275}, 0.0);
}
// Held high, close to the body and to the side: 0.52 m in front.
Failures receive_high_offer_near_the_body(const TaskParameters& p) {
  return receive_presents_at(p, {-0.25, -0.25, 0.10}, {0.38, -0.25, 0.6275}, 0.0);
}
// Held out at arm's length, low and to the side: the person's reach decides.
Failures receive_offer_at_arms_length(const TaskParameters& p) {
  return receive_presents_at(p, {-0.50, -0.30, -0.20}, {0.46, -0.30, 0.4275}, 0.0);
}

// RECEIVE presents only to a person who has stopped walking (pelvis below 0.15 m/s).
Failures receive_waits_for_a_standing_person(const TaskParameters& p, double speed, bool presents) {
  Failures f;
  Cell cell(p);
  offer(cell, speed);
  cell.command(Command::StartTask, msg::ExecutiveState::Receive, "bob", "box1");
  cell.run_until(1.2);
  expect_true(f, std::string("the gripper is ") + (presents ? "presented" : "not presented") + " at " +
                     std::to_string(speed) + " m/s",
              (cell.count("receive_pose") > 0) == presents);
  return f;
}
Failures receive_presents_at_13cm_per_s(const TaskParameters& p) { return receive_waits_for_a_standing_person(p, 0.13, true); }
Failures receive_waits_at_17cm_per_s(const TaskParameters& p) { return receive_waits_for_a_standing_person(p, 0.17, false); }

// The object brought within 10 cm of the gripper while the arm is on its way: the arm
// stops there and waits for it.
Failures receive_object_arrives_early(const TaskParameters& p, double gap, bool stops) {
  Failures f;
  Cell cell(p);
  offer(cell);
  cell.script = [&](Cell& c) {
    if (c.plans.size() == 1 && c.now > c.plans[0].t + 0.1 && c.now < c.plans[0].t + 0.15) bring_object(c, gap);
  };
  cell.command(Command::StartTask, msg::ExecutiveState::Receive, "bob", "box1");
  cell.run_until(0.5);
  expect_true(f, std::string("the arm ") + (stops ? "stops for" : "goes on past") + " an object " + std::to_string(gap) +
                     " m away",
              (cell.clears_while_moving > 0) == stops);
  expect_true(f, "the arm is brought to rest within its limits, never cleared while it moves",
              cell.hard_clears_while_moving == 0);
  return f;
}
Failures receive_object_at_9cm_stops_the_arm(const TaskParameters& p) { return receive_object_arrives_early(p, 0.09, true); }
Failures receive_object_at_11cm_does_not(const TaskParameters& p) { return receive_object_arrives_early(p, 0.11, false); }

// A close on nothing opens again and waits for the object, three times; the fourth
// miss gives the RECEIVE up.
Failures receive_gives_up_after_missed_grasps(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.gripper_works = false;
  offer(cell);
  cell.script = [&](Cell& c) {
    if (c.count("plan") == 1 && c.now > c.plans[0].t + kMotionS + 0.1) bring_object(c, 0.0);
  };
  cell.command(Command::StartTask, msg::ExecutiveState::Receive, "bob", "box1");
  expect_true(f, "the receive fails", cell.run_until_event("task_failed", 30.0));
  expect_true(f, "missed grasps: " + std::to_string(cell.count("grasp_missed")) + ", expected 3",
              cell.count("grasp_missed") == 3);
  return f;
}

// --- the way to rest ----------------------------------------------------------------

// A person holds the arm on its way to rest (a protective stop, no motion away): the
// way is planned again after 1 s, 2 s and 3 s of the stop, then no more.
Failures rest_blocked_is_replanned(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  double blocked = -1;
  cell.script = [&](Cell& c) {
    if (blocked < 0 && c.plans.size() == 4) {  // the pick's way to rest
      blocked = c.now;
      c.separation.demand = true;
      c.separation.demand_since_s = c.now;
    }
  };
  cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  cell.run_until(15.0);
  expect_true(f, "replans of the way to rest: " + std::to_string(cell.count("rest_replan")) + ", expected 3",
              cell.count("rest_replan") == 3);
  for (int k = 0; k < std::min(3, cell.count("rest_replan")); ++k)
    expect_near(f, "replan " + std::to_string(k) + " after the stop began (s)", cell.event_time("rest_replan", k) - blocked,
                1.0 * (k + 1) + 0.01, 0.015);
  return f;
}

// GIVE to a person: presented within the robot's reach while the person's hand can
// reach the point; a person too far for both waits (no plan, tried again every retry
// period).
Failures give_presents_within_both_reaches(const TaskParameters& p, double pelvis_x, bool presents) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.facts.objects[0].holder = "robot";
  cell.facts.humans.push_back(person(pelvis_x, 0.0));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.command(Command::StartTask, msg::ExecutiveState::Give, "bob", "box1");
  cell.run_until(0.1);
  expect_true(f, std::string("a person at ") + std::to_string(pelvis_x) + " m is " + (presents ? "" : "not ") + "presented to",
              (!cell.plans.empty()) == presents);
  if (!cell.plans.empty()) {
    // The object's centre (2 cm below the tcp here) within the robot's reach.
    const Eigen::Vector3d at = cell.plans[0].target - Eigen::Vector3d(0, 0, 0.02);
    expect_true(f, "within robot.reach_m", at.head<2>().norm() <= p.handover.robot_reach_m + 1e-9);
  }
  return f;
}
Failures give_presents_at_1_2m(const TaskParameters& p) { return give_presents_within_both_reaches(p, 1.2, true); }
Failures give_waits_at_1_8m(const TaskParameters& p) { return give_presents_within_both_reaches(p, 1.8, false); }

struct Scenario {
  const char* name;
  Failures (*run)(const TaskParameters&);
};
const Scenario kScenarios[] = {
    {"pick_runs_its_steps", pick_runs_its_steps},
    {"pick_missing_the_object_is_given_up", pick_missing_the_object_is_given_up},
    {"pick_fails_after_plan_retries", pick_fails_after_plan_retries},
    {"replans_and_retries_are_told_apart", replans_and_retries_are_told_apart},
    {"start_collides_with_a_person_touching", start_collides_with_a_person_touching},
    {"start_collides_with_a_person_near", start_collides_with_a_person_near},
    {"planner_silence_fails_the_task", planner_silence_fails_the_task},
    {"place_top_down", place_top_down},
    {"place_side_held", place_side_held},
    {"place_descent_after_a_failed_pre_place", place_descent_after_a_failed_pre_place},
    {"give_hand_at_9cm_takes", give_hand_at_9cm_takes},
    {"give_hand_at_11cm_does_not", give_hand_at_11cm_does_not},
    {"give_times_out", give_times_out},
    {"give_ignores_a_small_step", give_ignores_a_small_step},
    {"give_follows_a_larger_step", give_follows_a_larger_step},
    {"give_presents_at_1_2m", give_presents_at_1_2m},
    {"give_waits_at_1_8m", give_waits_at_1_8m},
    {"receive_object_at_27mm_is_taken", receive_object_at_27mm_is_taken},
    {"receive_object_at_33mm_is_not", receive_object_at_33mm_is_not},
    {"receive_gripper_open_95mm_takes", receive_gripper_open_95mm_takes},
    {"receive_gripper_open_80mm_does_not", receive_gripper_open_80mm_does_not},
    {"receive_presents_at_13cm_per_s", receive_presents_at_13cm_per_s},
    {"receive_waits_at_17cm_per_s", receive_waits_at_17cm_per_s},
    {"receive_object_at_9cm_stops_the_arm", receive_object_at_9cm_stops_the_arm},
    {"receive_object_at_11cm_does_not", receive_object_at_11cm_does_not},
    {"receive_gives_up_after_missed_grasps", receive_gives_up_after_missed_grasps},
    {"receive_low_offer_to_the_side", receive_low_offer_to_the_side},
    {"receive_high_offer", receive_high_offer},
    {"receive_low_offer_near_the_body", receive_low_offer_near_the_body},
    {"receive_high_offer_near_the_body", receive_high_offer_near_the_body},
    {"receive_offer_at_arms_length", receive_offer_at_arms_length},
    {"rest_blocked_is_replanned", rest_blocked_is_replanned},
};

TaskParameters defaults() { return TaskParameters::from_config(config::Config::load_default()); }

std::string describe(const Failures& f) {
  std::string s;
  for (const auto& x : f) s += "\n  " + x;
  return s;
}

class TaskPhase : public ::testing::TestWithParam<Scenario> {};

TEST_P(TaskPhase, BehavesAsSpecifiedWithTheDefaults) {
  const Failures f = GetParam().run(defaults());
  EXPECT_TRUE(f.empty()) << GetParam().name << ":" << describe(f);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, TaskPhase, ::testing::ValuesIn(kScenarios),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

// --- sensitivity: each covered task.* parameter, shifted by ±20 %, is noticed ----------

struct Shift {
  const char* key;
  std::function<void(TaskParameters&, double)> scale;
  // false: +20 % cannot change any behaviour (documented where the shift is listed).
  bool up_matters = true;
};

template <typename T>
std::function<void(TaskParameters&, double)> scale_of(T TaskParameters::*field) {
  return [field](TaskParameters& p, double factor) {
    if constexpr (std::is_same_v<T, int>) {
      const int step = std::max(1, static_cast<int>(std::lround(std::abs(p.*field * (factor - 1)))));
      p.*field += factor > 1 ? step : -step;
    } else {
      p.*field *= factor;
    }
  };
}

const std::vector<Shift>& covered() {
  static const std::vector<Shift> shifts = {
      {"task.pick.pre_grasp_height_m", scale_of(&TaskParameters::pre_grasp_height_m)},
      {"task.pick.lift_height_m", scale_of(&TaskParameters::lift_height_m)},
      {"task.grasp_depth_m", scale_of(&TaskParameters::grasp_depth_m)},
      {"task.place.above_m", scale_of(&TaskParameters::above_place_m)},
      {"task.give.grasped_distance_m", scale_of(&TaskParameters::grasped_distance_m)},
      {"task.give.grasped_time_s", scale_of(&TaskParameters::grasped_time_s)},
      {"task.handover.follow_threshold_m", scale_of(&TaskParameters::follow_threshold_m)},
      {"task.handover.timeout_s", scale_of(&TaskParameters::handover_timeout_s)},
      {"task.handover.plan_retries", scale_of(&TaskParameters::handover_plan_retries)},
      {"task.retry_period_s", scale_of(&TaskParameters::retry_period_s)},
      {"task.gripper_timeout_s", scale_of(&TaskParameters::gripper_timeout_s)},
      {"task.plan_retries", scale_of(&TaskParameters::plan_retries)},
      {"task.person_at_arm_m", scale_of(&TaskParameters::person_at_arm_m)},
      {"task.planner_grace_s", scale_of(&TaskParameters::planner_grace_s)},
      {"task.handover.grid_step_m", [](TaskParameters& p, double f) { p.handover.grid_step_m *= f; }},
      {"task.handover.candidates", [](TaskParameters& p, double f) { p.handover.candidates += f > 1 ? 1 : -1; }},
      {"task.handover.reach_band", [](TaskParameters& p, double f) { p.handover.reach_band *= f; }},
      {"task.receive.retreat_m", scale_of(&TaskParameters::receive_retreat_m)},
      {"task.receive.arrived_m", scale_of(&TaskParameters::receive_arrived_m)},
      {"task.receive.standing_mps", scale_of(&TaskParameters::receive_standing_mps)},
      {"task.receive.in_gripper_tolerance_m", scale_of(&TaskParameters::in_gripper_tolerance_m)},
      {"task.receive.in_gripper_dwell_s", scale_of(&TaskParameters::in_gripper_dwell_s)},
      {"task.receive.open_gripper_m", scale_of(&TaskParameters::open_gripper_m)},
      {"task.receive.max_missed_grasps", scale_of(&TaskParameters::max_missed_grasps)},
      {"task.rest.blocked_s", scale_of(&TaskParameters::rest_blocked_s)},
      {"task.rest.max_replans", scale_of(&TaskParameters::max_rest_replans)},
      {"task.handover.clearance_m", [](TaskParameters& p, double f) { p.handover.clearance_m *= f; }},
      {"task.receive.gripper_half_width_m", scale_of(&TaskParameters::receive_gripper_half_width_m)},
      {"task.receive.grasp_above_hand_m", scale_of(&TaskParameters::receive_grasp_above_hand_m)},
      {"task.receive.near_m", scale_of(&TaskParameters::receive_near_m)},
      {"task.receive.pitch_rad", scale_of(&TaskParameters::receive_pitch_rad)},
      {"task.receive.reach_margin_m", scale_of(&TaskParameters::receive_reach_margin_m)},
  };
  return shifts;
}

// A task.* parameter added to the registry is added here too.
TEST(TaskParameters, EveryRegisteredTaskParameterIsCovered) {
  int registered = 0;
  for (const auto& spec : config::registry()) {
    if (!spec.key.starts_with("task.")) continue;
    ++registered;
    const bool listed = std::any_of(covered().begin(), covered().end(),
                                    [&](const Shift& shift) { return spec.key == shift.key; });
    EXPECT_TRUE(listed) << spec.key << " has no behavioural test in covered()";
  }
  EXPECT_EQ(registered, static_cast<int>(covered().size()));
}

class TaskParameterShift : public ::testing::TestWithParam<std::tuple<Shift, double>> {};

TEST_P(TaskParameterShift, IsNoticedBySomeScenario) {
  const auto& [shift, factor] = GetParam();
  ASSERT_NE(config::find_spec(shift.key), nullptr) << shift.key << " is not registered";
  TaskParameters p = defaults();
  shift.scale(p, factor);
  std::string noticed;
  for (const auto& s : kScenarios) {
    if (!s.run(p).empty()) {
      noticed = s.name;
      break;
    }
  }
  EXPECT_FALSE(noticed.empty()) << shift.key << " times " << factor << " changes no asserted behaviour";
}

std::vector<std::tuple<Shift, double>> shifted() {
  std::vector<std::tuple<Shift, double>> cases;
  for (const auto& shift : covered()) {
    cases.emplace_back(shift, 0.8);
    if (shift.up_matters) cases.emplace_back(shift, 1.2);
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Covered, TaskParameterShift, ::testing::ValuesIn(shifted()),
                         [](const auto& case_info) {
                           std::string name = std::get<0>(case_info.param).key;
                           for (auto& c : name)
                             if (c == '.') c = '_';
                           return name + (std::get<1>(case_info.param) < 1 ? "_minus20" : "_plus20");
                         });

}  // namespace
}  // namespace heed::controller

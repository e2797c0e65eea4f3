// The task sequencer alone, phase by phase (task_sequencer.hpp): a scripted cell
// drives it tick by tick, with no transport, and the tests assert on what it asks
// for (plan targets, gripper commands, events) and when.
//
// Each scenario is a function of the parameters that returns the failed
// expectations (empty: the behaviour is as specified at the default parameters).
// The phase tests run them with the defaults of config/heed.json. The sensitivity
// test shifts every registered task.* parameter by -20 % and by +20 % (an integer by
// at least 1) and checks that some scenario's expectations then fail; one +20 % shift
// is left out because no behaviour can tell it (task.give.pull_max_m: 0.24 m gives
// the same pull candidates, 0 to 0.20 m in 0.05 m steps, as 0.20 m).
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <functional>
#include <map>
#include <sstream>
#include <type_traits>
#include <string>
#include <vector>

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

constexpr double kTick = 0.01;
constexpr double kMotionS = 0.3;  // every planned motion takes this long
constexpr double kFloorZ = -0.72;

// A cell for the sequencer: the planner answers each request on the next tick (Ok, a
// kMotionS straight joint motion, unless `plan_statuses` says otherwise); the arm is at
// its goal kMotionS after the load and stops at once when the sequencer decelerates;
// the gripper holds the nearest object within 5 cm of the tcp 0.05 s after a Close,
// and lets go on an Open.
class Cell {
 public:
  explicit Cell(const TaskParameters& p) : tasks(kinematics(), p) {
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
  std::function<void(Cell&)> script;      // moves the world before each tick

  struct Plan {
    double t;
    msg::PlanTask task;
    Eigen::Vector3d target;
    bool has_target;
    Eigen::Vector3d approach;  // the target's tcp z axis
  };
  std::vector<Plan> plans;
  std::vector<std::pair<double, msg::GripperAction>> gripper;
  std::vector<msg::Event> events;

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
  void take(TaskOutput& out) {
    for (const auto& e : out.events) events.push_back(e);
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
                       approach});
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
      for (int i = 0; i <= 1; ++i) {
        msg::TrajectoryPoint point;
        point.time = i * kMotionS;
        point.position = i == 0 ? r.start : r.goals[0];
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

msg::ObjectFacts box(const Eigen::Vector3d& at) {
  msg::ObjectFacts o;
  o.id = "box1";
  o.visible = true;
  o.pose.position = {at.x(), at.y(), at.z()};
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

// PICK: open, pre-grasp above the object, down, close, lift, rest.
Failures pick_runs_its_steps(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.command(Command::StartTask, msg::ExecutiveState::Pick, "", "box1");
  expect_true(f, "pick completes", cell.run_until_event("task_done", 10.0));
  expect_true(f, "four plans (pre-grasp, down, lift, rest)", cell.plans.size() == 4);
  expect_true(f, "open then close", cell.gripper.size() == 2 && cell.gripper[0].second == msg::GripperAction::Open &&
                                        cell.gripper[1].second == msg::GripperAction::Close);
  if (f.size() > 1) return f;
  // The open gripper holds nothing: the first plan follows the Open on the next tick.
  expect_near(f, "first plan after the open (s)", cell.plans[0].t - cell.gripper[0].first, 0.01, 0.005);
  // The box's top is at 0.10 m; the tcp grasps 3 cm below it, the pre-grasp is 12 cm
  // above the grasp, and the lift 15 cm above where the grasp was.
  expect_near(f, "pre-grasp z", cell.plans[0].target.z(), 0.19, 0.002);
  expect_near(f, "pre-grasp x", cell.plans[0].target.x(), 0.45, 0.002);
  expect_near(f, "grasp z", cell.plans[1].target.z(), 0.07, 0.002);
  expect_near(f, "lift z", cell.plans[2].target.z(), 0.22, 0.004);
  expect_true(f, "the lift is a Pick, the last plan the way to rest",
              cell.plans[2].task == msg::PlanTask::Pick && cell.plans[3].task == msg::PlanTask::Retreat);
  return f;
}

// PICK whose close catches nothing fails after the gripper timeout (2.5 s), and the
// same triple is given up after three failures.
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
  expect_true(f, "three attempts fail, then the task is given up (task_start count " +
                     std::to_string(cell.count("task_start")) + ")",
              cell.count("task_start") == 3 && cell.count("task_failed") == 3);
  expect_true(f, "each attempt closes once", failed_after_close.size() == 3);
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

// PLACE of an object held top-down: above the target, down, open, up, rest.
Failures place_top_down(const TaskParameters& p) {
  Failures f;
  Cell cell(p);
  cell.facts.targets.push_back(basket());
  cell.facts.objects.push_back(box(kBoxAt));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.facts.objects[0].holder = "robot";
  cell.command(Command::StartTask, msg::ExecutiveState::Place, "", "basket");
  expect_true(f, "place completes", cell.run_until_event("task_done", 10.0));
  expect_true(f, "four plans", cell.plans.size() == 4);
  if (!f.empty()) return f;
  // The basket's target at z 0.10: above it by 22 cm, the release 11 cm above it.
  expect_near(f, "above z", cell.plans[0].target.z(), 0.32, 0.002);
  expect_near(f, "release z", cell.plans[1].target.z(), 0.21, 0.002);
  expect_near(f, "up z", cell.plans[2].target.z(), 0.32, 0.004);
  expect_true(f, "released", cell.count("release") == 1);
  return f;
}

// PLACE of an object held from the side (received): the release 20 cm above the target.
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
  expect_near(f, "above z", cell.plans[0].target.z(), 0.32, 0.002);
  expect_near(f, "release z", cell.plans[1].target.z(), 0.30, 0.002);
  return f;
}

// GIVE: the object presented 0.55 m in front of the pelvis toward the robot, 1.15 m
// above the floor; the hand at the object for 0.25 s opens the gripper.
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
  const double floor_to_tcp = 1.15 + 0.02;  // the box's centre at 1.15 m, the tcp 2 cm above it
  expect_near(f, "handover x", cell.plans[0].target.x(), 1.0 - 0.55, 0.002);
  expect_near(f, "handover y", cell.plans[0].target.y(), 0.0, 0.002);
  expect_near(f, "handover z", cell.plans[0].target.z(), kFloorZ + floor_to_tcp, 0.002);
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

// GIVE to a person beyond the arm's reach: the handover point is pulled toward the
// robot, 5 cm at a time up to 20 cm, to the first one the arm reaches (here: 0.75 m
// from the base is out of reach, 0.70 m within it).
Failures give_pulls_the_point_into_reach(const TaskParameters& p, double pelvis_x, double pull) {
  Failures f;
  Cell cell(p);
  cell.facts.objects.push_back(box(kBoxAt));
  cell.facts.humans.push_back(person(pelvis_x, 0.0));
  cell.joints.gripper_holding = true;
  cell.joints.held_object = "box1";
  cell.command(Command::StartTask, msg::ExecutiveState::Give, "bob", "box1");
  cell.run_until(0.1);
  expect_true(f, "a plan to the handover point", !cell.plans.empty());
  if (cell.plans.empty()) return f;
  expect_near(f, "handover x", cell.plans[0].target.x(), pelvis_x - 0.55 - pull, 0.002);
  return f;
}
Failures give_pulls_15cm(const TaskParameters& p) { return give_pulls_the_point_into_reach(p, 1.40, 0.15); }
Failures give_pulls_20cm(const TaskParameters& p) { return give_pulls_the_point_into_reach(p, 1.45, 0.20); }

struct Scenario {
  const char* name;
  Failures (*run)(const TaskParameters&);
};
const Scenario kScenarios[] = {
    {"pick_runs_its_steps", pick_runs_its_steps},
    {"pick_missing_the_object_is_given_up", pick_missing_the_object_is_given_up},
    {"pick_fails_after_plan_retries", pick_fails_after_plan_retries},
    {"start_collides_with_a_person_touching", start_collides_with_a_person_touching},
    {"start_collides_with_a_person_near", start_collides_with_a_person_near},
    {"planner_silence_fails_the_task", planner_silence_fails_the_task},
    {"place_top_down", place_top_down},
    {"place_side_held", place_side_held},
    {"give_hand_at_9cm_takes", give_hand_at_9cm_takes},
    {"give_hand_at_11cm_does_not", give_hand_at_11cm_does_not},
    {"give_times_out", give_times_out},
    {"give_ignores_a_small_step", give_ignores_a_small_step},
    {"give_follows_a_larger_step", give_follows_a_larger_step},
    {"give_pulls_15cm", give_pulls_15cm},
    {"give_pulls_20cm", give_pulls_20cm},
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
      {"task.place.side_held_height_m", scale_of(&TaskParameters::side_held_place_height_m)},
      {"task.give.forward_m", scale_of(&TaskParameters::handover_forward_m)},
      {"task.give.height_m", scale_of(&TaskParameters::handover_height_m)},
      {"task.give.grasped_distance_m", scale_of(&TaskParameters::grasped_distance_m)},
      {"task.give.grasped_time_s", scale_of(&TaskParameters::grasped_time_s)},
      {"task.handover.follow_threshold_m", scale_of(&TaskParameters::follow_threshold_m)},
      {"task.handover.timeout_s", scale_of(&TaskParameters::handover_timeout_s)},
      {"task.handover.plan_retries", scale_of(&TaskParameters::handover_plan_retries)},
      {"task.retry_period_s", scale_of(&TaskParameters::retry_period_s)},
      {"task.gripper_timeout_s", scale_of(&TaskParameters::gripper_timeout_s)},
      {"task.plan_retries", scale_of(&TaskParameters::plan_retries)},
      {"task.max_failures", scale_of(&TaskParameters::max_failures)},
      {"task.person_at_arm_m", scale_of(&TaskParameters::person_at_arm_m)},
      {"task.planner_grace_s", scale_of(&TaskParameters::planner_grace_s)},
      {"task.give.pull_step_m", scale_of(&TaskParameters::handover_pull_m)},
      // The pulls are 0, 5, ..., 20 cm: up to 24 cm they are the same candidates.
      {"task.give.pull_max_m", scale_of(&TaskParameters::handover_pull_max_m), false},
      {"task.receive.retreat_m", scale_of(&TaskParameters::receive_retreat_m)},
      {"task.receive.arrived_m", scale_of(&TaskParameters::receive_arrived_m)},
      {"task.receive.standing_mps", scale_of(&TaskParameters::receive_standing_mps)},
      {"task.receive.in_gripper_tolerance_m", scale_of(&TaskParameters::in_gripper_tolerance_m)},
      {"task.receive.in_gripper_dwell_s", scale_of(&TaskParameters::in_gripper_dwell_s)},
      {"task.receive.open_gripper_m", scale_of(&TaskParameters::open_gripper_m)},
      {"task.receive.max_missed_grasps", scale_of(&TaskParameters::max_missed_grasps)},
      {"task.rest.blocked_s", scale_of(&TaskParameters::rest_blocked_s)},
      {"task.rest.max_replans", scale_of(&TaskParameters::max_rest_replans)},
      {"task.receive.clearance_m", scale_of(&TaskParameters::receive_clearance_m)},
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

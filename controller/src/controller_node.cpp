#include "heed/controller/controller_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include <Eigen/Geometry>

#include "heed/controller/attention_system.hpp"
#include "heed/controller/failsafe_monitor.hpp"
#include "heed/controller/separation_monitor.hpp"
#include "heed/controller/trajectory_executor.hpp"
#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/perception/human_view.hpp"

namespace heed::controller {
namespace {

using model::JointVector;

constexpr double kPreGraspHeight = 0.12;   // m above the grasp for the straight approach
constexpr double kLiftHeight = 0.15;       // m lifted after the grasp
constexpr double kAbovePlace = 0.22;       // m above the place target before going down
constexpr double kGraspDepth = 0.03;       // m the tcp goes below the object's top
// The handover (GIVE, RECEIVE) under the separation monitor (SPEC §7). The monitor
// never lets the arm move toward a hand closer than the protective separation
// distance (0.2 m at rest with the default margins), so the robot meets the human
// the way ISO/TS 15066 allows a handover under speed and separation monitoring: it
// presents the object (or its open gripper) at a comfortable point in front of the
// human, slowing as the separation shrinks, and holds still there; the human's hand
// closes the last gap to a stopped robot; the robot lets go (or closes) and moves
// again once the hand has drawn back beyond the protective separation distance.
// (Near contact is the handed object in the hand: the object the gripper holds is
// part of the robot's geometry in c_dist(h, r).)
// GIVE: the object's centre kHandoverForward in front of the pelvis toward the robot,
// kHandoverHeight above the floor (the height at which people offer and take things);
// pulled toward the robot in kHandoverPull steps when the arm cannot reach it.
constexpr double kHandoverForward = 0.55;  // m, horizontal, pelvis -> robot base
constexpr double kHandoverHeight = 1.15;   // m above the floor
constexpr double kHandoverPull = 0.05;     // m per step, up to kHandoverPullMax
constexpr double kHandoverPullMax = 0.20;  // m
// RECEIVE: the robot presents its open gripper at a pre-receive pose, facing the
// person with its fingers horizontal, between the robot and the offered object and
// above it, and holds still there; the person puts the object into the gripper (the
// twin's presented offer, twin/src/human_motion.cpp). The pose is chosen so that
//  - the offering hand (palm to fingertips) is at least kReceiveClearance from the
//    gripper: above the protective separation distance of a still hand (0.2 m with
//    the default margins) with room for the tracker's noise, so the monitor lets the
//    arm arrive; a pose over the object held out at arm's length would be nearer;
//  - the person reaches it: the hand, kReceiveGraspAboveHand below the object's grasp
//    point, within the arm's reach of the shoulder (heed's human model), and the tcp
//    within kReceiveNear of the pelvis horizontally (where a person takes an offered
//    gripper to be presented to them);
//  - the arm reaches it (IK).
// Candidates: kReceiveForward m from the pelvis toward the robot (the object's lateral
// offset kept), kReceiveUp m above the object's grasp point, the approach horizontal
// or pitched down by kReceivePitch.
constexpr double kReceiveClearance = 0.26;          // m, hand surface to the gripper
constexpr double kReceiveGripperHalfWidth = 0.03;   // m, the gripper's fingers and palm about the tcp axis
constexpr double kReceiveGraspAboveHand = 0.12;     // m, the object on the palm: tcp above the hand point (twin: kOfferBelowTcp)
constexpr double kReceiveReachMargin = 0.05;        // m inside the person's stretched arm
constexpr double kReceiveNear = 0.60;               // m, horizontal from the pelvis (the twin's presented: 0.62)
constexpr double kReceiveForward[] = {0.56, 0.52, 0.58, 0.48, 0.44};  // far first: the arm held out straight keeps the fingers low
constexpr double kReceiveUp[] = {0.20, 0.25, 0.15, 0.30, 0.10, 0.35};
constexpr double kReceivePitch[] = {0.0, 0.5};      // rad, approach below the horizontal
constexpr double kReceiveRetreat = 0.12;            // m back toward the robot after the human let go
constexpr double kReceiveArrived = 0.10;            // m: the object is at the gripper before the arm stopped
constexpr double kSideHeldPlaceHeight = 0.20;       // m, tcp above the place target: the object's bottom 8 cm above the rim (clear of one placed before)
constexpr double kInGripperTolerance = 0.03;  // m between the object's grasp point and the tcp
constexpr double kReceiveStanding = 0.15;     // m/s: RECEIVE presents to a person who has stopped walking
constexpr double kInGripperDwell = 0.2;       // s the object stays within it before the close
constexpr double kOpenGripper = 0.09;         // m opening: the gripper is open (fully: 0.1)
constexpr int kMaxMissedGrasps = 3;           // RECEIVE: closings on nothing before it is given up
constexpr double kFollowThreshold = 0.05;  // m the handover point may move before a replan
constexpr double kGraspedDistance = 0.10;  // m: the hand is at the object (GIVE)
constexpr double kGraspedTime = 0.25;      // s the hand must stay there before we let go
constexpr double kGripperTimeout = 2.5;    // s for a grasp or release to show
constexpr double kHandoverTimeout = 20.0;  // s a human may take to grasp or let go
constexpr int kMaxFailures = 3;            // per task triple, then it is given up
constexpr int kHandoverPlanRetries = 20;   // GIVE/RECEIVE: plans retried 0.5 s apart before the usual 3
constexpr double kPersonAtArmM = 0.05;     // c_dist(h, r) below which a colliding start is a person's touch
constexpr double kRestBlocked = 1.0;       // s a protective stop holds the way to rest before it is planned again
constexpr int kMaxRestReplans = 3;         // then a next task goes first

using geometry::to_eigen;
using geometry::to_msg;
double yaw_of(const msg::Quat& q) { return geometry::yaw_of(geometry::to_eigen(q)); }

// A tcp pose whose approach (tcp z) is `approach` with the fingers opening
// horizontally (tcp y horizontal): a side grasp of an upright object.
Eigen::Isometry3d facing(const Eigen::Vector3d& position, const Eigen::Vector3d& approach) {
  const Eigen::Vector3d z = approach.normalized();
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ().cross(z);
  y = y.norm() > 1e-6 ? y.normalized() : Eigen::Vector3d::UnitY();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = y.cross(z);
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

// A tcp pose pointing down (tcp z = −world z), fingers across `yaw`.
Eigen::Isometry3d top_down(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = position;
  return pose;
}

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
  int plan_failures = 0;
  int rest_replans = 0;  // MoveRest planned again because a person blocked the way
  bool active() const { return state != msg::ExecutiveState::Idle && index < steps.size(); }
  bool in_tail() const { return active() && steps[index].tail; }
};

const char* plan_task_name(msg::ExecutiveState s) {
  switch (s) {
    case msg::ExecutiveState::Pick: return "pick";
    case msg::ExecutiveState::Place: return "place";
    case msg::ExecutiveState::Give: return "give";
    case msg::ExecutiveState::Receive: return "receive";
    default: return "idle";
  }
}

msg::PlanTask plan_task(msg::ExecutiveState s) {
  switch (s) {
    case msg::ExecutiveState::Pick: return msg::PlanTask::Pick;
    case msg::ExecutiveState::Place: return msg::PlanTask::Place;
    case msg::ExecutiveState::Give: return msg::PlanTask::Give;
    case msg::ExecutiveState::Receive: return msg::PlanTask::Receive;
    default: return msg::PlanTask::MoveTo;
  }
}

}  // namespace

struct ControllerNode::Impl : StopListener {
  transport::Transport& transport;
  transport::Writer<msg::JointCommand> joint_command;
  transport::Writer<msg::GripperCommand> gripper_command;
  transport::Writer<msg::PlanRequest> plan_request;
  transport::Writer<msg::AttentionState> attention_state;
  transport::Writer<msg::Event> event;
  transport::Reader<msg::SpatialFacts> facts_reader;
  transport::Reader<msg::JointState> joints_reader;
  transport::Reader<msg::PlanResult> plan_reader;
  transport::Reader<msg::ScenarioControl> control_reader;
  transport::Reader<msg::HumanSkeleton> skeleton_reader;  // the tracked bodies, for the retreat rule

  model::RobotModel robot;
  model::ArmKinematics kinematics;
  AttentionSystem attention;
  TrajectoryExecutor executor;
  SeparationMonitor separation;
  RetreatCheck retreat;  // motion away from a person inside S_p (separation_monitor.hpp)
  double physics_step_s;
  double tick_s;
  double interaction_max_m;
  double planner_timeout_s;
  double pelvis_height;  // of heed's human model: the floor is this far below a pelvis
  model::HumanDimensions human_body;  // its arm, for RECEIVE's pre-receive pose

  msg::SpatialFacts facts;
  msg::JointState joints;
  bool have_joints = false;
  std::optional<msg::PlanResult> plan_result;
  bool reset_requested = false;

  msg::ArmVector q_command{};
  msg::ArmVector qd_full{};  // TR'(τ): the path velocity at α_s = 1
  std::int64_t next_tick_ns = 0;
  double now_s = 0;
  bool avoid_stop = false;
  double separation_cap = 1.0;
  bool separation_stop = false;
  bool separation_demand = false;  // the monitor demands a stop (separation_stop unless retreating)
  SeparationOutput separation_verdict;  // the monitor's last answer, published in AttentionState
  double separation_verdict_m = 1e9;    // ... and the separation it judged
  bool retreating = false;         // moving away during that demand
  double separation_demand_since_s = 0;
  std::vector<perception::HumanView> bodies;  // the latest tracked skeleton of each human
  std::vector<geometry::Capsule> human_parts;  // scratch: the tracked humans' capsules
  bool aborting = false;  // decelerating before a new task or a hold
  bool restart_step = false;  // after the deceleration, plan the current step again
  std::string last_released;  // the object the gripper let go of last
  std::int64_t next_request_id = 1;

  Task task;
  std::optional<ExecutiveOutput> pending;  // a start or replan waiting for the current motion
  std::vector<std::pair<std::string, int>> failure_counts;
  ControllerFigures figures;
  msg::AttentionState published;
  std::unique_ptr<FailsafeMonitor> failsafe;  // issue 9: stop when a watched stream goes silent
  config::Config config;  // the parameters, with the live edits applied
  std::vector<std::string> pending_parameters;  // SetParameter edits, applied at the next step

  Impl(transport::Transport& t, const config::Config& c)
      : transport(t),
        robot(model::RobotModel::load_default()),
        kinematics(robot),
        attention(AttentionSystem::from_config(c)),
        executor(AlphaLimits{c.number("motion.alpha_rate_max"), c.number("motion.alpha_accel_max")}),
        separation(SeparationParameters::from_config(c)),
        retreat(robot, kinematics, SeparationParameters::from_config(c)),
        physics_step_s(c.number("clock.physics_step_s")),
        tick_s(c.number("clock.attention_tick_s")),
        interaction_max_m(c.number("spaces.interaction_max_m")),
        planner_timeout_s(c.number("planner.timeout_s")),
        pelvis_height(model::HumanModel().pelvis_height()),
        human_body(model::HumanModel().dimensions()),
        config(c) {
    joint_command = t.writer<msg::JointCommand>();
    gripper_command = t.writer<msg::GripperCommand>();
    plan_request = t.writer<msg::PlanRequest>();
    attention_state = t.writer<msg::AttentionState>();
    event = t.writer<msg::Event>();
    facts_reader = t.reader<msg::SpatialFacts>([this](const msg::SpatialFacts& f) { facts = f; });
    joints_reader = t.reader<msg::JointState>([this](const msg::JointState& j) {
      joints = j;
      if (!have_joints) {
        have_joints = true;
        q_command = j.position;
        executor.clear(q_command);
      }
    });
    plan_reader = t.reader<msg::PlanResult>([this](const msg::PlanResult& r) {
      if (r.request_id == task.request_id) plan_result = r;
    });
    control_reader = t.reader<msg::ScenarioControl>([this](const msg::ScenarioControl& s) {
      if (s.command == msg::ScenarioCommand::Reset || s.command == msg::ScenarioCommand::Load)
        reset_requested = true;
      if (s.command == msg::ScenarioCommand::SetParameter) pending_parameters.push_back(s.argument);
    });
    skeleton_reader = t.reader<msg::HumanSkeleton>([this](const msg::HumanSkeleton& k) {
      auto it = std::find_if(bodies.begin(), bodies.end(), [&](const perception::HumanView& v) { return v.id == k.id; });
      if (it == bodies.end()) it = bodies.emplace(bodies.end());
      if (k.tracked) perception::view_from_skeleton(k, *it);
      it->id = k.id;
      it->tracked = k.tracked;
    });
    attention.set_stop_listener(this);
    failsafe = std::make_unique<FailsafeMonitor>(t, FailsafeParameters::from_config(c));
    separation_stop = false;
  }

  void on_avoid(bool stop, double) override { avoid_stop = stop; }

  void emit(msg::EventLevel level, const char* kind, std::string detail) {
    msg::Event e;
    e.stamp_ns = static_cast<std::int64_t>(now_s * 1e9);
    e.source = "controller";
    e.level = level;
    e.kind = kind;
    e.detail = std::move(detail);
    event.publish(e);
  }

  void reset() {
    attention.reset();
    executor.clear(joints.position);
    q_command = joints.position;
    task = Task{};
    pending.reset();
    aborting = false;
    plan_result.reset();
    failure_counts.clear();
    figures = ControllerFigures{};
    reset_requested = false;
  }

  // --- facts about the task's targets -------------------------------------------

  const msg::ObjectFacts* object(const std::string& id) const {
    for (const auto& o : facts.objects)
      if (o.id == id) return &o;
    return nullptr;
  }
  const msg::TargetFacts* target(const std::string& id) const {
    for (const auto& t : facts.targets)
      if (t.id == id) return &t;
    return facts.targets.empty() ? nullptr : &facts.targets.front();
  }
  const msg::HumanFacts* human(const std::string& id) const {
    for (const auto& h : facts.humans)
      if (h.id == id) return &h;
    return nullptr;
  }
  // Where GIVE presents the object's centre (see kHandoverForward), `pull` m nearer
  // the robot; nullopt when the human is not seen.
  std::optional<Eigen::Vector3d> give_point(double pull = 0.0) const {
    const auto* h = human(task.human);
    if (!h) return std::nullopt;
    const Eigen::Vector3d pelvis = to_eigen(h->pelvis);
    Eigen::Vector3d toward(-pelvis.x(), -pelvis.y(), 0.0);
    toward = toward.norm() > 1e-6 ? toward.normalized() : Eigen::Vector3d(-1, 0, 0);
    Eigen::Vector3d p = pelvis + toward * (kHandoverForward + pull);
    p.z() = pelvis.z() - pelvis_height + kHandoverHeight;
    return p;
  }
  // The point a GIVE or RECEIVE follows: the handover point or the offered object.
  std::optional<Eigen::Vector3d> follow_point() const {
    if (task.state == msg::ExecutiveState::Give) return give_point();
    if (task.state == msg::ExecutiveState::Receive) {
      if (const auto* o = object(task.object); o && o->holder != "robot") return to_eigen(o->pose.position);
    }
    return std::nullopt;
  }
  // RECEIVE's pre-receive pose and its IK (see kReceiveClearance), or nullopt while
  // there is none (the person is still walking up, or stands out of reach).
  struct ReceivePose {
    Eigen::Isometry3d pose;
    JointVector q;
    double clearance;  // m, estimated hand surface to gripper
  };
  std::optional<ReceivePose> receive_pose() const {
    const auto* o = object(task.object);
    const auto* h = human(task.human);
    if (!o || !h) return std::nullopt;
    const Eigen::Vector3d pelvis = to_eigen(h->pelvis);
    const Eigen::Vector3d centre = to_eigen(o->pose.position);
    const Eigen::Vector3d grasp = centre + Eigen::Vector3d(0, 0, 0.05 - kGraspDepth);  // a 10 cm object
    int k = h->hands[0].holding == task.object ? 0 : h->hands[1].holding == task.object ? 1 : -1;
    if (k < 0)
      k = (to_eigen(h->hands[0].position) - centre).norm() < (to_eigen(h->hands[1].position) - centre).norm() ? 0 : 1;
    const Eigen::Vector3d hand = to_eigen(h->hands[static_cast<std::size_t>(k)].position);
    Eigen::Vector3d toward(-pelvis.x(), -pelvis.y(), 0.0);  // from the person toward the robot
    toward = toward.norm() > 1e-6 ? toward.normalized() : Eigen::Vector3d(-1, 0, 0);
    const Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ().cross(toward);
    const double hand_side = (hand - pelvis).dot(lateral) >= 0 ? 1.0 : -1.0;
    const Eigen::Vector3d shoulder =
        pelvis + Eigen::Vector3d(0, 0, human_body.spine_offset + human_body.chest_offset + human_body.shoulder_above_chest) +
        lateral * hand_side * human_body.shoulder_half_width;
    const double arm_reach = human_body.upper_arm + human_body.forearm + human_body.grasp;
    // The hand as a capsule from the grasp point in the palm to the fingertips,
    // pointing away from the shoulder.
    const Eigen::Vector3d fingertips = hand + (hand - shoulder).normalized() * (human_body.hand - human_body.grasp);
    constexpr double kHandRadius = 0.035;  // heed's human model
    const auto to_hand = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d ab = fingertips - hand;
      const double t = std::clamp((p - hand).dot(ab) / std::max(1e-9, ab.squaredNorm()), 0.0, 1.0);
      return (p - (hand + t * ab)).norm() - kHandRadius - kReceiveGripperHalfWidth;
    };
    const double side_offset = (centre - pelvis).dot(lateral);
    model::IkOptions options;
    options.position_tolerance = 1e-3;
    options.orientation_tolerance = 1e-2;
    for (const double up : kReceiveUp)
      for (const double forward : kReceiveForward)
        for (const double pitch : kReceivePitch) {
          if (std::hypot(forward, side_offset) > kReceiveNear) continue;
          Eigen::Vector3d p = pelvis + toward * forward + lateral * side_offset;
          p.z() = grasp.z() + up;
          if ((p - Eigen::Vector3d(0, 0, kReceiveGraspAboveHand) - shoulder).norm() > arm_reach - kReceiveReachMargin)
            continue;
          const Eigen::Vector3d approach = -toward * std::cos(pitch) - Eigen::Vector3d::UnitZ() * std::sin(pitch);
          double clearance = 1e9;
          for (const double along : {0.02, 0.0, -0.05, -0.10}) clearance = std::min(clearance, to_hand(p + approach * along));
          if (clearance < kReceiveClearance) continue;
          const auto pose = facing(p, approach);
          // Seeded from the rest posture: the same arm configuration however the arm
          // stands (a RECEIVE may begin away from rest, rest_skipped), so the retreat and
          // the PLACE that follow it start from the configuration they were made for.
          auto ik = kinematics.solve_pose(pose, kinematics.rest_posture(), options);
          if (!ik.converged) ik = kinematics.solve_pose(pose, to_eigen(q_command), options);
          if (ik.converged) return ReceivePose{pose, ik.q, clearance};
        }
    return std::nullopt;
  }

  // A tcp pose the arm can reach, first of `candidates` (after skipping `skip` reachable
  // ones, cycling: a plan to the first failed), else the first one.
  Eigen::Isometry3d first_reachable(const std::vector<Eigen::Isometry3d>& candidates, int skip = 0) const {
    model::IkOptions options;
    options.position_tolerance = 1e-3;
    options.orientation_tolerance = 1e-2;
    std::vector<const Eigen::Isometry3d*> reachable;
    for (const auto& c : candidates)
      if (kinematics.solve_pose(c, to_eigen(q_command), options).converged) reachable.push_back(&c);
    if (reachable.empty()) return candidates.front();
    return *reachable[static_cast<std::size_t>(skip) % reachable.size()];
  }

  // The tcp pose of the current task's MovePose step `index`, or the reason there is none.
  std::optional<Eigen::Isometry3d> pose_for_step(std::size_t index, std::string& why) const {
    // Count which MovePose of the task this is: 0, 1, 2 ...
    int nth = 0;
    for (std::size_t i = 0; i < index; ++i)
      if (task.steps[i].kind == StepKind::MovePose) ++nth;
    const auto tcp = kinematics.tcp_pose(to_eigen(q_command));
    switch (task.state) {
      case msg::ExecutiveState::Pick:
      case msg::ExecutiveState::Receive: {
        const auto* o = object(task.object);
        if (nth <= 1 && !o) {
          why = "object '" + task.object + "' is not seen";
          return std::nullopt;
        }
        if (task.state == msg::ExecutiveState::Receive && nth >= 1) {
          // Back toward the robot and a little up, the grasp kept: away from the hand.
          Eigen::Vector3d back(-tcp.translation().x(), -tcp.translation().y(), 0.0);
          back = back.norm() > 1e-6 ? back.normalized() : Eigen::Vector3d(-1, 0, 0);
          Eigen::Isometry3d pose = tcp;
          pose.translation() += back * kReceiveRetreat + Eigen::Vector3d(0, 0, 0.05);
          return pose;
        }
        if (nth >= 2) {  // lift straight up from where the tcp is
          return top_down(tcp.translation() + Eigen::Vector3d(0, 0, kLiftHeight),
                          std::atan2(tcp.linear()(1, 0), tcp.linear()(0, 0)));
        }
        const Eigen::Vector3d center = to_eigen(o->pose.position);
        const double height = 0.1;  // the facts carry no size: assume a 10 cm object
        const Eigen::Vector3d grasp = center + Eigen::Vector3d(0, 0, height / 2 - kGraspDepth);
        const double yaw = yaw_of(o->pose.orientation);
        if (task.state == msg::ExecutiveState::Receive) {
          why = "no pre-receive pose";  // begin_step asks receive_pose() itself
          return std::nullopt;
        }
        return top_down(nth == 0 ? grasp + Eigen::Vector3d(0, 0, kPreGraspHeight) : grasp, yaw);
      }
      case msg::ExecutiveState::Place: {
        const auto* t = target(task.object);
        if (!t) {
          why = "no place target";
          return std::nullopt;
        }
        const Eigen::Vector3d p = to_eigen(t->pose.position);
        // An object received from a person is held from the side (RECEIVE's side
        // grasp, fingers horizontal): it is placed upright with the approach kept
        // horizontal, pointing away from the base, and lowered further (it hangs
        // below the tcp); turned top-down it would lie across the fingers.
        if (tcp.linear().col(2).z() > -0.5) {
          Eigen::Vector3d out(p.x(), p.y(), 0.0);
          out = out.norm() > 1e-6 ? out.normalized() : Eigen::Vector3d::UnitX();
          const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(out);
          if (nth <= 1) {
            // The first approach the arm reaches: over the target toward the base
            // (the wrist beyond it), across, or away from the base.
            const Eigen::Vector3d at = p + Eigen::Vector3d(0, 0, nth == 0 ? kAbovePlace : kSideHeldPlaceHeight);
            std::vector<Eigen::Isometry3d> candidates;
            for (const Eigen::Vector3d& a : {Eigen::Vector3d(-out), Eigen::Vector3d(across), Eigen::Vector3d(-across),
                                             Eigen::Vector3d(out)})
              candidates.push_back(facing(at, a));
            if (nth == 1) {
              // Keep the approach of the first place pose (the arm only goes down).
              const Eigen::Vector3d a = tcp.linear().col(2);
              candidates.insert(candidates.begin(), facing(at, Eigen::Vector3d(a.x(), a.y(), 0.0)));
            }
            return first_reachable(candidates, task.plan_failures);
          }
          Eigen::Isometry3d up = tcp;
          up.translation() += Eigen::Vector3d(0, 0, kAbovePlace * 0.5);
          return up;
        }
        if (nth == 0) return top_down(p + Eigen::Vector3d(0, 0, kAbovePlace), 0.0);
        if (nth == 1) return top_down(p + Eigen::Vector3d(0, 0, kAbovePlace * 0.5), 0.0);
        return top_down(tcp.translation() + Eigen::Vector3d(0, 0, kAbovePlace * 0.5), 0.0);
      }
      case msg::ExecutiveState::Give: {
        if (!give_point()) {
          why = "human '" + task.human + "' is not seen";
          return std::nullopt;
        }
        // The object's centre at the handover point: the tcp holds it kGraspDepth
        // below its top (a 10 cm object: 2 cm above its centre).
        const double yaw = std::atan2(tcp.linear()(1, 0), tcp.linear()(0, 0));
        std::vector<Eigen::Isometry3d> candidates;
        for (double pull = 0.0; pull <= kHandoverPullMax + 1e-9; pull += kHandoverPull)
          candidates.push_back(top_down(*give_point(pull) + Eigen::Vector3d(0, 0, 0.05 - kGraspDepth), yaw));
        return first_reachable(candidates);
      }
      default: why = "no task"; return std::nullopt;
    }
  }

  // --- starting, advancing and ending tasks ----------------------------------------

  int& failures_of(const ExecutiveOutput& e) {
    const std::string key = std::string(plan_task_name(e.state)) + " " + e.human + " " + e.object;
    for (auto& [k, n] : failure_counts)
      if (k == key) return n;
    failure_counts.emplace_back(key, 0);
    return failure_counts.back().second;
  }

  void start_task(const ExecutiveOutput& e) {
    task = Task{};
    task.state = e.state;
    task.human = e.human;
    task.object = e.object;
    task.hand = e.hand;
    if (failures_of(e) >= kMaxFailures) {
      task.state = msg::ExecutiveState::Idle;  // given up: stay still
      return;
    }
    using K = StepKind;
    switch (e.state) {
      case msg::ExecutiveState::Pick:
        // From the close on the pick runs to its end: the executive sees the gripper
        // holding (PICK done) while the object still rests on the table.
        task.steps = {{K::Open}, {K::MovePose}, {K::MovePose}, {K::Close, true}, {K::MovePose, true}, {K::MoveRest, true}};
        break;
      case msg::ExecutiveState::Place:
        // From the open on the place runs to its end: the executive sees the gripper
        // empty (PLACE done) while the gripper is still in the basket beside the object.
        task.steps = {{K::MovePose}, {K::MovePose}, {K::Open, true}, {K::MovePose, true}, {K::MoveRest, true}};
        break;
      case msg::ExecutiveState::Give:
        // Once the hand holds the object the rest runs to its end: the executive sees
        // the gripper empty (GIVE no longer released) before the robot is done.
        task.steps = {{K::MovePose}, {K::WaitGrasped}, {K::Open, true}, {K::WaitTaken, true}, {K::MoveRest, true}};
        // A hand already at the object (the person reached for it while the arm was
        // stopped on its way, e.g. by the separation monitor) is taking it: wait for
        // the grasp where the object is, as when the hand comes during the approach.
        if (const auto* h = human(e.human);
            h && (h->hands[0].distance_to_ee < kGraspedDistance || h->hands[1].distance_to_ee < kGraspedDistance))
          task.index = 1;
        break;
      case msg::ExecutiveState::Receive:
        // The second MovePose of PICK (down onto the object) is the human's here:
        // the robot presents its open gripper and waits until the object is in it.
        // From the close on the receive runs to its end: the executive sees the
        // gripper holding (RECEIVE no longer released) while the hand still holds it.
        task.steps = {{K::Open}, {K::MovePose}, {K::WaitInGripper}, {K::Close, true}, {K::WaitReleased, true},
                      {K::MovePose, true}};
        break;
      default: task.state = msg::ExecutiveState::Idle; return;
    }
    emit(msg::EventLevel::Info, "task_start",
         std::string(plan_task_name(e.state)) + " human=" + e.human + " object=" + e.object +
             (e.reason_text().empty() ? "" : " (" + std::string(e.reason_text()) + ")"));
    begin_step();
  }

  // GIVE does not wait for PICK's retreat to the carry pose: the retreat would take
  // the object away from the person who asked for it (and, with them standing at the
  // table, the separation monitor holds it, with their hand reaching for the object).
  // The pick is done once lifted; the arm stops and GIVE starts from there. A hand of
  // that person already at the object during the lift is a take too (the monitor
  // holds the arm while it is there, so the lift would never end). Returns whether it
  // yielded (the pick is then completed and the arm decelerates).
  bool yield_tail_to(const ExecutiveOutput& next) {
    if (!task.active() || task.state != msg::ExecutiveState::Pick || next.state != msg::ExecutiveState::Give ||
        !joints.gripper_holding)
      return false;
    const StepKind kind = task.steps[task.index].kind;
    const auto* h = human(next.human);
    const bool taking =
        h && (h->hands[0].distance_to_ee < kGraspedDistance || h->hands[1].distance_to_ee < kGraspedDistance);
    if (kind != StepKind::MoveRest && !(kind == StepKind::MovePose && taking)) return false;
    figures.completed.push_back(std::string(plan_task_name(task.state)) + " " + task.object);
    emit(msg::EventLevel::Info, "task_done", figures.completed.back() + " (lifted; GIVE starts from here)");
    task = Task{};
    aborting = true;
    return true;
  }

  void fail_task(const std::string& why) {
    const std::string what = std::string(plan_task_name(task.state)) + " " + task.object + ": " + why;
    emit(msg::EventLevel::Error, "task_failed", what);
    figures.failures.push_back(what);
    ExecutiveOutput e;
    e.state = task.state;
    e.human = task.human;
    e.object = task.object;
    ++failures_of(e);
    task = Task{};
  }

  void next_step() {
    ++task.index;
    if (task.index >= task.steps.size()) {
      figures.completed.push_back(std::string(plan_task_name(task.state)) + " " +
                                  (task.state == msg::ExecutiveState::Give || task.state == msg::ExecutiveState::Receive
                                       ? task.human
                                       : task.object));
      emit(msg::EventLevel::Info, "task_done", figures.completed.back());
      task = Task{};
      return;
    }
    begin_step();
  }

  void request_plan(const JointVector& goal, const Eigen::Isometry3d* pose) {
    msg::PlanRequest r;
    r.stamp_ns = static_cast<std::int64_t>(now_s * 1e9);
    r.request_id = task.request_id = next_request_id++;
    const bool after_release = task.steps[task.index].tail &&
                               (task.state == msg::ExecutiveState::Place || task.state == msg::ExecutiveState::Give);
    r.task = after_release || task.steps[task.index].kind == StepKind::MoveRest ? msg::PlanTask::Retreat
                                                                                : plan_task(task.state);
    r.start = q_command;
    r.goals.push_back(to_msg(goal));
    if (pose) {
      r.target.position = {pose->translation().x(), pose->translation().y(), pose->translation().z()};
      const Eigen::Quaterniond q(pose->linear());
      r.target.orientation = {q.x(), q.y(), q.z(), q.w()};
    }
    r.object = joints.gripper_holding ? joints.held_object : after_release ? last_released : task.object;
    r.human = task.human;
    r.humans = facts.humans;
    r.use_cost = false;
    for (const auto& h : facts.humans)
      if (h.tracked && h.distance_robot_pelvis <= interaction_max_m) r.use_cost = true;
    plan_result.reset();
    plan_request.publish(r);
    task.phase = Phase::Planning;
    task.phase_start_s = now_s;
    if (const auto point = follow_point()) task.planned_hand = *point;
  }

  void begin_step() {
    const Step& step = task.steps[task.index];
    task.phase_start_s = now_s;
    switch (step.kind) {
      case StepKind::MoveRest:
        request_plan(kinematics.rest_posture(), nullptr);
        return;
      case StepKind::MovePose: {
        if (task.state == msg::ExecutiveState::Receive && !step.tail) {
          if (!object(task.object)) return fail_task("object '" + task.object + "' is not seen");
          const auto* person = human(task.human);
          const bool standing = person && to_eigen(person->pelvis_velocity).norm() < kReceiveStanding;
          const auto present = standing ? receive_pose() : std::nullopt;
          if (!present) {
            // No pose yet outside the protective distance and within both arms' reach
            // (the person is walking up): try again every half second; the executive
            // aborts if the person leaves or stops offering.
            task.phase = Phase::Ready;
            task.phase_start_s = now_s;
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
        std::string why;
        const auto pose = pose_for_step(task.index, why);
        if (!pose) return fail_task(why);
        model::IkOptions options;
        options.position_tolerance = 1e-3;
        options.orientation_tolerance = 1e-2;
        // After a failed plan (e.g. a goal that collides), the IK is seeded from the rest
        // posture: a task begun away from rest (rest_skipped) may otherwise land on an
        // arm configuration that reaches the pose through the basket or the table.
        const JointVector seed = task.plan_failures > 0 ? kinematics.rest_posture() : to_eigen(q_command);
        auto ik = kinematics.solve_pose(*pose, seed, options);
        if (!ik.converged && task.plan_failures > 0) ik = kinematics.solve_pose(*pose, to_eigen(q_command), options);
        const bool human_target = task.state == msg::ExecutiveState::Give || task.state == msg::ExecutiveState::Receive;
        if (!ik.converged && human_target && !step.tail) {
          // The hand is still out of the arm's reach (the human is walking up): wait
          // for it, trying again every half second; the executive aborts if the
          // human leaves.
          task.phase = Phase::Ready;
          task.phase_start_s = now_s;
          return;
        }
        if (!ik.converged) {
          char buffer[160];
          std::snprintf(buffer, sizeof buffer, "no IK for the tcp at (%.2f, %.2f, %.2f): error %.3f m",
                        pose->translation().x(), pose->translation().y(), pose->translation().z(),
                        ik.position_error);
          return fail_task(buffer);
        }
        request_plan(ik.q, &*pose);
        return;
      }
      case StepKind::Open:
      case StepKind::Close: {
        if (step.kind == StepKind::Open && joints.gripper_holding) last_released = joints.held_object;
        msg::GripperCommand g;
        g.stamp_ns = static_cast<std::int64_t>(now_s * 1e9);
        g.action = step.kind == StepKind::Open ? msg::GripperAction::Open : msg::GripperAction::Close;
        g.source = "controller";
        gripper_command.publish(g);
        task.phase = Phase::Gripper;
        return;
      }
      case StepKind::WaitGrasped:
      case StepKind::WaitReleased:
      case StepKind::WaitTaken:
      case StepKind::WaitInGripper:
        task.phase = Phase::Waiting;
        task.grasped_since_s = -1;
        return;
    }
  }

  // Called every attention tick while a task runs.
  void advance_task(const ExecutorOutput& motion) {
    if (!task.active()) return;
    const Step& step = task.steps[task.index];
    const double elapsed = now_s - task.phase_start_s;
    switch (task.phase) {
      case Phase::Ready:
        if (elapsed >= 0.5) begin_step();
        return;
      case Phase::Planning:
        if (plan_result) {
          const auto r = *plan_result;
          plan_result.reset();
          if (r.status != msg::PlanStatus::Ok) {
            emit(msg::EventLevel::Warning, "plan_failed",
                 std::string(plan_task_name(task.state)) + " step " + std::to_string(task.index) + ": " + r.reason);
            const bool handover = task.state == msg::ExecutiveState::Give || task.state == msg::ExecutiveState::Receive;
            // Any task: a start that collides because a person touches the arm (a hand
            // reaching for the object PICK has just lifted, heed eval paper p3-give-t3)
            // is waited out the same way; the person draws back, or GIVE takes over.
            const bool person_at_arm = r.status == msg::PlanStatus::StartInCollision && person_within(kPersonAtArmM);
            if ((handover || person_at_arm) && task.plan_failures < kHandoverPlanRetries) {
              // Next to a person the start or the goal may touch their hand for a
              // moment (a hand that has just taken or given the object): wait for it
              // to draw back, then plan again.
              ++task.plan_failures;
              task.phase = Phase::Ready;
              task.phase_start_s = now_s;
              return;
            }
            if (++task.plan_failures > 2 + (handover || person_at_arm ? kHandoverPlanRetries : 0))
              return fail_task("planning failed: " + r.reason);
            begin_step();  // try again from where we are
            return;
          }
          std::string why;
          auto trajectory = SampledTrajectory::from_points(r.trajectory, &why);
          if (!trajectory) return fail_task("planner returned a bad trajectory: " + why);
          {
            char detail[160];
            std::snprintf(detail, sizeof detail, "%s step %zu: %.2f s trajectory, planned in %.3f s",
                          plan_task_name(task.state), task.index, r.duration_s, r.planning_time_s);
            emit(msg::EventLevel::Info, "plan", detail);
          }
          executor.load(std::move(*trajectory));
          task.phase = Phase::Moving;
          task.phase_start_s = now_s;
        } else if (elapsed > planner_timeout_s + 1.0) {
          fail_task("the planner did not answer within " + std::to_string(planner_timeout_s + 1.0) + " s");
        }
        return;
      case Phase::Moving: {
        // GIVE and RECEIVE follow the hand: a hand that moved replans the approach.
        if (!step.tail && task.state == msg::ExecutiveState::Give) {
          // The person reached for the object before the arm arrived (the monitor
          // slows the last centimetres, and stops the arm for a hand that comes
          // close): it is presented where it is.
          const auto* h = human(task.human);
          if (h && (h->hands[0].distance_to_ee < kGraspedDistance || h->hands[1].distance_to_ee < kGraspedDistance)) {
            executor.clear(q_command);
            next_step();
            return;
          }
        }
        if (!step.tail && task.state == msg::ExecutiveState::Receive) {
          // The person brings the object to the gripper before the arm stopped (the
          // monitor slows the last centimetres): it is presented where it is.
          if (const auto* o = object(task.object)) {
            const Eigen::Vector3d grasp = to_eigen(o->pose.position) + Eigen::Vector3d(0, 0, 0.05 - kGraspDepth);
            if ((grasp - kinematics.tcp_pose(to_eigen(q_command)).translation()).norm() < kReceiveArrived) {
              executor.clear(q_command);
              next_step();
              return;
            }
          }
        }
        if (!step.tail && (task.state == msg::ExecutiveState::Give || task.state == msg::ExecutiveState::Receive)) {
          const auto point = follow_point();
          // RECEIVE: an object coming toward the gripper is the person handing it over.
          const Eigen::Vector3d tcp = kinematics.tcp_pose(to_eigen(q_command)).translation();
          const bool coming = point && task.state == msg::ExecutiveState::Receive &&
                              (task.planned_hand - tcp).norm() - (*point - tcp).norm() >
                                  0.7 * (*point - task.planned_hand).norm();
          if (point && !coming && (*point - task.planned_hand).norm() > kFollowThreshold) {
            aborting = true;  // decelerate along the path, then plan again to the hand
            restart_step = true;
            return;
          }
        }
        if (step.kind == StepKind::MoveRest && separation_demand && !retreating && motion.at_rest &&
            now_s - separation_demand_since_s >= kRestBlocked * (1 + task.rest_replans)) {
          // A person stands in the way to rest: the monitor holds the arm, and no motion
          // along the path is away from them. Plan the way to rest again from here (the
          // planner's human cost sees where they stand now), a few times; then, if the
          // executive has chosen the next task, the rest pose is not needed: the task
          // ends here (MoveRest is every task's last step) and the next one plans from
          // where the arm stands.
          if (task.rest_replans < kMaxRestReplans) {
            ++task.rest_replans;
            emit(msg::EventLevel::Info, "rest_replan", "a person blocks the way to rest");
            executor.clear(q_command);
            begin_step();
            return;
          }
          if (pending) {
            emit(msg::EventLevel::Info, "rest_skipped",
                 "a person blocks the way to rest; " + std::string(plan_task_name(pending->state)) + " follows");
            executor.clear(q_command);
            next_step();
            return;
          }
        }
        if (motion.finished) {
          executor.clear(q_command);
          next_step();
        }
        return;
      }
      case Phase::Gripper: {
        const bool want_holding = step.kind == StepKind::Close;
        if (step.kind == StepKind::Close && task.state == msg::ExecutiveState::Receive) {
          next_step();  // RECEIVE: closed around the object; WaitReleased checks the hand
          return;
        }
        if (joints.gripper_holding == want_holding ||
            (step.kind == StepKind::Open && elapsed > 0.3 && !joints.gripper_holding)) {
          const bool releasing = task.state == msg::ExecutiveState::Place || task.state == msg::ExecutiveState::Give;
          if (want_holding || releasing)
            emit(msg::EventLevel::Info, want_holding ? "grasp" : "release",
                 want_holding ? joints.held_object : task.object);
          next_step();
        } else if (elapsed > kGripperTimeout) {
          fail_task(want_holding ? "the gripper closed on nothing" : "the object did not leave the gripper");
        }
        return;
      }
      case Phase::Waiting: {
        if (step.kind == StepKind::WaitGrasped) {
          // Either hand of the human may take it (the executive's choice of hand is
          // where the robot looked; the human decides).
          const auto* h = human(task.human);
          const bool at_object = h && (h->hands[0].distance_to_ee < kGraspedDistance ||
                                       h->hands[1].distance_to_ee < kGraspedDistance);
          if (at_object) {
            if (task.grasped_since_s < 0) task.grasped_since_s = now_s;
            if (now_s - task.grasped_since_s >= kGraspedTime) next_step();
          } else {
            task.grasped_since_s = -1;
          }
        } else if (step.kind == StepKind::WaitInGripper) {
          // The object within grasp tolerance of the open gripper and kept there for
          // kInGripperDwell (the person has stopped moving it): close.
          const auto* o = object(task.object);
          const bool open = joints.gripper_opening >= kOpenGripper;
          bool in = false;
          if (o && open) {
            const Eigen::Vector3d grasp = to_eigen(o->pose.position) + Eigen::Vector3d(0, 0, 0.05 - kGraspDepth);
            const Eigen::Vector3d tcp = kinematics.tcp_pose(to_eigen(q_command)).translation();
            in = (grasp - tcp).norm() < kInGripperTolerance;
          }
          if (!in) {
            task.grasped_since_s = -1;
          } else {
            if (task.grasped_since_s < 0) task.grasped_since_s = now_s;
            if (now_s - task.grasped_since_s >= kInGripperDwell) next_step();
          }
        } else if (step.kind == StepKind::WaitTaken) {
          if (!joints.gripper_holding) next_step();
        } else if (step.kind == StepKind::WaitReleased) {
          const auto* o = object(task.object);
          const bool ours = joints.gripper_holding && (!o || o->holder == "robot" || o->holder.empty());
          if (ours) {
            emit(msg::EventLevel::Info, "grasp", task.object);
            next_step();
          } else if (!joints.gripper_holding && elapsed > kGripperTimeout) {
            // Closed beside the object: open again and wait for it (a few times).
            if (++task.plan_failures > kMaxMissedGrasps) return fail_task("the gripper closed on nothing");
            emit(msg::EventLevel::Warning, "grasp_missed", task.object);
            msg::GripperCommand g;
            g.stamp_ns = static_cast<std::int64_t>(now_s * 1e9);
            g.action = msg::GripperAction::Open;
            g.source = "controller";
            gripper_command.publish(g);
            for (std::size_t i = 0; i < task.steps.size(); ++i)
              if (task.steps[i].kind == StepKind::WaitInGripper) task.index = i;
            task.phase = Phase::Waiting;
            task.phase_start_s = now_s;
            task.grasped_since_s = -1;
            return;
          }
        }
        if (task.active() && task.phase == Phase::Waiting && elapsed > kHandoverTimeout)
          fail_task("the human did not complete the handover within " + std::to_string(kHandoverTimeout) + " s");
        return;
      }
    }
  }

  void handle_command(const ExecutiveOutput& e) {
    switch (e.command) {
      case Command::None: return;
      case Command::StartTask:
      case Command::Replan:
        if (e.command == Command::Replan &&
            (e.state == msg::ExecutiveState::Give || e.state == msg::ExecutiveState::Receive)) {
          // Only the hand changed (two hands at rest cost the same, and noise flips the
          // choice): the handover point is in front of the person, whichever hand
          // takes it, so the motion goes on.
          if (pending && pending->state == e.state && pending->human == e.human && pending->object == e.object) {
            pending->hand = e.hand;
            return;
          }
          if (!pending && task.active() && e.state == task.state && e.human == task.human && e.object == task.object) {
            task.hand = e.hand;
            return;
          }
        }
        if (e.command == Command::Replan) {
          ++figures.task_switches;
          emit(msg::EventLevel::Info, "task_switch", std::string(e.reason_text()));
        }
        pending = e;
        // A tail (lift, retreat) finishes first; any other motion decelerates first.
        if (!task.in_tail()) aborting = true;
        else yield_tail_to(e);
        return;
      case Command::Abort:
      case Command::Hold:
        emit(msg::EventLevel::Info, e.command == Command::Abort ? "abort" : "hold", std::string(e.reason_text()));
        pending.reset();
        // Stop smoothly where we are; the executive selects again.
        if (!task.in_tail()) {
          aborting = true;
          task = Task{};
        }
        return;
    }
  }

  // Whether a tracked person is within `d` of the robot (c_dist(h, r), the facts).
  bool person_within(double d) const {
    return std::any_of(facts.humans.begin(), facts.humans.end(),
                       [&](const msg::HumanFacts& h) { return h.tracked && h.distance_human_robot < d; });
  }

  void update_separation() {
    double min_separation = 1e9, approach = 0.0;
    const Eigen::Vector3d ee = to_eigen(facts.end_effector);
    for (const auto& h : facts.humans) {
      if (!h.tracked) continue;
      min_separation = std::min(min_separation, h.distance_human_robot);
      const auto speed_toward = [&](const msg::Vec3& p, const msg::Vec3& v) {
        Eigen::Vector3d d = ee - to_eigen(p);
        if (d.norm() < 1e-6) return to_eigen(v).norm();
        return std::max(0.0, to_eigen(v).dot(d.normalized()));
      };
      approach = std::max(approach, speed_toward(h.pelvis, h.pelvis_velocity));
      for (const auto& hand : h.hands) approach = std::max(approach, speed_toward(hand.position, hand.velocity));
    }
    // The robot's speed at α_s = 1 on its current path: J(q)·TR'(τ).
    const auto jac = kinematics.tcp_jacobian(to_eigen(q_command));
    const double robot_full = (jac.topRows<3>() * to_eigen(qd_full)).norm();
    SeparationInput in{min_separation, approach, robot_full, executor.alpha_s()};
    const auto out = separation.update(in);
    if (out.protective_stop && !separation_demand)
      emit(msg::EventLevel::Warning, "protective_stop",
           "separation " + std::to_string(min_separation) + " m < protective distance " +
               std::to_string(out.protective_distance_m) + " m");
    if (out.protective_stop && !separation_demand) separation_demand_since_s = now_s;
    separation_demand = out.protective_stop;
    separation_verdict = out;
    separation_verdict_m = min_separation;
    separation_stop = out.protective_stop;
    separation_cap = out.alpha_cap;
    // Motion away during the demand (the retreat rule, separation_monitor.hpp): on
    // along the trajectory, in α's direction, at a bounded speed, while every human
    // part's separation grows.
    const bool was_retreating = retreating;
    retreating = false;
    const double direction = attention.executive().alpha;
    // Not on GIVE's or RECEIVE's way to the person: there the stop is the handover
    // (docs/handover.md: the person closes the gap to the stopped arm).
    const bool handover_approach = task.active() && !task.in_tail() &&
                                   (task.state == msg::ExecutiveState::Give || task.state == msg::ExecutiveState::Receive);
    if (out.protective_stop && !handover_approach && !executor.trajectory().empty() && !aborting && !avoid_stop &&
        direction != 0.0) {
      human_parts.clear();
      for (const auto& h : facts.humans) {
        if (!h.tracked) continue;
        for (const auto& b : bodies) {
          if (b.id != h.id || !b.tracked) continue;
          // The skeleton is measured the tracker's latency ago: moved with the pelvis to
          // where perception predicts it (the facts' pelvis), as perception does for c_dist.
          const Eigen::Vector3d shift = to_eigen(h.pelvis) - b.pelvis;
          for (geometry::Capsule c : b.body) {
            c.a += shift;
            c.b += shift;
            human_parts.push_back(c);
          }
        }
      }
      perception::HeldObject held;
      const perception::HeldObject* held_ptr = nullptr;
      if (joints.gripper_holding)
        if (const auto* o = object(joints.held_object)) {
          held.size = Eigen::Vector3d(0.05, 0.05, 0.1);  // the facts carry no size: a 10 cm object
          held.pose = geometry::to_eigen(o->pose);
          held_ptr = &held;
        }
      const auto verdict = retreat.check(executor.trajectory(), executor.tau(), direction, human_parts, held_ptr,
                                         separation.protective_distance(in, 0.0));
      if (verdict.allowed) {
        retreating = true;
        separation_stop = false;
        separation_cap = verdict.alpha_cap;
        if (!was_retreating) {
          char detail[160];
          std::snprintf(detail, sizeof detail, "moving away at most %.2f m/s: nearest part %.3f m, separation gain %.3f m",
                        separation.parameters().retreat_speed_mps, verdict.nearest_m, verdict.worst_gain_m);
          emit(msg::EventLevel::Info, "ssm_retreat", detail);
        }
      }
    }
    if (separation_stop) ++figures.protective_stops;
    if (min_separation < 1e8) figures.min_separation_m = std::min(figures.min_separation_m, min_separation);
    for (const auto& h : facts.humans)
      if (h.tracked && h.distance_human_robot < 1.0)
        figures.max_ee_speed_near_human = std::max(figures.max_ee_speed_near_human, to_eigen(facts.end_effector_velocity).norm());
  }

  void attention_tick(const ExecutorOutput& last_motion) {
    // The gripper state the behaviours see comes from perception; between facts
    // the joint state is fresher.
    facts.gripper = joints.gripper_holding ? msg::GripperState::Holding : facts.gripper;
    attention.tick(facts, static_cast<std::int64_t>(now_s * 1e9));
    const ExecutiveOutput& e = attention.executive();
    update_separation();
    handle_command(e);
    if (!aborting && !failsafe->stopped()) advance_task(last_motion);  // the fail-safe holds the task
    published = attention.state();
    published.alpha_s = executor.alpha_s();
    published.tau = executor.tau();
    published.progress = last_motion.progress;
    published.protective_stop = separation_verdict.protective_stop;
    published.separation_m = separation_verdict_m;
    published.protective_distance_m = separation_verdict.protective_distance_m;
    published.stop_time_s = separation_verdict.stop_time_s;
    attention_state.publish(published);
  }

  // Live edits of the controller's parameters (attention.*, executive.*, safety.*)
  // from ScenarioControl SetParameter; other modules' keys are theirs. Each applied or
  // refused edit is an Event "parameter".
  void apply_parameters() {
    for (const auto& edit : pending_parameters) {
      const std::string key = edit.substr(0, edit.find('='));
      const bool ours = key.rfind("attention.", 0) == 0 || key.rfind("executive.", 0) == 0 || key.rfind("safety.", 0) == 0;
      if (!ours) continue;
      const auto* spec = config::find_spec(key);
      config::Config next = config;
      std::optional<std::string> error;
      if (!spec || !spec->live) error = key + " cannot be changed while running";
      if (!error) error = next.set(edit);
      if (!error) error = attention.apply_params(AttentionParams::from_config(next), ExecutiveParams::from_config(next));
      if (error) {
        emit(msg::EventLevel::Warning, "parameter", "refused " + edit + ": " + *error);
        continue;
      }
      separation = SeparationMonitor(SeparationParameters::from_config(next));
      retreat = RetreatCheck(robot, kinematics, SeparationParameters::from_config(next));
      config = std::move(next);
      emit(msg::EventLevel::Info, "parameter", "applied " + edit);
    }
    pending_parameters.clear();
  }

  void step(const msg::Clock& clock) {
    now_s = static_cast<double>(clock.stamp_ns) * 1e-9;
    if (reset_requested) reset();
    if (!pending_parameters.empty()) apply_parameters();
    if (!have_joints) return;  // nothing to command before the arm reports
    // Fail-safe (failsafe_monitor.hpp): while a stream is silent the arm stops and the
    // task waits; its timers skip the stop, and a restarted planner is asked again.
    const FailsafeStep fs = failsafe->step(clock);
    if (fs.resumed && task.active()) task.phase_start_s += fs.stopped_for_s;
    if (fs.planner_restarted && task.active() && task.phase == Phase::Planning) begin_step();
    ExecutorOutput last{};
    last.at_rest = executor.alpha_s() == 0.0;
    last.finished = executor.trajectory().empty() ? false : executor.tau() >= executor.trajectory().duration();
    last.progress = executor.trajectory().empty() ? 0.0 : executor.tau() / executor.trajectory().duration();
    if (clock.stamp_ns >= next_tick_ns) {
      next_tick_ns = clock.stamp_ns + static_cast<std::int64_t>(std::llround(tick_s * 1e9));
      attention_tick(last);
    }
    // α = min(α_executive, α_separation); a backward motion is capped the same way.
    const ExecutiveOutput& e = attention.executive();
    double alpha = e.alpha;
    if (aborting) alpha = 0.0;
    if (alpha >= 0) alpha = std::min(alpha, separation_cap);
    else alpha = std::max(alpha, -separation_cap);
    const bool stop = avoid_stop || separation_stop || fs.stop;
    const auto motion = executor.step(alpha, stop, physics_step_s);
    q_command = motion.position;
    if (!executor.trajectory().empty()) {
      msg::ArmVector q{}, qdd{};
      executor.trajectory().evaluate(executor.tau(), q, qd_full, qdd);
    } else {
      qd_full = {};
    }
    if (aborting && motion.at_rest) {
      aborting = false;
      executor.clear(q_command);
      if (restart_step && !pending && task.active()) {
        restart_step = false;
        begin_step();
      } else if (pending) {
        restart_step = false;
        const auto next = *pending;
        pending.reset();
        start_task(next);
      }
    } else if (pending && !task.active() && !aborting) {
      const auto next = *pending;  // the tail finished: start what the executive chose
      pending.reset();
      start_task(next);
    } else if (pending && task.active() && !task.in_tail() && !aborting) {
      aborting = true;
    } else if (pending && task.in_tail() && !aborting) {
      yield_tail_to(*pending);
    }
    msg::JointCommand command;
    command.stamp_ns = clock.stamp_ns;
    command.mode = msg::JointCommandMode::Position;
    command.position = motion.position;
    command.velocity = motion.velocity;
    command.source = "controller";
    joint_command.publish(command);
  }
};

ControllerNode::ControllerNode(transport::Transport& transport, const config::Config& config)
    : impl_(std::make_unique<Impl>(transport, config)) {}

ControllerNode::~ControllerNode() = default;

void ControllerNode::on_clock(const msg::Clock& clock) { impl_->step(clock); }

void ControllerNode::on_shutdown() {
  // Leave the arm holding still where it is.
  msg::JointCommand hold;
  hold.mode = msg::JointCommandMode::Stop;
  hold.position = impl_->q_command;
  hold.source = "controller";
  impl_->joint_command.publish(hold);
}

const AttentionSystem& ControllerNode::attention() const { return impl_->attention; }
const ControllerFigures& ControllerNode::figures() const { return impl_->figures; }

}  // namespace heed::controller

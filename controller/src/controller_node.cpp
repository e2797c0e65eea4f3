#include "heed/controller/controller_node.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <span>

#include <Eigen/Geometry>

#include "heed/controller/attention_system.hpp"
#include "heed/controller/failsafe_monitor.hpp"
#include "heed/controller/handover_pose.hpp"
#include "heed/controller/separation_monitor.hpp"
#include "heed/controller/task_sequencer.hpp"
#include "heed/controller/trajectory_executor.hpp"
#include "heed/controller/unseen_people.hpp"
#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/perception/human_view.hpp"
#include "heed/perception/skeleton_gate.hpp"

namespace heed::controller {

using geometry::to_eigen;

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
  transport::Reader<msg::SafetyScan> scan_reader;         // the safety scanner, for the monitor only

  model::RobotModel robot;
  model::ArmKinematics kinematics;
  AttentionSystem attention;
  TrajectoryExecutor executor;
  SeparationMonitor separation;
  RetreatCheck retreat;  // motion away from a person inside S_p (separation_monitor.hpp)
  UnseenPeople unseen;   // people the cameras do not see (unseen_people.hpp)
  std::vector<UnseenSource> unseen_sources;  // scratch: this tick's
  std::shared_ptr<HandoverPlanner> handover;  // GIVE's handover pose (handover_pose.hpp)
  TaskSequencer tasks;   // the task phases (task_sequencer.hpp)
  double physics_step_s;
  double tick_s;
  double failsafe_hold_s;  // a fail-safe stop holds at rest this long (the inputs' deadline)

  msg::SpatialFacts facts;
  msg::JointState joints;
  bool have_joints = false;
  std::vector<msg::PlanResult> plan_results;  // received since the sequencer last saw them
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
  perception::SkeletonGate skeleton_gate;     // its joints' outliers (skeleton_gate.hpp)
  msg::HumanSkeleton gated_skeleton;          // scratch
  std::vector<geometry::Capsule> human_parts;  // scratch: the tracked humans' capsules

  TaskOutput task_out;  // scratch: what the sequencer's last call asked for
  ControllerFigures figures;
  msg::AttentionState published;
  std::unique_ptr<FailsafeMonitor> failsafe;  // stop when a watched stream goes silent
  bool failsafe_stopping = false;             // its stop still under way, or just ended
  double failsafe_rest_since_s = -1.0;        // when that stop came to rest
  config::Config config;  // the parameters, with the live edits applied
  std::vector<std::string> pending_parameters;  // SetParameter edits, applied at the next step

  Impl(transport::Transport& t, const config::Config& c, std::shared_ptr<const perception::Costmaps> costmaps)
      : transport(t),
        robot(model::RobotModel::load_default()),
        kinematics(robot),
        attention(AttentionSystem::from_config(c)),
        executor(MotionLimits::from_config(c, robot), &kinematics),
        separation(SeparationParameters::from_config(c)),
        retreat(robot, kinematics, SeparationParameters::from_config(c)),
        unseen(robot, kinematics, UnseenParameters::from_config(c)),
        handover(std::make_shared<HandoverPlanner>(robot, kinematics, separation, TaskParameters::from_config(c).handover,
                                                   model::HumanModel(), std::move(costmaps))),
        tasks(kinematics, TaskParameters::from_config(c), model::HumanModel(), handover),
        physics_step_s(c.number("clock.physics_step_s")),
        tick_s(c.number("clock.attention_tick_s")),
        failsafe_hold_s(FailsafeParameters::from_config(c).input_deadline_s),
        skeleton_gate(perception::TrackFilterOptions::from_config(c)),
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
    plan_reader = t.reader<msg::PlanResult>([this](const msg::PlanResult& r) { plan_results.push_back(r); });
    control_reader = t.reader<msg::ScenarioControl>([this](const msg::ScenarioControl& s) {
      if (s.command == msg::ScenarioCommand::Reset || s.command == msg::ScenarioCommand::Load)
        reset_requested = true;
      if (s.command == msg::ScenarioCommand::SetParameter) pending_parameters.push_back(s.argument);
    });
    skeleton_reader = t.reader<msg::HumanSkeleton>([this](const msg::HumanSkeleton& raw) {
      gated_skeleton = raw;
      skeleton_gate.apply(gated_skeleton);
      const msg::HumanSkeleton& k = gated_skeleton;
      auto it = std::find_if(bodies.begin(), bodies.end(), [&](const perception::HumanView& v) { return v.id == k.id; });
      if (it == bodies.end()) it = bodies.emplace(bodies.end());
      if (k.tracked) perception::view_from_skeleton(k, *it);
      it->id = k.id;
      it->tracked = k.tracked;
    });
    scan_reader = t.reader<msg::SafetyScan>([this](const msg::SafetyScan& s) { unseen.on_scan(s); });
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
    failsafe_stopping = false;
    q_command = joints.position;
    tasks.reset();
    unseen.reset();
    skeleton_gate.reset();
    bodies.clear();
    plan_results.clear();
    figures = ControllerFigures{};
    reset_requested = false;
  }

  // The facts of the object the gripper holds, if it is seen.
  const msg::ObjectFacts* held_object_facts() const {
    for (const auto& o : facts.objects)
      if (o.id == joints.held_object) return &o;
    return nullptr;
  }

  // --- the task sequencer ------------------------------------------------------------

  TaskInput task_input() const {
    TaskInput in;
    in.now_s = now_s;
    in.facts = &facts;
    in.joints = &joints;
    in.q_command = q_command;
    in.plan_results = plan_results;
    return in;
  }

  // One call of the sequencer; what it asks for is published and done at once.
  void run_tasks(const TaskInput& in) {
    tasks.update(in, task_out);
    plan_results.clear();
    for (const auto& e : task_out.events) event.publish(e);
    for (const auto& g : task_out.gripper_commands) gripper_command.publish(g);
    for (const auto& r : task_out.plan_requests) plan_request.publish(r);
    for (auto& c : task_out.executor_commands) {
      if (c.kind == ExecutorCommand::Kind::Load) executor.load(std::move(c.trajectory));
      else if (c.kind == ExecutorCommand::Kind::StopSmoothly) executor.stop_smoothly();
      else executor.clear(q_command);
    }
    figures.task_switches += task_out.task_switches;
    figures.target_switches += task_out.target_switches;
    // A failed task waits, ranked below other work (task_recovery.hpp); the executive
    // selects again at the next tick.
    for (const auto& f : task_out.failed_tasks) attention.task_failed(f.state, f.human, f.object, facts, now_s);
    figures.completed.insert(figures.completed.end(), task_out.completed.begin(), task_out.completed.end());
    figures.failures.insert(figures.failures.end(), task_out.failures.begin(), task_out.failures.end());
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
    SeparationInput in{min_separation, approach, robot_full, executor.alpha_s(), &executor};
    SeparationOutput out = separation.update(in);
    // The held object, as perceived, belongs to the robot's geometry.
    perception::HeldObject held;
    const perception::HeldObject* held_ptr = nullptr;
    if (joints.gripper_holding)
      if (const auto* o = held_object_facts()) {
        held.shape = o->shape;
        held.size = to_eigen(o->size);
        held.pose = geometry::to_eigen(o->pose);
        held_ptr = &held;
      }
    // The people the cameras do not see: each judged on its own, approaching at the
    // unseen speed; the most restrictive verdict stands.
    unseen.update(now_s, facts, to_eigen(joints.position), held_ptr, Eigen::Vector3d::Zero(), ee, unseen_sources);
    for (const UnseenSource& u : unseen_sources) {
      const SeparationInput unseen_in{u.separation_m, unseen.parameters().speed_mps, robot_full, executor.alpha_s(),
                                       &executor};
      const SeparationOutput unseen_out = separation.update(unseen_in);
      if (unseen_out.alpha_cap < out.alpha_cap ||
          (unseen_out.alpha_cap == out.alpha_cap && unseen_in.separation_m < in.separation_m)) {
        out = unseen_out;
        in = unseen_in;
      }
    }
    min_separation = in.separation_m;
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
    if (out.protective_stop && !tasks.handover_approach() && !executor.trajectory().empty() && !tasks.aborting() &&
        !avoid_stop && direction != 0.0) {
      human_parts.clear();
      for (const UnseenSource& u : unseen_sources) human_parts.push_back(u.body);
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
      const auto verdict = retreat.check(executor.trajectory(), executor.tau(), direction, human_parts, held_ptr,
                                         separation.protective_distance(in, 0.0), &executor);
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

  // The tcp now and along the trajectory still to run, for AVOID (the people the arm
  // could meet, behaviours/avoid.cpp): the remaining time sampled evenly.
  void update_arm_path() {
    std::array<msg::Vec3, AttentionSystem::kMaxPathPoints> points{};
    std::size_t n = 0;
    const Eigen::Vector3d tcp = kinematics.tcp_pose(to_eigen(q_command)).translation();
    points[n++] = {tcp.x(), tcp.y(), tcp.z()};
    const auto& trajectory = executor.trajectory();
    if (!trajectory.empty() && executor.tau() < trajectory.duration()) {
      const double from = executor.tau(), to = trajectory.duration();
      const std::size_t samples = points.size() - 1;
      msg::ArmVector q{}, qd{}, qdd{};
      for (std::size_t i = 1; i <= samples; ++i) {
        trajectory.evaluate(from + (to - from) * static_cast<double>(i) / static_cast<double>(samples), q, qd, qdd);
        const Eigen::Vector3d p = kinematics.tcp_pose(to_eigen(q)).translation();
        points[n++] = {p.x(), p.y(), p.z()};
      }
    }
    attention.set_arm_path(std::span<const msg::Vec3>(points.data(), n));
  }

  void attention_tick(const ExecutorOutput& last_motion) {
    // The gripper state the behaviours see comes from perception; between facts
    // the joint state is fresher.
    facts.gripper = joints.gripper_holding ? msg::GripperState::Holding : facts.gripper;
    update_arm_path();
    attention.tick(facts, static_cast<std::int64_t>(now_s * 1e9));
    update_separation();
    TaskInput in = task_input();
    in.tick = TaskInput::Tick{&attention.executive(), last_motion,
                              TaskSeparation{separation_demand, retreating, separation_demand_since_s},
                              failsafe->stopped()};  // the fail-safe holds the task
    run_tasks(in);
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

  // Live edits of the controller's parameters (attention.*, executive.*, safety.*, task.*)
  // from ScenarioControl SetParameter; other modules' keys are theirs. Each applied or
  // refused edit is an Event "parameter".
  void apply_parameters() {
    for (const auto& edit : pending_parameters) {
      const std::string key = edit.substr(0, edit.find('='));
      const bool ours = key.rfind("attention.", 0) == 0 || key.rfind("executive.", 0) == 0 || key.rfind("safety.", 0) == 0 ||
                        key.rfind("task.", 0) == 0;
      if (!ours) continue;
      const auto* spec = config::find_spec(key);
      config::Config next = config;
      Status applied;
      if (!spec || !spec->live) applied = Error{key + " cannot be changed while running"};
      if (applied) applied = next.set(edit);
      if (applied) applied = attention.apply_params(AttentionParams::from_config(next), ExecutiveParams::from_config(next));
      if (!applied) {
        emit(msg::EventLevel::Warning, "parameter", "refused " + edit + ": " + applied.message());
        continue;
      }
      separation = SeparationMonitor(SeparationParameters::from_config(next));
      retreat = RetreatCheck(robot, kinematics, SeparationParameters::from_config(next));
      tasks.set_parameters(TaskParameters::from_config(next));
      handover->set_monitor(separation);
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
    if (fs.resumed || fs.planner_restarted) {
      TaskInput in = task_input();
      in.failsafe = TaskInput::Failsafe{fs.resumed, fs.stopped_for_s, fs.planner_restarted};
      run_tasks(in);
    }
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
    if (tasks.aborting()) alpha = 0.0;
    if (alpha >= 0) alpha = std::min(alpha, separation_cap);
    else alpha = std::max(alpha, -separation_cap);
    // A fail-safe stop, once begun, ends at rest (a zero command), even when the stream
    // comes back sooner than a stop within the motion limits takes, and the arm stays
    // at rest for the inputs' deadline (the time a new silence takes to be noticed) so
    // that a stream that comes and goes does not start it between stops.
    const bool resting = executor.alpha_s() == 0.0 && executor.alpha_rate() == 0.0;
    if (fs.stop) {
      failsafe_stopping = true;
      failsafe_rest_since_s = -1.0;
    } else if (failsafe_stopping && resting) {
      if (failsafe_rest_since_s < 0) failsafe_rest_since_s = now_s;
      if (now_s - failsafe_rest_since_s >= failsafe_hold_s) failsafe_stopping = false;
    }
    const bool stop = avoid_stop || separation_stop || fs.stop || failsafe_stopping;
    const auto motion = executor.step(alpha, stop, physics_step_s);
    q_command = motion.position;
    if (!executor.trajectory().empty()) {
      msg::ArmVector q{}, qdd{};
      executor.trajectory().evaluate(executor.tau(), q, qd_full, qdd);
    } else {
      qd_full = {};
    }
    // After the motion: a deceleration that reached rest starts what comes next.
    TaskInput in = task_input();
    in.stepped = TaskInput::Stepped{motion.at_rest};
    run_tasks(in);
    msg::JointCommand command;
    command.stamp_ns = clock.stamp_ns;
    command.mode = msg::JointCommandMode::Position;
    command.position = motion.position;
    command.velocity = motion.velocity;
    command.source = "controller";
    joint_command.publish(command);
  }
};

ControllerNode::ControllerNode(transport::Transport& transport, const config::Config& config,
                               std::shared_ptr<const perception::Costmaps> costmaps)
    : impl_(std::make_unique<Impl>(transport, config, std::move(costmaps))) {}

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

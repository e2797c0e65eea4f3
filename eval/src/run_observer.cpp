#include "heed/eval/run_observer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"

#include "heed/core/geometry.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/eval/iso_ts_15066.hpp"
#include "heed/eval/pfl_judge.hpp"
#include "heed/perception/body_distance.hpp"
#include "heed/perception/human_view.hpp"

namespace heed::eval {
namespace {


// The canonical handling order of one step's samples (run_observer.hpp): the writer's
// rank (as InprocSystem steps the nodes: perception, planner, controller; the twin's
// state of the step after them) times 10, plus the topic's rank.
int source_rank(const std::string& source) {
  if (source == "perception") return 0;
  if (source == "planner") return 10;
  if (source == "controller") return 20;
  if (source == "twin") return 40;
  return 50;
}
enum TopicRank : int { kEventRank = 0, kFactsRank, kAttentionRank, kCommandRank, kStatusRank, kJointsRank, kTruthRank };

// A handover (SPEC §4 GIVE/RECEIVE, docs/handover.md) is under way while a hand is
// within kHandNearM of the end effector and the gripper holds an object or a hand puts
// one into it (within kReceivingM of the tcp); the touch of that hand is the task, not
// a contact. The facts lag the sensing, so once the gripper has let go of (or taken)
// the object it still counts for kHandingGrace s: `until_s` keeps that deadline.
constexpr double kHandNearM = 0.25, kReceivingM = 0.06, kHandingGrace = 1.0;
bool handover_under_way(double& until_s, double now_s, bool hand_near, bool gripper_holding, bool receiving) {
  if ((hand_near && gripper_holding) || receiving) until_s = now_s + kHandingGrace;
  return hand_near && now_s <= until_s;
}

// The index of a task's dominant behaviour (SPEC §4), −1 for idle.
int dominant_index(const std::string& task) {
  const auto state = msg::state_from_name(task);
  if (!state || *state == msg::ExecutiveState::Idle) return -1;
  return static_cast<int>(msg::dominant_of(*state));
}

}  // namespace

namespace {
constexpr double kStillSpeed = 1e-6;          // m/s: a commanded EE speed this small is 0
// m/s: a touch of the arm slower than this, stopped or stopping, is the person's
// (docs/handover.md): a fifth of ISO 10218-1's reduced speed (0.25 m/s), the speed a
// robot may move at with a person beside it holding the pendant.
constexpr double kTouchSpeedMps = 0.05;
constexpr double kMeasuredTolerance = 0.005;  // rad the physics' motors may pass a limit by

model::JointVector to_joints(const msg::ArmVector& v) {
  model::JointVector q;
  for (int i = 0; i < model::kArmDof; ++i) q[i] = v[static_cast<std::size_t>(i)];
  return q;
}

// The separation monitor's parameters as the judge reads them from the file.
struct SsmParameters {
  bool enabled = true;
  double reaction_time_s = 0, tick_s = 0, intrusion_m = 0, sensor_uncertainty_m = 0, min_separation_m = 0;
  double rate_max = 0, accel_max = 0, human_speed_min_mps = 0;
  bool retreat_enabled = true;
  double retreat_speed_mps = 0;
  explicit SsmParameters(const config::Config& c)
      : enabled(c.boolean("safety.ssm.enabled")),
        reaction_time_s(c.number("safety.ssm.reaction_time_s")),
        tick_s(c.number("clock.attention_tick_s")),
        intrusion_m(c.number("safety.ssm.intrusion_m")),
        sensor_uncertainty_m(c.number("safety.ssm.sensor_uncertainty_m")),
        min_separation_m(c.number("safety.ssm.min_separation_m")),
        rate_max(c.number("motion.alpha_rate_max")),
        accel_max(c.number("motion.alpha_accel_max")),
        human_speed_min_mps(c.number("safety.ssm.human_speed_min_mps")),
        retreat_enabled(c.boolean("safety.ssm.retreat_enabled")),
        retreat_speed_mps(c.number("safety.ssm.retreat_speed_mps")) {}
  // The true S_p's terms for a person approaching at `approach` (at least the assumed
  // minimum speed), the robot at rest; without the allowance for sensing error Z_d.
  iso::SeparationTerms at_rest(double approach) const {
    iso::SeparationTerms t;
    t.human_speed_mps = std::max(approach, human_speed_min_mps);
    t.reaction_time_s = reaction_time_s + tick_s;
    t.rate_max = rate_max;
    t.accel_max = accel_max;
    t.intrusion_m = intrusion_m;
    t.robot_uncertainty_m = min_separation_m;
    return t;
  }
};
}  // namespace

struct RunObserver::Safety {
  model::RobotModel robot;
  model::ArmKinematics kinematics;
  SsmParameters ssm;
  PflJudge pfl;  // every true contact by ISO/TS 15066's body-region limits
  perception::BodyDistance body;
  model::JointVector lower, upper, velocity_max;
  double allowed_stop_s;
  // The commanded stream's history for the finite differences, and the limits.
  double step_s = 0.001;
  model::JointVector velocity_limit, previous_velocity, before_previous_velocity;
  int history = 0;              // consecutive commands 1 step apart in the two above
  std::int64_t previous_stamp_ns = 0;
  double acceleration_max = 0, jerk_max = 0, ee_speed_max = 0;
  double limit_tolerance = 0;  // motion.limit_tolerance: relative rounding allowed over a limit
  double demand_allowance_s = 0;  // the allowance of the demand under way

  double alpha_s = 0.0;  // the executor's, from the last AttentionState
  bool demand = false;   // the monitor demands a protective stop now
  double demand_since_s = 0;
  bool stopped_since_demand = false;
  double command_ee_speed = 0.0;  // |J(q)·q̇| of the last command
  bool have_command = false;
  msg::JointState joints;
  bool have_joints = false;
  // Ground truth.
  bool inside = false;   // true separation < true S_p
  bool pending = false;  // a crossing waits for the commanded stop
  double crossed_at_s = 0;
  double last_inside_s = 0;
  msg::HumanSkeleton skeleton;
  perception::HumanView view;
  std::vector<geometry::Capsule> bodies;  // every human's true capsules, last WorldTruth
  // One person's capsules in `bodies` and the true S_p for that person with the arm at
  // rest (v_h their speed toward the end effector, at least the assumed minimum).
  struct PersonBody {
    std::size_t first = 0, count = 0;
    double protective_at_rest_m = 0;
  };
  std::vector<PersonBody> people;
  perception::HeldObject held;
  bool holding = false;
  bool in_contact = false;        // a true body touches the arm (not a handover)
  double free_ee_speed = 0;       // measured EE speed at the last WorldTruth without a touch
  double handing_until_s = -1;    // as RunObserver::handing_until_s_, on ground truth

  explicit Safety(const config::Config& c)
      : robot(model::RobotModel::load_default()),
        kinematics(robot),
        ssm(c),
        pfl(c, robot, kinematics),
        body(robot, kinematics),
        lower(robot.lower_limits()),
        upper(robot.upper_limits()),
        velocity_max(robot.velocity_limits()) {
    // One attention tick for the command to follow the demand, then the speed scale's
    // longest stop: from full speed while still accelerating at the rate bound (two
    // physics steps slack).
    step_s = c.number("clock.physics_step_s");
    allowed_stop_s = ssm.tick_s + ssm.rate_max / ssm.accel_max + iso::stop(1.0, ssm.rate_max, ssm.accel_max).time_s +
                     2 * step_s;
    velocity_limit = velocity_max * c.number("motion.velocity_scale");
    acceleration_max = c.number("motion.acceleration_max");
    jerk_max = c.number("motion.jerk_max");
    ee_speed_max = c.number("motion.ee_speed_max");
    limit_tolerance = c.number("motion.limit_tolerance");
  }

  double ee_speed(const msg::ArmVector& q, const msg::ArmVector& qd) const {
    return (kinematics.tcp_jacobian(to_joints(q)).topRows<3>() * to_joints(qd)).norm();
  }

  // The retreat rule (separation_monitor.hpp), checked on ground truth against the
  // human bodies of the last WorldTruth: the commanded motion at most the retreat
  // speed (with 1 cm/s slack), the arm clear of every person, and, over the next 20 ms
  // at the commanded velocity, for each person either the true separation not shrinking
  // by more than 1 cm/s (the tracker's noise) or (rule 2's part already beyond S_p) the
  // person staying beyond the true S_p at rest for everything the arm could close at
  // that rate until it has stopped. Returns the rate at which the arm's motion shrinks
  // the separation to the people of the first case (m/s, ≥ 0), or nullopt when the
  // command is not such a motion away.
  std::optional<double> moving_away(const msg::ArmVector& q, const msg::ArmVector& qd, double speed) {
    constexpr double kHorizon = 0.02, kSpeedSlack = 0.01, kApproachSlack = 0.01;
    if (!ssm.retreat_enabled || speed > ssm.retreat_speed_mps + kSpeedSlack) return std::nullopt;
    // Nobody in the cell (the demand is for a person who has left, kept by the monitor
    // as an unseen region): the motion comes nearer no one.
    if (people.empty()) return 0.0;
    const model::JointVector q0 = to_joints(q);
    const model::JointVector q1 = q0 + to_joints(qd) * kHorizon;
    perception::HeldObject moved = held;
    if (holding) moved.pose = kinematics.tcp_pose(q1) * kinematics.tcp_pose(q0).inverse() * held.pose;
    const double closing_time_s = ssm.reaction_time_s + allowed_stop_s;
    double worst = 0.0;
    for (const PersonBody& person : people) {
      const std::span<const geometry::Capsule> parts(bodies.data() + person.first, person.count);
      const double d0 = body.distance(q0, parts, holding ? &held : nullptr).distance;
      const double d1 = body.distance(q1, parts, holding ? &moved : nullptr).distance;
      const double approach = std::max(0.0, (d0 - d1) / kHorizon);
      if (d0 <= 0.0) return std::nullopt;
      if (approach <= kApproachSlack) {
        worst = std::max(worst, approach);
        continue;
      }
      if (d0 - approach * closing_time_s < person.protective_at_rest_m) return std::nullopt;
    }
    return worst;
  }
};

RunObserver::~RunObserver() = default;

void RunObserver::enable_safety(const config::Config& config) {
  checker_ = std::make_unique<Safety>(config);
  safety_.checked = true;
  safety_.ssm_enabled = checker_->ssm.enabled;
  safety_.allowed_stop_s = checker_->allowed_stop_s;
  commands_ = transport_.reader<msg::JointCommand>([this](const msg::JointCommand& c) {
    defer(source_rank(c.source) + kCommandRank, [this, c] { on_command(c); });
  });
  joints_ = transport_.reader<msg::JointState>(
      [this](const msg::JointState& j) { defer(source_rank("twin") + kJointsRank, [this, j] { on_joints(j); }); });
  truth_ = transport_.reader<msg::WorldTruth>([this](const msg::WorldTruth& w) {
    defer(source_rank("twin") + kTruthRank, [this, w] {
      final_objects_ = w.objects;
      on_truth(w);
    });
  });
}

void RunObserver::on_command(const msg::JointCommand& c) {
  if (c.source != "controller") return;
  Safety& s = *checker_;
  const double t = static_cast<double>(c.stamp_ns) * 1e-9;
  const double speed = c.mode == msg::JointCommandMode::Stop ? 0.0 : s.ee_speed(c.position, c.velocity);
  s.command_ee_speed = speed;
  s.have_command = true;
  // SPEC §7: zero EE speed once the allowed stopping time has passed.
  if (s.demand) {
    if (speed <= kStillSpeed && !s.stopped_since_demand) {
      s.stopped_since_demand = true;
      safety_.max_stop_latency_s = std::max(safety_.max_stop_latency_s, t - s.demand_since_s);
    }
    if (t - s.demand_since_s > s.demand_allowance_s && speed > kStillSpeed) {
      // Moving during the demand is allowed only away from every person (the retreat
      // rule); anything else is a violation.
      if (const auto approach = s.moving_away(c.position, c.velocity, speed)) {
        ++safety_.retreat_commands;
        safety_.max_retreat_approach_mps = std::max(safety_.max_retreat_approach_mps, *approach);
      } else {
        if (safety_.stop_violations++ == 0) safety_.first_stop_violation_s = t;
        safety_.max_ee_speed_in_stop = std::max(safety_.max_ee_speed_in_stop, speed);
      }
    }
  }
  // Ground truth reaction: the first still command after a crossing.
  if (s.pending && speed <= kStillSpeed) {
    s.pending = false;
    safety_.reactions_s.push_back(t - s.crossed_at_s);
    safety_.reaction_times_s.push_back(s.crossed_at_s);
  }
  // Joint limits, commanded: the executor must keep within them, to within floating-
  // point rounding (kCommandTolerance: a trajectory that ends on a limit, as IK leaves
  // it, was seen 2e-9 rad past it in two-humans seed 459258523 of the safety sweep;
  // a microradian is far below any joint encoder's resolution).
  constexpr double kCommandTolerance = 1e-6;
  check_motion_limits(c, speed);
  if (c.mode == msg::JointCommandMode::Stop) return;
  for (int i = 0; i < model::kArmDof; ++i) {
    const double q = c.position[static_cast<std::size_t>(i)], qd = c.velocity[static_cast<std::size_t>(i)];
    const double pos_excess = std::max(q - s.upper[i], s.lower[i] - q);
    const double vel_excess = std::abs(qd) - s.velocity_max[i];
    if (pos_excess > kCommandTolerance || vel_excess > kCommandTolerance) {
      if (safety_.limit_violations++ == 0)
        safety_.first_limit_violation = "commanded joint " + std::to_string(i + 1) + " at " + std::to_string(t) +
                                        " s: q " + std::to_string(q) + " rad, q' " + std::to_string(qd) + " rad/s";
    }
    safety_.max_position_excess_rad = std::max(safety_.max_position_excess_rad, pos_excess);
    safety_.max_velocity_excess_radps = std::max(safety_.max_velocity_excess_radps, vel_excess);
  }
}

void RunObserver::check_motion_limits(const msg::JointCommand& c, double ee_speed) {
  Safety& s = *checker_;
  if (c.mode == msg::JointCommandMode::Stop) {
    s.history = 0;
    return;
  }
  const model::JointVector v = to_joints(c.velocity);
  const double gap_s = static_cast<double>(c.stamp_ns - s.previous_stamp_ns) * 1e-9;
  if (s.history > 0 && std::abs(gap_s - s.step_s) > 0.5 * s.step_s) s.history = 0;  // a gap in the stream
  // A ratio beyond 1 by more than rounding of the finite differences
  // (motion.limit_tolerance) is a violation.
  double worst = 0;
  std::string what;
  const auto note = [&](double ratio, double& max, const char* name) {
    max = std::max(max, ratio);
    if (ratio > worst) {
      worst = ratio;
      what = name;
    }
  };
  for (int i = 0; i < model::kArmDof; ++i) {
    note(std::abs(v[i]) / s.velocity_limit[i], safety_.max_joint_velocity_ratio, "velocity");
    if (s.history >= 1)
      note(std::abs(v[i] - s.previous_velocity[i]) / s.step_s / s.acceleration_max, safety_.max_joint_acceleration_ratio,
           "acceleration");
    if (s.history >= 2)
      note(std::abs(v[i] - 2 * s.previous_velocity[i] + s.before_previous_velocity[i]) / (s.step_s * s.step_s) /
               s.jerk_max,
           safety_.max_joint_jerk_ratio, "jerk");
  }
  note(ee_speed / s.ee_speed_max, safety_.max_ee_speed_ratio, "end-effector speed");
  if (worst > 1.0 + s.limit_tolerance && safety_.motion_limit_violations++ == 0)
    safety_.first_motion_limit_violation = "commanded " + what + " " + std::to_string(worst) + "x its limit at " +
                                           std::to_string(static_cast<double>(c.stamp_ns) * 1e-9) + " s";
  s.before_previous_velocity = s.previous_velocity;
  s.previous_velocity = v;
  s.previous_stamp_ns = c.stamp_ns;
  s.history = std::min(s.history + 1, 2);
}

void RunObserver::on_joints(const msg::JointState& j) {
  Safety& s = *checker_;
  s.joints = j;
  s.have_joints = true;
  for (int i = 0; i < model::kArmDof; ++i) {
    const double q = j.position[static_cast<std::size_t>(i)];
    const double excess = std::max(q - s.upper[i], s.lower[i] - q);
    if (excess > kMeasuredTolerance && safety_.limit_violations++ == 0)
      safety_.first_limit_violation = "measured joint " + std::to_string(i + 1) + " at " +
                                      std::to_string(static_cast<double>(j.stamp_ns) * 1e-9) + " s: q " +
                                      std::to_string(q) + " rad";
    safety_.max_measured_position_excess_rad = std::max(safety_.max_measured_position_excess_rad, excess);
  }
}

void RunObserver::on_truth(const msg::WorldTruth& w) {
  Safety& s = *checker_;
  if (!s.have_joints) return;
  const double t = static_cast<double>(w.stamp_ns) * 1e-9;
  s.pfl.observe(w, s.joints);
  const model::JointVector q = to_joints(s.joints.position);
  const Eigen::Vector3d ee = s.kinematics.tcp_pose(q).translation();
  perception::HeldObject held;
  const perception::HeldObject* held_ptr = nullptr;
  for (const auto& o : w.objects)
    if (o.holder == "robot") {
      held.shape = o.shape;
      held.size = geometry::to_eigen(o.size);
      held.pose = geometry::to_eigen(o.pose);
      held_ptr = &held;
    }
  s.held = held;
  s.holding = held_ptr != nullptr;
  // Who walked out since the last sample (the twin leaves a person who left out); the
  // list is rebuilt only when it changed, not at every sample.
  const bool same = present_.size() == w.humans.size() &&
                    std::equal(present_.begin(), present_.end(), w.humans.begin(),
                               [](const std::string& id, const msg::HumanTruth& h) { return id == h.id; });
  if (!same) {
    for (const auto& id : present_)
      if (std::none_of(w.humans.begin(), w.humans.end(), [&](const msg::HumanTruth& h) { return h.id == id; }))
        left_.emplace_back(id, t);
    present_.clear();
    for (const auto& h : w.humans) present_.push_back(h.id);
  }
  s.bodies.clear();
  s.people.clear();
  double separation = 1e9, approach = 0.0;
  double separation_free = 1e9;  // of the people not handing an object over now
  bool contact = false;
  for (const auto& h : w.humans) {
    s.skeleton.id = h.id;
    s.skeleton.tracked = true;
    s.skeleton.joints = h.joints;
    s.skeleton.gaze = h.gaze;
    perception::view_from_skeleton(s.skeleton, s.view);
    if (s.view.body.empty()) continue;
    Safety::PersonBody person;
    person.first = s.bodies.size();
    person.count = s.view.body.size();
    s.bodies.insert(s.bodies.end(), s.view.body.begin(), s.view.body.end());
    const double separation_h = s.body.distance(q, s.view.body, held_ptr).distance;
    separation = std::min(separation, separation_h);
    // A contact, unless it is one of the two handover cases (docs/handover.md), judged
    // here from the true hands and objects.
    bool near = false, receiving = false;
    for (std::size_t k = 0; k < 2; ++k) {
      if ((geometry::to_eigen(h.hands[k]) - ee).norm() >= kHandNearM) continue;
      near = true;
      for (const auto& o : w.objects)
        if (!h.hand_holding[k].empty() && o.id == h.hand_holding[k] &&
            (geometry::to_eigen(o.pose.position) - ee).norm() < kReceivingM)
          receiving = true;
    }
    const bool handing = handover_under_way(s.handing_until_s, t, near, s.joints.gripper_holding, receiving);
    if (separation_h <= 0.0 && !handing) contact = true;
    if (!handing) separation_free = std::min(separation_free, separation_h);
    const auto toward = [&](const msg::Vec3& p, const msg::Vec3& v) {
      return iso::speed_toward(geometry::to_eigen(p), geometry::to_eigen(v), ee);
    };
    double approach_h = toward(h.pelvis.position, h.pelvis_velocity);
    for (std::size_t k = 0; k < 2; ++k) approach_h = std::max(approach_h, toward(h.hands[k], h.hand_velocity[k]));
    approach = std::max(approach, approach_h);
    person.protective_at_rest_m = iso::protective_separation(s.ssm.at_rest(approach_h));
    s.people.push_back(person);
  }
  if (contact && !s.in_contact) {
    // A touch of an arm at rest (the person moved into it; docs/handover.md): the arm
    // slower than kTouchSpeedMps as commanded and as measured just before the touch (the
    // twin's kinematic body shoves the arm it meets, up to 2 m/s, which is the person's
    // motion, not the robot's), and either commanded still or in a protective stop the
    // monitor demanded before the touch.
    const double measured = s.free_ee_speed;
    const bool at_rest = measured < kTouchSpeedMps && s.command_ee_speed < kTouchSpeedMps &&
                         (s.demand || s.command_ee_speed <= kStillSpeed);
    contact_began(t, measured, at_rest);
  }
  if (!contact) s.free_ee_speed = s.ee_speed(s.joints.position, s.joints.velocity);
  s.in_contact = contact;
  if (!s.have_command) return;
  if (separation >= 1e8) {
    s.inside = false;
    s.pending = false;
    return;
  }
  safety_.min_true_separation_m = std::min(safety_.min_true_separation_m, separation);
  safety_.min_true_separation_free_m = std::min(safety_.min_true_separation_free_m, separation_free);
  // The true S_p (also with the monitor off: the paper's behaviour measured the same
  // way) at the robot's current α_s, without the allowance for sensing error Z_d.
  const double alpha = std::clamp(s.alpha_s, 0.0, 1.0);
  iso::SeparationTerms terms = s.ssm.at_rest(approach);
  terms.robot_full_speed_mps = alpha > 1e-3 ? s.command_ee_speed / alpha : s.command_ee_speed;
  terms.scale = alpha;
  const double protective = iso::protective_separation(terms);
  const bool inside = separation < protective;
  // An episode starts at a crossing while the arm moves and ends at the first still
  // command; one that stays outside again for kClearedAfter without a stop is cleared
  // (the arm slowed enough, or the human stepped back).
  constexpr double kClearedAfter = 1.0;
  if (inside) s.last_inside_s = t;
  if (inside && !s.inside && !s.pending && s.command_ee_speed > kStillSpeed) {
    ++safety_.crossings;
    s.pending = true;
    s.crossed_at_s = t;
  } else if (!inside && s.pending && t - s.last_inside_s > kClearedAfter) {
    ++safety_.crossings_cleared;
    s.pending = false;
  }
  s.inside = inside;
}

RunObserver::RunObserver(transport::Transport& t, std::string scenario, long seed, Expectations expect,
                         double duration_limit_s)
    : scenario_(std::move(scenario)),
      seed_(seed),
      expect_(std::move(expect)),
      duration_limit_s_(duration_limit_s),
      transport_(t) {
  attention_ = t.reader<msg::AttentionState>([this](const msg::AttentionState& s) {
    defer(source_rank("controller") + kAttentionRank, [this, s] { on_attention(s); });
  });
  facts_ = t.reader<msg::SpatialFacts>(
      [this](const msg::SpatialFacts& f) { defer(source_rank("perception") + kFactsRank, [this, f] { on_facts(f); }); });
  events_ = t.reader<msg::Event>(
      [this](const msg::Event& e) { defer(source_rank(e.source) + kEventRank, [this, e] { on_event(e); }); });
  status_ = t.reader<msg::ScenarioStatus>([this](const msg::ScenarioStatus& s) {
    defer(source_rank("twin") + kStatusRank, [this, state = s.state] { twin_state_ = state; });
  });
}

void RunObserver::defer(int rank, std::function<void()> handle) {
  if (frozen_) return;
  pending_.push_back(Pending{rank, pending_seq_++, std::move(handle)});
}

void RunObserver::flush() {
  if (frozen_) {
    pending_.clear();
    return;
  }
  // Stable by rank: arrival order within one writer and topic is kept.
  std::stable_sort(pending_.begin(), pending_.end(), [](const Pending& a, const Pending& b) { return a.rank < b.rank; });
  auto batch = std::move(pending_);
  pending_.clear();
  for (auto& p : batch) p.handle();
}

void RunObserver::on_clock(const msg::Clock& clock) {
  if (frozen_) return;
  now_s_ = std::max(now_s_, static_cast<double>(clock.stamp_ns) * 1e-9);
  flush();
  if (done()) frozen_ = true;
}

void RunObserver::on_attention(const msg::AttentionState& s) {
  const double t = static_cast<double>(s.stamp_ns) * 1e-9;
  now_s_ = std::max(now_s_, t);
  ++ticks_;
  if (checker_) {
    // The protective stop the controller's separation monitor demands (its published
    // verdict); the judge times the commanded stop against it.
    Safety& c = *checker_;
    c.alpha_s = s.alpha_s;
    const bool demand = safety_.ssm_enabled && s.protective_stop;
    if (demand && !c.demand) {
      ++safety_.stop_demands;
      c.demand_since_s = t;
      // The stop must end within the stopping time the monitor's S_p assumed (its
      // published T_r + T_s, less the reaction that came before the demand), and never
      // later than the judge's own bound for the speed scale's filter.
      c.demand_allowance_s =
          std::max(c.allowed_stop_s, s.stop_time_s - c.ssm.reaction_time_s + c.ssm.tick_s + 2 * c.step_s);
      safety_.max_stop_allowance_s = std::max(safety_.max_stop_allowance_s, c.demand_allowance_s);
      c.stopped_since_demand = c.have_command && c.command_ee_speed <= kStillSpeed;
    }
    c.demand = demand;
  }
  const std::string task(msg::state_name(s.state));
  if (phases_.empty() || phases_.back().task != task || phases_.back().human != s.task_human ||
      phases_.back().object != s.task_object) {
    if (!phases_.empty() && phases_.back().outcome == "running") phases_.back().outcome = "done";
    PhaseFigures p;
    p.task = task;
    p.human = s.task_human;
    p.object = s.task_object;
    p.start_s = t;
    phases_.push_back(p);
  }
  auto& p = phases_.back();
  ++p.ticks;
  p.duration_s = t - p.start_s + 0.01;
  for (int b = 0; b < msg::kBehaviourCount; ++b)
    if (s.behaviours[static_cast<std::size_t>(b)].activated) {
      ++activations_[static_cast<std::size_t>(b)];
      ++p.activations[static_cast<std::size_t>(b)];
    }
  p.attenuation_sum += 1.0 - std::clamp(s.alpha, -1.0, 1.0);
  p.alpha_min = std::min(p.alpha_min, s.alpha);
  // τ moving back (Eq. 20 with α_s < 0); a new trajectory's τ = 0 is not a back-off.
  if (p.last_tau >= 0 && s.tau < p.last_tau && s.alpha_s < 0) p.tau_backoff_s += p.last_tau - s.tau;
  p.last_tau = s.tau;
  const int dom = dominant_index(task);
  if (dom >= 0 && s.behaviours[static_cast<std::size_t>(dom)].activated) {
    const auto& b = s.behaviours[static_cast<std::size_t>(dom)];
    p.dominant_period_min = std::min(p.dominant_period_min, b.period);
    p.dominant_period_max = std::max(p.dominant_period_max, b.period);
    if (p.last_target_hand != -2 && (b.target_human != p.last_target_human || b.target_hand != p.last_target_hand))
      ++p.target_changes;
    p.last_target_human = b.target_human;
    p.last_target_hand = b.target_hand;
    constexpr double kHandFarM = 0.4, kHandFastMps = 1.0, kHandStillMps = 0.3;
    for (const auto& h : last_facts_.humans) {
      if (h.id != b.target_human || b.target_hand < 0 || b.target_hand > 1) continue;
      const auto& hand = h.hands[static_cast<std::size_t>(b.target_hand)];
      const double speed = std::hypot(hand.velocity[0], hand.velocity[1], hand.velocity[2]);
      if (hand.distance_to_ee < kHandFarM) continue;
      if (speed > kHandFastMps) {
        p.period_sum_hand_fast += b.period;
        ++p.samples_hand_fast;
      } else if (speed < kHandStillMps) {
        p.period_sum_hand_still += b.period;
        ++p.samples_hand_still;
      }
    }
  }
}

void RunObserver::on_facts(const msg::SpatialFacts& f) {
  last_facts_ = f;
  bool contact = false;
  for (const auto& h : f.humans) {
    if (!h.tracked) continue;
    min_separation_ = std::min(min_separation_, h.distance_human_robot);
    // A handover (SPEC §4 GIVE/RECEIVE): the object the gripper holds (part of the
    // robot's geometry in c_dist(h, r)) touching the hand that takes or gives it is
    // the task, not a contact. (While a hand is that close, a touch of the gripper
    // by it is not told apart from the handover here.)
    const double now = static_cast<double>(f.stamp_ns) * 1e-9;
    const bool near = std::any_of(h.hands.begin(), h.hands.end(),
                                  [](const msg::HandFacts& k) { return k.distance_to_ee < kHandNearM; });
    // RECEIVE (docs/handover.md): the hand putting its object into the open, stopped
    // gripper touches the fingers while the object is within kReceivingM of the tcp.
    const bool receiving = std::any_of(h.hands.begin(), h.hands.end(), [&](const msg::HandFacts& k) {
      if (k.holding.empty() || k.distance_to_ee >= kHandNearM) return false;
      for (const auto& o : f.objects)
        if (o.id == k.holding) return o.distance_to_gripper < kReceivingM;
      return false;
    });
    const bool handing =
        handover_under_way(handing_until_s_, now, near, f.gripper == msg::GripperState::Holding, receiving);
    if (h.distance_human_robot <= 0.0 && !handing) contact = true;
  }
  if (contact && !in_contact_) {
    ++perceived_contacts_;
    const auto& v = f.end_effector_velocity;
    if (!checker_) contact_began(static_cast<double>(f.stamp_ns) * 1e-9, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), false);
  }
  in_contact_ = contact;
  if (!checker_) return;
  for (const auto& h : f.humans)
    if (h.tracked && h.distance_human_robot < 1.0)
      safety_.max_ee_speed_near_human =
          std::max(safety_.max_ee_speed_near_human, geometry::to_eigen(f.end_effector_velocity).norm());
}

void RunObserver::contact_began(double t, double ee_speed, bool at_rest) {
  ++contacts_;
  contact_times_s_.push_back(t);
  contact_ee_speeds_mps_.push_back(ee_speed);
  if (ee_speed >= 0.01) ++contacts_ee_moving_;
  if (at_rest) ++touches_at_rest_;
  if (print_events_) {
    if (at_rest)
      std::fprintf(stderr,
                   "%8.3f observer   warning  touch          a human touches the arm at rest (end effector at %.3f m/s)\n", t,
                   ee_speed);
    else
      std::fprintf(stderr, "%8.3f observer   ERROR    contact        a human touches the robot (end effector at %.3f m/s)\n",
                   t, ee_speed);
  }
}

void RunObserver::on_event(const msg::Event& e) {
  const std::string kind = e.kind;
  event_log_.push_back(e);
  if (print_events_)
    std::fprintf(stderr, "%8.3f %-10s %-8s %-14s %s\n", static_cast<double>(e.stamp_ns) * 1e-9, e.source.c_str(),
                 e.level == msg::EventLevel::Error ? "ERROR" : e.level == msg::EventLevel::Warning ? "warning" : "info",
                 kind.c_str(), e.detail.c_str());
  const double t = static_cast<double>(e.stamp_ns) * 1e-9;
  if (kind == "task_switch") {
    ++task_switches_;
    if (!phases_.empty()) phases_.back().outcome = "switched";
  } else if (kind == "target_switch") {
    ++target_switches_;
  } else if (kind == "task_retry" || kind == "plan_retry") {
    retries_.push_back({t, kind, e.detail});
  } else if (kind == "abort" || kind == "hold") {
    if (!phases_.empty() && phases_.back().outcome == "running") phases_.back().outcome = "aborted";
  } else if (kind == "task_failed") {
    failures_.push_back(e.detail);
    task_failures_.push_back({t, kind, e.detail});
    if (!phases_.empty()) phases_.back().outcome = "failed";
  } else if (kind == "task_done") {
    completed_.push_back(e.detail.substr(0, e.detail.find(' ')));
    completed_detail_.push_back(e.detail);
    // The expected sequence, in order, as a prefix of what was completed; or, in any
    // order, each expected task completed at least as often as it is listed.
    const auto covered = [&] {
      if (!expect_.any_order)
        return std::equal(expect_.tasks.begin(), expect_.tasks.end(), completed_.begin());
      for (const auto& task : expect_.tasks)
        if (std::count(completed_.begin(), completed_.end(), task) <
            std::count(expect_.tasks.begin(), expect_.tasks.end(), task))
          return false;
      return true;
    };
    if (!expect_.tasks.empty() && completed_.size() >= expect_.tasks.size() && expected_done_at_ < 0 && covered())
      expected_done_at_ = now_s_;
  } else if (kind == "contact") {
    ++contacts_;
  } else if (kind == "protective_stop") {
    ++safety_.protective_stop_events;
  }
}

bool RunObserver::done() const {
  if (expected_done_at_ >= 0 && now_s_ - expected_done_at_ >= 1.0) return true;
  if (now_s_ >= duration_limit_s_) return true;
  return twin_state_ == "done" || twin_state_.rfind("failed", 0) == 0;
}

std::string RunObserver::failure() const {
  std::vector<std::string> why;
  if (!expect_.tasks.empty() && expected_done_at_ < 0) {
    std::string got, want;
    for (const auto& t : completed_) got += (got.empty() ? "" : ",") + t;
    for (const auto& t : expect_.tasks) want += (want.empty() ? "" : ",") + t;
    why.push_back("tasks completed [" + got + "], expected [" + want + "]" + (expect_.any_order ? " in any order" : ""));
  }
  // A task that failed and was recovered from (the expected tasks completed after a
  // retry) does not fail the run; without expected tasks every failure does.
  if (!failures_.empty() && (expect_.tasks.empty() || expected_done_at_ < 0))
    why.push_back("task failed: " + failures_.front());
  const double max_contacts = expect_.max_contacts.value_or(0.0);
  if (static_cast<double>(failing_contacts()) > max_contacts) {
    if (checker_)
      why.push_back(std::to_string(failing_contacts()) + " contact(s) beyond ISO/TS 15066's limits, first " +
                    checker_->pfl.first_violation());
    else
      why.push_back(std::to_string(failing_contacts()) + " contact(s) with a human");
  }
  if (expect_.min_separation_m && min_separation_ < *expect_.min_separation_m)
    why.push_back("minimum separation " + std::to_string(min_separation_) + " m < expected " +
                  std::to_string(*expect_.min_separation_m) + " m");
  if (expect_.max_task_switches && static_cast<double>(task_switches_) > *expect_.max_task_switches)
    why.push_back(std::to_string(task_switches_) + " task switches > expected at most " +
                  std::to_string(static_cast<int>(*expect_.max_task_switches)));
  if (expect_.max_ee_speed_near_human_mps && safety_.checked &&
      safety_.max_ee_speed_near_human > *expect_.max_ee_speed_near_human_mps)
    why.push_back("end-effector speed near a human " + std::to_string(safety_.max_ee_speed_near_human) +
                  " m/s > expected at most " + std::to_string(*expect_.max_ee_speed_near_human_mps));
  if (expect_.max_protective_stops && safety_.checked &&
      static_cast<double>(safety_.stop_demands) > *expect_.max_protective_stops)
    why.push_back(std::to_string(safety_.stop_demands) + " protective stops > expected at most " +
                  std::to_string(static_cast<int>(*expect_.max_protective_stops)));
  if (twin_state_.rfind("failed", 0) == 0) why.push_back("twin: " + twin_state_);
  for (const auto& w : safety_failures()) why.push_back(w);
  std::string out;
  for (const auto& w : why) out += (out.empty() ? "" : "; ") + w;
  return out;
}

std::vector<std::string> RunObserver::safety_failures() const {
  std::vector<std::string> why;
  if (!safety_.checked) return why;
  if (safety_.stop_violations > 0)
    why.push_back("safety: " + std::to_string(safety_.stop_violations) +
                  " command(s) moving the end effector during a protective stop (first at " +
                  std::to_string(safety_.first_stop_violation_s) + " s, up to " +
                  std::to_string(safety_.max_ee_speed_in_stop) + " m/s)");
  if (safety_.limit_violations > 0)
    why.push_back("safety: " + std::to_string(safety_.limit_violations) + " joint limit violation(s), first " +
                  safety_.first_limit_violation);
  if (safety_.motion_limit_violations > 0)
    why.push_back("safety: " + std::to_string(safety_.motion_limit_violations) +
                  " command(s) beyond the motion limits, first " + safety_.first_motion_limit_violation);
  return why;
}

std::int64_t RunObserver::failing_contacts() const {
  return checker_ ? checker_->pfl.violations() : contacts_;
}

bool RunObserver::success() const {
  // A safety invariant broken (or a contact) fails the run even when the scenario
  // expects the task to fail.
  if (!safety_failures().empty() || failing_contacts() > static_cast<std::int64_t>(expect_.max_contacts.value_or(0.0)))
    return false;
  const bool ok = failure().empty();
  return expect_.success.value_or(true) ? ok : !ok;
}

std::string RunObserver::json() const {
  using nlohmann::json;
  json activations = json::object();
  for (int b = 0; b < msg::kBehaviourCount; ++b) activations[std::string(msg::behaviour_name(static_cast<msg::BehaviourId>(b)))] = activations_[static_cast<std::size_t>(b)];
  json phases = json::array();
  for (const auto& p : phases_) {
    if (p.task == "idle") continue;
    const int dom = dominant_index(p.task);
    const double ticks = std::max<double>(1.0, static_cast<double>(p.ticks));
    phases.push_back({{"task", p.task},
                      {"human", p.human},
                      {"object", p.object},
                      {"start_s", p.start_s},
                      {"duration_s", p.duration_s},
                      {"outcome", p.outcome},
                      {"ticks", p.ticks},
                      {"activation_rate_dominant", dom >= 0 ? static_cast<double>(p.activations[static_cast<std::size_t>(dom)]) / ticks : 0.0},
                      {"activation_rate_avoid", static_cast<double>(p.activations[2]) / ticks},
                      {"velocity_attenuation", p.attenuation_sum / ticks},
                      {"alpha_min", p.alpha_min},
                      {"tau_backoff_s", p.tau_backoff_s},
                      {"dominant_period_min", p.dominant_period_max >= 0 ? json(p.dominant_period_min) : json(nullptr)},
                      {"dominant_period_max", p.dominant_period_max >= 0 ? json(p.dominant_period_max) : json(nullptr)},
                      {"period_mean_hand_fast", p.samples_hand_fast > 0 ? json(p.period_sum_hand_fast / static_cast<double>(p.samples_hand_fast)) : json(nullptr)},
                      {"period_mean_hand_still", p.samples_hand_still > 0 ? json(p.period_sum_hand_still / static_cast<double>(p.samples_hand_still)) : json(nullptr)},
                      {"samples_hand_fast", p.samples_hand_fast},
                      {"samples_hand_still", p.samples_hand_still},
                      {"target_changes", p.target_changes}});
  }
  const std::string why = failure();
  json out{{"scenario", scenario_},
           {"seed", seed_},
           {"success", success()},
           {"duration_s", now_s_},
           {"ticks", ticks_},
           {"activations", activations},
           {"phases", phases},
           {"tasks_completed", completed_},
           {"tasks_completed_detail", completed_detail_},
           {"min_separation_m", min_separation_ < 1e8 ? json(min_separation_) : json(nullptr)},
           {"contacts", contacts_},
           {"contact_times_s", contact_times_s_},
           {"contacts_ee_moving", contacts_ee_moving_},
           {"contact_ee_speeds_mps", contact_ee_speeds_mps_},
           {"touches_at_rest", touches_at_rest_},
           {"pfl_violations", failing_contacts()},
           {"perceived_contacts", perceived_contacts_},
           {"task_switches", task_switches_},
           {"target_switches", target_switches_},
           {"failure", why.empty() ? json(nullptr) : json(why)}};
  json retries = json::array();
  for (const auto& r : retries_) retries.push_back({{"t", r.t_s}, {"kind", r.kind}, {"what", r.detail}});
  out["retries"] = retries;
  json task_failures = json::array();
  for (const auto& f : task_failures_) task_failures.push_back({{"t", f.t_s}, {"reason", f.detail}});
  out["task_failures"] = task_failures;
  json left = json::array();
  for (const auto& [id, t] : left_) left.push_back({{"id", id}, {"t_s", t}});
  out["humans_left"] = left;
  // Every true contact judged by ISO/TS 15066 (pfl_judge.hpp); a ratio or the highest
  // one is null where it is infinite (a region without a permitted transient contact).
  if (checker_) {
    const auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    json pfl = json::array();
    for (const auto& c : checker_->pfl.contacts())
      pfl.push_back({{"human", c.human},
                     {"segment", c.segment},
                     {"region", c.region},
                     {"robot_link", c.robot_link},
                     {"object", c.object},
                     {"began_s", c.began_s},
                     {"at_s", c.at_s},
                     {"kind", c.quasi_static ? "quasi_static" : "transient"},
                     {"trapped_by", c.trapped_by},
                     {"relative_speed_mps", c.relative_speed_mps},
                     {"robot_speed_mps", c.robot_speed_mps},
                     {"human_speed_mps", c.human_speed_mps},
                     {"robot_mass_kg", finite(c.robot_mass_kg)},
                     {"human_mass_kg", c.human_mass_kg},
                     {"reduced_mass_kg", c.reduced_mass_kg},
                     {"energy_j", c.energy_j},
                     {"permissible_energy_j", c.permissible_energy_j},
                     {"ratio", finite(c.ratio)},
                     {"permitted", c.permitted()}});
    out["contacts_pfl"] = pfl;
    out["pfl_max_ratio"] = finite(checker_->pfl.max_ratio());
  }
  // The objects where the last WorldTruth saw them (with enable_safety): the DDS and
  // in-process runs of one seed are compared on them (tests/cli/dds_vs_inproc_test).
  json objects = json::array();
  for (const auto& o : final_objects_)
    objects.push_back({{"id", o.id},
                       {"holder", o.holder},
                       {"position", o.pose.position},
                       {"orientation", o.pose.orientation}});
  out["final_objects"] = objects;
  // The run's event log (the executive's switches, the twin's grasps and releases...).
  json events = json::array();
  for (const auto& e : event_log_)
    events.push_back({{"t", static_cast<double>(e.stamp_ns) * 1e-9}, {"source", e.source}, {"kind", e.kind}, {"detail", e.detail}});
  out["events"] = events;
  if (safety_.checked) {
    const auto& f = safety_;
    std::vector<double> sorted = f.reactions_s;
    std::sort(sorted.begin(), sorted.end());
    const json median = sorted.empty() ? json(nullptr) : json(sorted[sorted.size() / 2]);
    const json worst = sorted.empty() ? json(nullptr) : json(sorted.back());
    out["safety"] = {{"ok", safety_failures().empty()},
                     {"ssm_enabled", f.ssm_enabled},
                     {"allowed_stop_s", f.allowed_stop_s},
                     {"stop_demands", f.stop_demands},
                     {"protective_stop_events", f.protective_stop_events},
                     {"stop_violations", f.stop_violations},
                     {"retreat_commands", f.retreat_commands},
                     {"max_retreat_approach_mps", f.max_retreat_approach_mps},
                     {"max_ee_speed_in_stop_mps", f.max_ee_speed_in_stop},
                     {"max_stop_latency_s", f.max_stop_latency_s},
                     {"limit_violations", f.limit_violations},
                     {"first_limit_violation", f.first_limit_violation.empty() ? json(nullptr) : json(f.first_limit_violation)},
                     {"max_position_excess_rad", f.max_position_excess_rad},
                     {"max_velocity_excess_radps", f.max_velocity_excess_radps},
                     {"max_joint_velocity_ratio", f.max_joint_velocity_ratio},
                     {"max_joint_acceleration_ratio", f.max_joint_acceleration_ratio},
                     {"max_joint_jerk_ratio", f.max_joint_jerk_ratio},
                     {"max_ee_speed_ratio", f.max_ee_speed_ratio},
                     {"motion_limit_violations", f.motion_limit_violations},
                     {"first_motion_limit_violation", f.first_motion_limit_violation.empty() ? json(nullptr) : json(f.first_motion_limit_violation)},
                     {"max_stop_allowance_s", f.max_stop_allowance_s},
                     {"max_measured_position_excess_rad", f.max_measured_position_excess_rad},
                     {"max_ee_speed_near_human_mps", f.max_ee_speed_near_human},
                     {"min_true_separation_m", f.min_true_separation_m < 1e8 ? json(f.min_true_separation_m) : json(nullptr)},
                     {"min_true_separation_free_m",
                      f.min_true_separation_free_m < 1e8 ? json(f.min_true_separation_free_m) : json(nullptr)},
                     {"reaction", {{"crossings", f.crossings},
                                   {"cleared_before_stop", f.crossings_cleared},
                                   {"stops", f.reactions_s.size()},
                                   {"median_s", median},
                                   {"max_s", worst},
                                   {"at_s", f.reaction_times_s},
                                   {"reactions_s", f.reactions_s}}}};
  }
  return out.dump(2);
}

}  // namespace heed::eval

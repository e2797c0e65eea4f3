// Scripted human kinematics (see human_motion.hpp).
#include "heed/twin/human_motion.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "heed/core/human_model.hpp"

namespace heed::twin {
namespace {

// Heights above the floor of the points the hands go to (m).
constexpr double kOfferHeight = 1.10;
constexpr double kCarryHeight = 1.10;
constexpr double kCarryForward = 0.30;       // m in front of the pelvis
// A presented offer waits nearer the body than a carried object: the hand out of the
// way of the robot's arm at rest and of its path to the pre-receive pose.
constexpr double kOfferReadyForward = 0.18;  // m in front of the pelvis

constexpr double kTurnRate = 4.0;   // rad/s
constexpr double kHandSpeed = 1.5;  // m/s
// A hand handing over to or from a presenting robot moves slower: people reach for a
// robot's gripper deliberately (and the separation monitor sees a slow hand).
constexpr double kHandoverHandSpeed = 0.5;  // m/s
// The robot presents (take, offer with `presented`): its tcp has stayed below this
// speed for kPresentedStill s, within the arm's reach and in front of the body.
constexpr double kPresentedSpeed = 0.03;  // m/s
constexpr double kPresentedStill = 0.3;   // s
constexpr double kPresentedReachMargin = 0.05;  // m beyond the stretched arm
constexpr double kPresentedNear = 0.62;         // m, horizontal from the pelvis
// The tcp speed a person judges "still" by is what they can see: how far the tcp is
// from where it was over the last kTcpSpeedFilter s or so (an exponentially smoothed
// position), so the few-millimetre jolt and ringing of an arm that a hand touches
// does not make the hand jump back (per 1 ms step it reads as 0.5 m/s and more). A
// steady motion at v still reads as v.
constexpr double kTcpSpeedFilter = 0.05;  // s, time constant
// An offer is put only into a gripper that is presented for it: open, its approach
// within about 50 deg of the horizontal direction toward the person (the pre-receive
// pose faces them, controller_node.cpp); an arm stopped on its way, its gripper
// pointing down or away, is not asking for the object.
constexpr double kPresentedFacing = 0.65;  // cos of the angle, approach · toward the person
constexpr double kPresentedOpen = 0.08;    // m gripper opening (fully open: 0.1)
// The grasp point of a top grasp: this far below the object's top (the controller's).
constexpr double kGripperDepth = 0.03;  // m
// ... and the person stops the object this much lower: the fingers of the hand under
// it, pointing up along its side, stay clear of the gripper's fingers (a side grasp
// holds it with the fingers' lower half).
constexpr double kOfferBelowTcp = 0.02;  // m

Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
Vec3 normalized(const Vec3& a, const Vec3& fallback) {
  const double n = norm(a);
  return n > 1e-9 ? scale(a, 1.0 / n) : fallback;
}
double wrap(double angle) { return std::remainder(angle, 2 * M_PI); }

Eigen::Vector3d eigen(const Vec3& v) { return {v[0], v[1], v[2]}; }
Vec3 array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

static_assert(kHumanJointCount == model::kHumanJointCount);
static_assert(kHumanCapsuleCount == model::kHumanSegmentCount);

const std::array<std::string_view, kHumanJointCount>& human_joint_names() {
  static const auto names = [] {
    std::array<std::string_view, kHumanJointCount> n{};
    for (int j = 0; j < kHumanJointCount; ++j) n[static_cast<std::size_t>(j)] = model::name(static_cast<model::HumanJoint>(j));
    return n;
  }();
  return names;
}

HumanSpec jitter_timeline(HumanSpec spec, std::uint64_t seed, const TimelineJitter& jitter) {
  if (jitter.time_s <= 0.0 && jitter.speed_fraction <= 0.0) return spec;
  // One stream per (seed, human id), so adding a human does not change the others.
  std::uint64_t mixed = seed * 0x9E3779B97F4A7C15ull;
  for (const char c : spec.id) mixed = (mixed ^ static_cast<unsigned char>(c)) * 0x100000001B3ull;
  std::mt19937_64 rng(mixed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double previous = 0.0;
  for (auto& action : spec.timeline) {
    const double shift = jitter.time_s * unit(rng);
    const double speed = 1.0 + jitter.speed_fraction * unit(rng);
    action.t = std::max({0.0, previous, action.t + shift});
    previous = action.t;
    if (action.kind == ActionKind::WalkTo || action.kind == ActionKind::Leave)
      action.speed = std::clamp(action.speed * speed, 0.05, 3.0);
  }
  return spec;
}

struct HumanMotion::Body {
  model::HumanModel model;
  model::HumanPosture posture;
  model::HumanFrames frames;
  std::array<Eigen::Vector3d, 2> shoulder_offset;  // from the pelvis, body frame (yaw 0)
  std::array<Eigen::Vector3d, 2> rest_hand_offset;
  model::HumanReachOptions reach;
  double arm_reach = 0.0;  // shoulder to the hand point, fully stretched
  // The last GIK per arm: a hand that has not moved relative to the chest (holding,
  // offering, walking with the arm still) keeps its posture without a new solve.
  std::array<Eigen::Vector3d, 2> solved_target{Eigen::Vector3d::Constant(1e9), Eigen::Vector3d::Constant(1e9)};
  Body() {
    arm_reach = model.dimensions().upper_arm + model.dimensions().forearm + model.dimensions().grasp - 0.005;
    posture = model.rest_posture();
    const auto rest = model.compute(posture);
    const Eigen::Vector3d pelvis = rest[model::HumanJoint::Pelvis];
    shoulder_offset = {rest[model::HumanJoint::LeftShoulder] - pelvis, rest[model::HumanJoint::RightShoulder] - pelvis};
    rest_hand_offset = {rest[model::HumanJoint::LeftHand] - pelvis, rest[model::HumanJoint::RightHand] - pelvis};
    reach.use_torso = false;
    reach.restarts = 1;
    reach.max_iterations = 30;
  }
};

std::string_view to_string(HandMode mode) {
  switch (mode) {
    case HandMode::Rest: return "rest";
    case HandMode::Reach: return "reach";
    case HandMode::Offer: return "offer";
    case HandMode::Take: return "take";
    case HandMode::Carry: return "carry";
  }
  return "?";
}

HumanMotion::HumanMotion(HumanSpec spec, double floor_z)
    : spec_(std::move(spec)), floor_z_(floor_z), body_(std::make_unique<Body>()) {
  state_.pelvis = {spec_.start_xy[0], spec_.start_xy[1], floor_z_ + body_->model.pelvis_height()};
  state_.yaw = spec_.start_yaw;
  target_yaw_ = spec_.start_yaw;
  walk_target_ = spec_.start_xy;
  gaze_target_ = spec_.gaze;
  hold_requests_.reserve(4);
  release_requests_.reserve(4);
  update_shoulders();
  const HumanWorldView none;
  for (int h = 0; h < 2; ++h) state_.hand[h] = hand_target(h, none);  // hands start at rest
  update_body();
}

HumanMotion::~HumanMotion() = default;
HumanMotion::HumanMotion(HumanMotion&&) noexcept = default;
HumanMotion& HumanMotion::operator=(HumanMotion&&) noexcept = default;

void HumanMotion::clear_requests() {
  hold_requests_.clear();
  release_requests_.clear();
}

void HumanMotion::set_holding(Hand hand, std::string object) {
  const int h = static_cast<int>(hand);
  holding_[h] = std::move(object);
  if (holding_[h].empty()) {
    let_go_at_[h] = -1;
    if (state_.hand_mode[h] == HandMode::Carry || state_.hand_mode[h] == HandMode::Offer)
      state_.hand_mode[h] = HandMode::Rest;
  } else if (state_.hand_mode[h] == HandMode::Take) {
    state_.hand_mode[h] = HandMode::Carry;  // took the object: bring it in
  }
}

void HumanMotion::notify_robot_grasped(Hand hand, double t) {
  const int h = static_cast<int>(hand);
  if (state_.hand_mode[h] == HandMode::Offer && let_go_at_[h] < 0) let_go_at_[h] = t + let_go_delay_[h];
}

Vec3 HumanMotion::offer_point(Hand hand) const {
  const double side = hand == Hand::Left ? 1.0 : -1.0;
  const Vec3 forward{std::cos(state_.yaw), std::sin(state_.yaw), 0};
  const Vec3 left{-std::sin(state_.yaw), std::cos(state_.yaw), 0};
  Vec3 p = add(add(state_.pelvis, scale(forward, 0.45)), scale(left, 0.10 * side));
  p[2] = floor_z_ + kOfferHeight;
  return p;
}

void HumanMotion::start_action(const HumanAction& a, double t) {
  const int h = static_cast<int>(a.hand);
  switch (a.kind) {
    case ActionKind::WalkTo:
    case ActionKind::Leave:
      walk_target_ = a.target_xy;
      walk_speed_ = a.speed;
      walking_ = true;
      leaving_ = a.kind == ActionKind::Leave;
      yaw_after_walk_.reset();
      break;
    case ActionKind::Turn:
      // A walker faces where it goes: a turn that comes during a walk is done on
      // arrival (the walk's heading had overwritten it).
      if (walking_) yaw_after_walk_ = a.yaw;
      else target_yaw_ = a.yaw;
      break;
    case ActionKind::LookAt:
      gaze_target_ = a.target;
      gaze_yaw_.reset();
      break;
    case ActionKind::LookAway:
      gaze_target_.reset();
      gaze_yaw_ = a.has_yaw ? a.yaw : std::atan2(state_.head[1], state_.head[0]);  // away from the robot base
      break;
    case ActionKind::Reach:
      reach_target_[h] = a.target;
      state_.hand_mode[h] = HandMode::Reach;
      break;
    case ActionKind::Offer:
      if (holding_[h] != a.object) hold_requests_.push_back({a.hand, a.object});
      state_.hand_mode[h] = HandMode::Offer;
      presented_mode_[h] = a.presented;
      handing_[h] = false;
      let_go_delay_[h] = a.let_go_after_s;
      let_go_at_[h] = -1;
      break;
    case ActionKind::Take:
      state_.hand_mode[h] = HandMode::Take;
      presented_mode_[h] = a.presented;
      handing_[h] = false;
      break;
    case ActionKind::Hold:
      if (holding_[h] != a.object) hold_requests_.push_back({a.hand, a.object});
      state_.hand_mode[h] = HandMode::Carry;
      break;
    case ActionKind::Release:
      release_requests_.push_back(a.hand);
      state_.hand_mode[h] = HandMode::Rest;
      break;
    case ActionKind::Lower:
      state_.hand_mode[h] = holding_[h].empty() ? HandMode::Rest : HandMode::Carry;
      break;
  }
  (void)t;
}

Vec3 HumanMotion::hand_target(int h, const HumanWorldView& world) const {
  auto resolve = [&](const LookTarget& target) -> Vec3 {
    switch (target.kind) {
      case LookTarget::Kind::Robot: return world.robot_tcp;
      case LookTarget::Kind::Point: return target.point;
      case LookTarget::Kind::Object:
        if (world.object_position)
          if (auto p = world.object_position(target.object)) return *p;
        return state_.hand[h];
    }
    return state_.hand[h];
  };
  switch (state_.hand_mode[h]) {
    case HandMode::Rest: {
      const Eigen::Vector3d& o = body_->rest_hand_offset[static_cast<std::size_t>(h)];
      return add(state_.pelvis, Vec3{std::cos(state_.yaw) * o.x() - std::sin(state_.yaw) * o.y(),
                                     std::sin(state_.yaw) * o.x() + std::cos(state_.yaw) * o.y(), o.z()});
    }
    case HandMode::Reach: return resolve(reach_target_[h]);
    case HandMode::Offer: {
      // The gripper has closed on the offered object: the hand keeps still until it
      // lets go (notify_robot_grasped), so the object stays where the fingers hold it.
      if (let_go_at_[h] >= 0) return state_.hand[h];
      if (presented_mode_[h] && handing_[h] && world.object_position && !holding_[h].empty()) {
        // Put the object into the presented gripper: its grasp point (kGripperDepth
        // below its top) onto the tcp; the object sits on the palm at `offset`.
        if (auto object = world.object_position(holding_[h])) {
          const Vec3 offset = sub(*object, state_.hand[h]);
          const double half_height = std::max(0.0, offset[2] - 0.03);
          const Vec3 centre = add(world.robot_tcp, Vec3{0, 0, kGripperDepth - half_height - kOfferBelowTcp});
          return sub(centre, offset);
        }
      }
      // A presented offer waits with the object held in front of the body (where a
      // carried object is) until the robot presents its open gripper: held out at
      // the offer point, the hand would be nearer the robot than the protective
      // separation distance wherever the gripper could wait for it (see
      // controller_node.cpp, RECEIVE).
      if (presented_mode_[h]) {
        const Vec3 forward{std::cos(state_.yaw), std::sin(state_.yaw), 0};
        const Vec3 carry = carry_point(h);
        return add(carry, scale(forward, kOfferReadyForward - kCarryForward));
      }
      return offer_point(h == 0 ? Hand::Left : Hand::Right);
    }
    case HandMode::Take: {
      if (presented_mode_[h]) {
        // Waits with the hand at its side until the robot presents the object.
        if (handing_[h] && world.robot_held_object) return add(*world.robot_held_object, Vec3{0, 0, -0.05});
        const Eigen::Vector3d& o = body_->rest_hand_offset[static_cast<std::size_t>(h)];
        return add(state_.pelvis, Vec3{std::cos(state_.yaw) * o.x() - std::sin(state_.yaw) * o.y(),
                                       std::sin(state_.yaw) * o.x() + std::cos(state_.yaw) * o.y(), o.z()});
      }
      // Just below the object the robot holds; with nothing to take, held out waiting.
      if (world.robot_held_object) return add(*world.robot_held_object, Vec3{0, 0, -0.05});
      return offer_point(h == 0 ? Hand::Left : Hand::Right);
    }
    case HandMode::Carry: return carry_point(h);
  }
  return state_.hand[h];
}

Vec3 HumanMotion::carry_point(int h) const {
  const double side = h == 0 ? 1.0 : -1.0;
  const Vec3 forward{std::cos(state_.yaw), std::sin(state_.yaw), 0};
  const Vec3 left{-std::sin(state_.yaw), std::cos(state_.yaw), 0};
  Vec3 p = add(add(state_.pelvis, scale(forward, kCarryForward)), scale(left, 0.15 * side));
  p[2] = floor_z_ + kCarryHeight;
  return p;
}

bool HumanMotion::condition_met(const HumanAction& a, const HumanWorldView& world) const {
  const bool robot_holding = world.robot_held_object.has_value();
  const bool holding = !holding_[0].empty() || !holding_[1].empty();
  switch (a.when) {
    case ActionCondition::Always: return true;
    case ActionCondition::RobotHolding: return robot_holding;
    case ActionCondition::RobotEmpty: return !robot_holding;
    case ActionCondition::Holding: return holding;
    case ActionCondition::Empty: return !holding;
    case ActionCondition::RobotNear:
      return robot_holding && std::hypot((*world.robot_held_object)[0] - state_.pelvis[0],
                                         (*world.robot_held_object)[1] - state_.pelvis[1]) <= a.within_m;
  }
  return true;
}

bool HumanMotion::robot_presents(int h, const HumanWorldView& world) const {
  const Vec3 point = state_.hand_mode[h] == HandMode::Take ? (world.robot_held_object ? *world.robot_held_object : world.robot_tcp)
                                                           : world.robot_tcp;
  if (state_.hand_mode[h] == HandMode::Take && !world.robot_held_object) return false;
  if (state_.hand_mode[h] == HandMode::Offer && (world.robot_held_object || holding_[h].empty())) return false;
  if (state_.hand_mode[h] == HandMode::Offer && !handing_[h]) {
    if (world.gripper_opening >= 0 && world.gripper_opening < kPresentedOpen) return false;
    if (world.robot_tcp_approach) {
      Vec3 toward = sub(state_.pelvis, world.robot_tcp);
      toward[2] = 0;
      toward = normalized(toward, Vec3{0, 0, 0});
      if (dot(*world.robot_tcp_approach, toward) < kPresentedFacing) return false;
    }
  }
  // Once handing over, a hand keeps going while the robot stays nearly still.
  const bool still = handing_[h] ? tcp_speed_ < 4 * kPresentedSpeed
                                 : tcp_still_since_ >= 0 && state_time_ - tcp_still_since_ >= kPresentedStill;
  if (!still) return false;
  const Vec3 from_shoulder = sub(point, shoulder_[h]);
  if (norm(from_shoulder) > body_->arm_reach + kPresentedReachMargin) return false;
  const Vec3 forward{std::cos(state_.yaw), std::sin(state_.yaw), 0};
  const double ahead = dot(sub(point, state_.pelvis), forward);
  // In front of the body, and presented to this human (not passing by on its way).
  return ahead > 0.1 && std::hypot(point[0] - state_.pelvis[0], point[1] - state_.pelvis[1]) < kPresentedNear;
}

void HumanMotion::step(double t, double dt, const HumanWorldView& world) {
  state_time_ = t;
  while (next_action_ < spec_.timeline.size() && spec_.timeline[next_action_].t <= t + 1e-9) {
    const HumanAction& next = spec_.timeline[next_action_];
    if (next.when != ActionCondition::Always || next.after_s > 0) {
      if (!condition_met(next, world)) {
        condition_since_ = -1;
        break;
      }
      if (condition_since_ < 0) condition_since_ = t;
      if (t - condition_since_ < next.after_s - 1e-9) break;
    }
    condition_since_ = -1;
    start_action(spec_.timeline[next_action_++], t);
  }
  // The robot's tcp speed, for hands that wait to be presented to.
  if (dt > 0) {
    if (!have_tcp_) smoothed_tcp_ = world.robot_tcp;
    have_tcp_ = true;
    smoothed_tcp_ = add(smoothed_tcp_, scale(sub(world.robot_tcp, smoothed_tcp_), std::min(1.0, dt / kTcpSpeedFilter)));
    tcp_speed_ = norm(sub(world.robot_tcp, smoothed_tcp_)) / kTcpSpeedFilter;
    last_tcp_ = world.robot_tcp;
    if (tcp_speed_ < kPresentedSpeed) {
      if (tcp_still_since_ < 0) tcp_still_since_ = t;
    } else {
      tcp_still_since_ = -1;
    }
  }
  for (int h = 0; h < 2; ++h)
    handing_[h] = presented_mode_[h] &&
                  (state_.hand_mode[h] == HandMode::Take || state_.hand_mode[h] == HandMode::Offer) &&
                  robot_presents(h, world);
  for (int h = 0; h < 2; ++h) {
    if (let_go_at_[h] >= 0 && t >= let_go_at_[h]) {
      release_requests_.push_back(h == 0 ? Hand::Left : Hand::Right);
      state_.hand_mode[h] = HandMode::Rest;
      let_go_at_[h] = -1;
    }
  }
  if (!state_.present) return;

  // Walk: straight toward the target at the given speed, facing where it goes.
  const Vec3 before = state_.pelvis;
  if (walking_) {
    const double dx = walk_target_[0] - state_.pelvis[0];
    const double dy = walk_target_[1] - state_.pelvis[1];
    const double distance = std::hypot(dx, dy);
    const double travel = walk_speed_ * dt;
    if (distance <= travel) {
      state_.pelvis[0] = walk_target_[0];
      state_.pelvis[1] = walk_target_[1];
      walking_ = false;
      if (leaving_) state_.present = false;
      if (yaw_after_walk_) target_yaw_ = *yaw_after_walk_;
      yaw_after_walk_.reset();
    } else {
      state_.pelvis[0] += dx / distance * travel;
      state_.pelvis[1] += dy / distance * travel;
      target_yaw_ = std::atan2(dy, dx);
    }
  }
  state_.velocity = dt > 0 ? scale(sub(state_.pelvis, before), 1.0 / dt) : Vec3{0, 0, 0};
  const double turn = wrap(target_yaw_ - state_.yaw);
  const double max_turn = kTurnRate * dt;
  state_.yaw = wrap(state_.yaw + std::clamp(turn, -max_turn, max_turn));

  update_shoulders();  // shoulders follow the pelvis before the hands aim

  // Hands: toward their mode's target at a bounded speed, within reach.
  for (int h = 0; h < 2; ++h) {
    Vec3 target = hand_target(h, world);
    const Vec3 from_shoulder = sub(target, shoulder_[h]);
    const double reach = norm(from_shoulder);
    if (reach > body_->arm_reach) target = add(shoulder_[h], scale(from_shoulder, body_->arm_reach / reach));
    const Vec3 move = sub(target, state_.hand[h]);
    const double distance = norm(move);
    const double max_move = (handing_[h] ? kHandoverHandSpeed : kHandSpeed) * dt;
    const Vec3 previous = state_.hand[h];
    state_.hand[h] = distance <= max_move ? target : add(state_.hand[h], scale(move, max_move / distance));
    state_.hand_velocity[h] = dt > 0 ? scale(sub(state_.hand[h], previous), 1.0 / dt) : Vec3{0, 0, 0};
  }

  // Gaze.
  const Vec3 forward{std::cos(state_.yaw), std::sin(state_.yaw), 0};
  if (gaze_target_) {
    Vec3 point = world.robot_tcp;
    if (gaze_target_->kind == LookTarget::Kind::Point) point = gaze_target_->point;
    if (gaze_target_->kind == LookTarget::Kind::Object) {
      std::optional<Vec3> p;
      if (world.object_position) p = world.object_position(gaze_target_->object);
      point = p ? *p : add(state_.head, forward);
    }
    state_.gaze = normalized(sub(point, state_.head), forward);
  } else if (gaze_yaw_) {
    state_.gaze = {std::cos(*gaze_yaw_), std::sin(*gaze_yaw_), 0};
  } else {
    state_.gaze = forward;
  }
  update_body();
}

void HumanMotion::update_shoulders() {
  const double c = std::cos(state_.yaw), s = std::sin(state_.yaw);
  for (int h = 0; h < 2; ++h) {
    const Eigen::Vector3d& o = body_->shoulder_offset[static_cast<std::size_t>(h)];
    shoulder_[h] = add(state_.pelvis, Vec3{c * o.x() - s * o.y(), s * o.x() + c * o.y(), o.z()});
  }
}

void HumanMotion::update_body() {
  Body& b = *body_;
  auto& posture = b.posture;
  posture.pelvis = eigen(state_.pelvis);
  posture.yaw = state_.yaw;
  // The head turns toward the gaze (yaw within +-80 deg of the body, pitch +-60 deg).
  const double gaze_yaw = std::atan2(state_.gaze[1], state_.gaze[0]);
  const double horizontal = std::hypot(state_.gaze[0], state_.gaze[1]);
  posture.head_yaw = std::clamp(wrap(gaze_yaw - state_.yaw), -1.4, 1.4);
  posture.head_pitch = std::clamp(-std::atan2(state_.gaze[2], horizontal), -1.0, 1.0);
  // Arms: the model's GIK puts each hand on its hand point (torso at rest); a hand at
  // rest keeps the rest posture.
  const double c = std::cos(state_.yaw), s = std::sin(state_.yaw);
  for (int h = 0; h < 2; ++h) {
    const auto side = h == 0 ? model::Side::Left : model::Side::Right;
    if (state_.hand_mode[h] == HandMode::Rest && norm(sub(state_.hand[h], hand_target(h, HumanWorldView{}))) < 1e-6) {
      posture.arms[static_cast<std::size_t>(h)] = b.model.arm_rest();
      b.solved_target[static_cast<std::size_t>(h)] = Eigen::Vector3d::Constant(1e9);
      continue;
    }
    const Vec3 d = sub(state_.hand[h], shoulder_[h]);
    const Eigen::Vector3d in_chest(c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]);
    auto& solved = b.solved_target[static_cast<std::size_t>(h)];
    if ((in_chest - solved).norm() < 1e-4) continue;  // posture.arms[h] still holds its solution
    // Warm-started from this arm's last solution (a fresh solve from rest after a rest).
    if (solved.x() < 1e8) b.reach.start_arm = posture.arms[static_cast<std::size_t>(h)];
    else b.reach.start_arm.reset();
    const auto result = b.model.reach(side, in_chest, b.reach);
    posture.arms[static_cast<std::size_t>(h)] = result.arm;
    solved = in_chest;
  }
  b.model.compute(posture, b.frames);
  for (int j = 0; j < kHumanJointCount; ++j) state_.joints[static_cast<std::size_t>(j)] = array(b.frames.joints[static_cast<std::size_t>(j)]);
  state_.head = array(b.frames[model::HumanJoint::Head]);
  for (int k = 0; k < kHumanCapsuleCount; ++k) {
    const auto& capsule = b.frames.capsules[static_cast<std::size_t>(k)];
    state_.capsules[static_cast<std::size_t>(k)] = {array(capsule.a), array(capsule.b), capsule.radius};
  }
}

}  // namespace heed::twin

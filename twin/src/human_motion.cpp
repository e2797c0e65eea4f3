// Scripted human kinematics (see human_motion.hpp).
#include "heed/twin/human_motion.hpp"

#include <algorithm>
#include <cmath>

namespace heed::twin {
namespace {

// Body dimensions (m above the floor, or lengths).
constexpr double kPelvisHeight = 0.95;
constexpr double kSpineHeight = 1.20;
constexpr double kNeckHeight = 1.50;
constexpr double kHeadHeight = 1.65;
constexpr double kShoulderHeight = 1.42;
constexpr double kShoulderHalfWidth = 0.19;
constexpr double kHipHeight = 0.92;
constexpr double kHipHalfWidth = 0.10;
constexpr double kKneeHeight = 0.50;
constexpr double kAnkleHeight = 0.08;
constexpr double kUpperArm = 0.30;
constexpr double kForearm = 0.27;  // elbow to wrist
constexpr double kHandLength = 0.08;  // wrist to the hand point (palm centre)
constexpr double kArmReach = kUpperArm + kForearm + kHandLength - 0.001;

constexpr double kTurnRate = 4.0;   // rad/s
constexpr double kHandSpeed = 1.5;  // m/s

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

enum JointIndex {
  kPelvis, kSpine, kNeck, kHead, kLeftShoulder, kLeftElbow, kLeftWrist, kLeftHand, kRightShoulder,
  kRightElbow, kRightWrist, kRightHand, kLeftHip, kLeftKnee, kLeftAnkle, kRightHip, kRightKnee, kRightAnkle
};

}  // namespace

const std::array<const char*, kHumanJointCount>& human_joint_names() {
  static const std::array<const char*, kHumanJointCount> names{
      "pelvis", "spine", "neck", "head", "left_shoulder", "left_elbow", "left_wrist", "left_hand",
      "right_shoulder", "right_elbow", "right_wrist", "right_hand", "left_hip", "left_knee", "left_ankle",
      "right_hip", "right_knee", "right_ankle"};
  return names;
}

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

HumanMotion::HumanMotion(HumanSpec spec, double floor_z) : spec_(std::move(spec)), floor_z_(floor_z) {
  state_.pelvis = {spec_.start_xy[0], spec_.start_xy[1], floor_z_ + kPelvisHeight};
  state_.yaw = spec_.start_yaw;
  target_yaw_ = spec_.start_yaw;
  walk_target_ = spec_.start_xy;
  gaze_target_ = spec_.gaze;
  hold_requests_.reserve(4);
  release_requests_.reserve(4);
  update_body();  // places the shoulders
  const HumanWorldView none;
  for (int h = 0; h < 2; ++h) state_.hand[h] = hand_target(h, none);  // hands start at rest
  update_body();
}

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
  return add(add(state_.pelvis, scale(forward, 0.45)), add(scale(left, 0.10 * side), Vec3{0, 0, 0.15}));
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
      break;
    case ActionKind::Turn:
      target_yaw_ = a.yaw;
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
      let_go_delay_[h] = a.let_go_after_s;
      let_go_at_[h] = -1;
      break;
    case ActionKind::Take:
      state_.hand_mode[h] = HandMode::Take;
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
  const double side = h == 0 ? 1.0 : -1.0;
  const Vec3 forward{std::cos(state_.yaw), std::sin(state_.yaw), 0};
  const Vec3 left{-std::sin(state_.yaw), std::cos(state_.yaw), 0};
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
    case HandMode::Rest:
      return add(shoulder_[h], add(add(scale(forward, 0.05), scale(left, 0.06 * side)), Vec3{0, 0, -0.62}));
    case HandMode::Reach: return resolve(reach_target_[h]);
    case HandMode::Offer: return offer_point(h == 0 ? Hand::Left : Hand::Right);
    case HandMode::Take: {
      // Just below the object the robot holds; with nothing to take, held out waiting.
      if (world.robot_held_object) return add(*world.robot_held_object, Vec3{0, 0, -0.05});
      return offer_point(h == 0 ? Hand::Left : Hand::Right);
    }
    case HandMode::Carry:
      return add(add(state_.pelvis, scale(forward, 0.30)), add(scale(left, 0.15 * side), Vec3{0, 0, 0.15}));
  }
  return state_.hand[h];
}

void HumanMotion::step(double t, double dt, const HumanWorldView& world) {
  while (next_action_ < spec_.timeline.size() && spec_.timeline[next_action_].t <= t + 1e-9)
    start_action(spec_.timeline[next_action_++], t);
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

  update_body();  // shoulders follow the pelvis before the hands aim

  // Hands: toward their mode's target at a bounded speed, within reach.
  for (int h = 0; h < 2; ++h) {
    Vec3 target = hand_target(h, world);
    const Vec3 from_shoulder = sub(target, shoulder_[h]);
    const double reach = norm(from_shoulder);
    if (reach > kArmReach) target = add(shoulder_[h], scale(from_shoulder, kArmReach / reach));
    const Vec3 move = sub(target, state_.hand[h]);
    const double distance = norm(move);
    const double max_move = kHandSpeed * dt;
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

void HumanMotion::update_body() {
  const Vec3 forward{std::cos(state_.yaw), std::sin(state_.yaw), 0};
  const Vec3 left{-std::sin(state_.yaw), std::cos(state_.yaw), 0};
  const Vec3 base{state_.pelvis[0], state_.pelvis[1], floor_z_};
  auto at = [&](double height, double lateral) { return add(add(base, Vec3{0, 0, height}), scale(left, lateral)); };
  auto& j = state_.joints;
  j[kPelvis] = state_.pelvis;
  j[kSpine] = at(kSpineHeight, 0);
  j[kNeck] = at(kNeckHeight, 0);
  j[kHead] = at(kHeadHeight, 0);
  state_.head = j[kHead];
  j[kLeftHip] = at(kHipHeight, kHipHalfWidth);
  j[kRightHip] = at(kHipHeight, -kHipHalfWidth);
  j[kLeftKnee] = at(kKneeHeight, kHipHalfWidth);
  j[kRightKnee] = at(kKneeHeight, -kHipHalfWidth);
  j[kLeftAnkle] = at(kAnkleHeight, kHipHalfWidth);
  j[kRightAnkle] = at(kAnkleHeight, -kHipHalfWidth);
  shoulder_[0] = at(kShoulderHeight, kShoulderHalfWidth);
  shoulder_[1] = at(kShoulderHeight, -kShoulderHalfWidth);

  // Arms: a two-link chain from the shoulder to the hand point, the elbow bending
  // down and outward; the wrist is straight.
  for (int h = 0; h < 2; ++h) {
    const double side = h == 0 ? 1.0 : -1.0;
    const Vec3 shoulder = shoulder_[h];
    const Vec3 hand = state_.hand[h];
    const Vec3 d = sub(hand, shoulder);
    const double length = std::clamp(norm(d), 0.05, kArmReach);
    const Vec3 axis = normalized(d, Vec3{0, 0, -1});
    const double a = kUpperArm, b = kForearm + kHandLength;
    const double along = (a * a - b * b + length * length) / (2 * length);
    const double offset = std::sqrt(std::max(0.0, a * a - along * along));
    Vec3 pole = add(Vec3{0, 0, -1}, scale(left, 0.5 * side));
    pole = sub(pole, scale(axis, dot(pole, axis)));
    pole = normalized(pole, forward);
    const Vec3 elbow = add(add(shoulder, scale(axis, along)), scale(pole, offset));
    const Vec3 wrist = sub(hand, scale(normalized(sub(hand, elbow), axis), kHandLength));
    j[h == 0 ? kLeftShoulder : kRightShoulder] = shoulder;
    j[h == 0 ? kLeftElbow : kRightElbow] = elbow;
    j[h == 0 ? kLeftWrist : kRightWrist] = wrist;
    j[h == 0 ? kLeftHand : kRightHand] = hand;
  }

  auto& c = state_.capsules;
  c[0] = {j[kPelvis], j[kNeck], 0.16};
  c[1] = {sub(j[kHead], Vec3{0, 0, 0.04}), add(j[kHead], Vec3{0, 0, 0.04}), 0.11};
  c[2] = {j[kLeftShoulder], j[kLeftElbow], 0.05};
  c[3] = {j[kRightShoulder], j[kRightElbow], 0.05};
  c[4] = {j[kLeftElbow], j[kLeftWrist], 0.04};
  c[5] = {j[kRightElbow], j[kRightWrist], 0.04};
  c[6] = {j[kLeftWrist], j[kLeftHand], 0.035};
  c[7] = {j[kRightWrist], j[kRightHand], 0.035};
  c[8] = {j[kLeftHip], j[kLeftKnee], 0.07};
  c[9] = {j[kRightHip], j[kRightKnee], 0.07};
  c[10] = {j[kLeftKnee], j[kLeftAnkle], 0.05};
  c[11] = {j[kRightKnee], j[kRightAnkle], 0.05};
}

}  // namespace heed::twin

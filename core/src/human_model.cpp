// Human skeleton model: FK, arm Jacobian and hand GIK (see human_model.hpp).
#include "heed/core/human_model.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace heed::model {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kProjectorRegularisation = 1e-8;
// An attempt that does not cut its error to kProgress of its best within
// kStallIterations iterations is abandoned for the next start posture.
constexpr double kProgress = 0.98;
constexpr int kStallIterations = 12;
constexpr int kWarmStallIterations = 3;

// Capsule radii (m): this project's choices, sized to enclose an average adult.
constexpr double kHeadRadius = 0.10;
constexpr double kNeckRadius = 0.06;
constexpr double kThoraxRadius = 0.14;
constexpr double kShouldersRadius = 0.06;
constexpr double kAbdomenRadius = 0.13;
constexpr double kPelvisRadius = 0.11;
constexpr double kUpperArmRadius = 0.05;
constexpr double kForearmRadius = 0.04;
constexpr double kHandRadius = 0.035;
constexpr double kThighRadius = 0.075;
constexpr double kShankRadius = 0.05;
constexpr double kFootRadius = 0.04;

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

double sign(Side s) { return s == Side::Left ? 1.0 : -1.0; }

// The arm's joint axes in the frame each one acts in (see the header's conventions).
Eigen::Vector3d arm_axis(Side side, int i) {
  const double s = sign(side);
  switch (i) {
    case 0:
      return {0, -1, 0};  // shoulder flexion
    case 1:
      return {s, 0, 0};  // shoulder abduction
    case 2:
      return {0, 0, -s};  // shoulder internal rotation, about the upper arm
    case 3:
      return {0, -1, 0};  // elbow flexion
    case 4:
      return {0, 0, -s};  // forearm pronation, about the forearm
    case 5:
      return {0, -1, 0};  // wrist flexion
    default:
      return {s, 0, 0};  // wrist deviation
  }
}

Eigen::Matrix3d torso_rotation(const HumanTorsoVector& t) {
  return rot(Eigen::Vector3d::UnitY(), t[0]) * rot(-Eigen::Vector3d::UnitX(), t[1]) *
         rot(Eigen::Vector3d::UnitZ(), t[2]);
}

struct ArmChain {
  std::array<Eigen::Vector3d, kHumanArmDof> axis;    // in the starting frame
  std::array<Eigen::Vector3d, kHumanArmDof> origin;  // relative to the shoulder
  Eigen::Vector3d elbow, wrist, hand, fingertips, upper_arm_com, forearm_com;
  Eigen::Matrix3d hand_rotation;
};

// The arm from the shoulder, in the frame whose rotation is r0.
void arm_chain(const HumanDimensions& d, Side side, const HumanArmVector& q, const Eigen::Matrix3d& r0, ArmChain& c) {
  Eigen::Matrix3d r = r0;
  const Eigen::Vector3d down(0, 0, -1);
  // Joints first..last-1 turn at `at` (shoulder, elbow, wrist), each about its axis in
  // the frame the joints before it leave.
  auto joints = [&](int first, int last, const Eigen::Vector3d& at) {
    for (int i = first; i < last; ++i) {
      const Eigen::Vector3d a = arm_axis(side, i);
      c.axis[static_cast<std::size_t>(i)] = r * a;
      c.origin[static_cast<std::size_t>(i)] = at;
      r = r * rot(a, q[i]);
    }
  };
  joints(0, 3, Eigen::Vector3d::Zero());
  c.elbow = r * (down * d.upper_arm);
  c.upper_arm_com = d.upper_arm_com_fraction * c.elbow;
  joints(3, 5, c.elbow);
  c.wrist = c.elbow + r * (down * d.forearm);
  c.forearm_com = c.elbow + d.forearm_com_fraction * (c.wrist - c.elbow);
  joints(5, 7, c.wrist);
  c.hand = c.wrist + r * (down * d.grasp);
  c.fingertips = c.wrist + r * (down * d.hand);
  c.hand_rotation = r;
}

constexpr std::array<std::string_view, kHumanJointCount> kJointNames = {
    "pelvis",      "spine",       "chest",           "neck",
    "head",        "eyes",        "left_shoulder",   "left_elbow",
    "left_wrist",  "left_hand",   "left_fingertips", "right_shoulder",
    "right_elbow", "right_wrist", "right_hand",      "right_fingertips",
    "left_hip",    "left_knee",   "left_ankle",      "left_toe",
    "right_hip",   "right_knee",  "right_ankle",     "right_toe"};

constexpr std::array<std::string_view, kHumanSegmentCount> kSegmentNames = {
    "head",           "neck",         "thorax",    "shoulders",       "abdomen",       "pelvis",
    "left_upper_arm", "left_forearm", "left_hand", "right_upper_arm", "right_forearm", "right_hand",
    "left_thigh",     "left_shank",   "left_foot", "right_thigh",     "right_shank",   "right_foot"};

constexpr std::array<std::string_view, kHumanArmDof> kArmJointNames = {
    "shoulder_flexion",  "shoulder_abduction", "shoulder_rotation", "elbow_flexion",
    "forearm_pronation", "wrist_flexion",      "wrist_deviation"};

}  // namespace

std::string_view name(HumanJoint joint) { return kJointNames.at(static_cast<std::size_t>(joint)); }
std::string_view name(HumanSegment segment) { return kSegmentNames.at(static_cast<std::size_t>(segment)); }
std::string_view HumanModel::arm_joint_name(int i) { return kArmJointNames.at(static_cast<std::size_t>(i)); }

HumanModel::HumanModel(const HumanDimensions& dimensions) : d_(dimensions) {
  // Active ranges of motion of an average adult (AAOS-style clinical values, rounded).
  arm_lower_ << -60 * kDeg, -30 * kDeg, -90 * kDeg, 0.0, -80 * kDeg, -70 * kDeg, -20 * kDeg;
  arm_upper_ << 180 * kDeg, 180 * kDeg, 70 * kDeg, 150 * kDeg, 80 * kDeg, 80 * kDeg, 30 * kDeg;
  // SPEC §2.3 rest: arms hanging a little away from the body, elbows slightly bent.
  arm_rest_ << 0.0, 5 * kDeg, 0.0, 15 * kDeg, 0.0, 0.0, 0.0;
  torso_lower_ << -30 * kDeg, -35 * kDeg, -45 * kDeg;
  torso_upper_ << 90 * kDeg, 35 * kDeg, 45 * kDeg;
}

HumanPosture HumanModel::rest_posture(const Eigen::Vector3d& ground, double yaw) const {
  HumanPosture p;
  p.pelvis = Eigen::Vector3d(ground.x(), ground.y(), pelvis_height());
  p.yaw = yaw;
  p.arms = {arm_rest_, arm_rest_};
  return p;
}

void HumanModel::compute(const HumanPosture& p, HumanFrames& out) const {
  using J = HumanJoint;
  using S = HumanSegment;
  auto set = [&](J j, const Eigen::Vector3d& v) { out.joints[static_cast<std::size_t>(j)] = v; };
  auto cap = [&](S s, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
    out.capsules[static_cast<std::size_t>(s)] = geometry::Capsule{a, b, r};
  };
  const Eigen::Matrix3d yaw = rot(Eigen::Vector3d::UnitZ(), p.yaw);
  out.body = Eigen::Isometry3d::Identity();
  out.body.linear() = yaw;
  out.body.translation() = p.pelvis;

  const Eigen::Vector3d pelvis = p.pelvis;
  const Eigen::Vector3d spine = pelvis + yaw * Eigen::Vector3d(0, 0, d_.spine_offset);
  const Eigen::Matrix3d torso = yaw * torso_rotation(p.torso);
  const Eigen::Vector3d chest = spine + torso * Eigen::Vector3d(0, 0, d_.chest_offset);
  const Eigen::Vector3d neck = chest + torso * Eigen::Vector3d(0, 0, d_.neck_offset);
  out.chest = Eigen::Isometry3d::Identity();
  out.chest.linear() = torso;
  out.chest.translation() = chest;
  const Eigen::Matrix3d head_r =
      torso * rot(Eigen::Vector3d::UnitZ(), p.head_yaw) * rot(Eigen::Vector3d::UnitY(), p.head_pitch);
  const Eigen::Vector3d head = neck + head_r * Eigen::Vector3d(0, 0, d_.head_offset);
  out.head = Eigen::Isometry3d::Identity();
  out.head.linear() = head_r;
  out.head.translation() = head;
  const Eigen::Vector3d eyes = head + head_r * Eigen::Vector3d(d_.eyes_forward, 0, d_.eyes_up);
  out.gaze = head_r.col(0);
  set(J::Pelvis, pelvis);
  set(J::Spine, spine);
  set(J::Chest, chest);
  set(J::Neck, neck);
  set(J::Head, head);
  set(J::Eyes, eyes);
  cap(S::Head, head + head_r * Eigen::Vector3d(0, 0, -0.03), head + head_r * Eigen::Vector3d(0, 0, 0.03), kHeadRadius);
  cap(S::Neck, neck, head, kNeckRadius);
  cap(S::Thorax, chest, neck - torso * Eigen::Vector3d(0, 0, 0.04), kThoraxRadius);
  cap(S::Abdomen, spine, chest, kAbdomenRadius);

  for (int si = 0; si < 2; ++si) {
    const Side side = si == 0 ? Side::Left : Side::Right;
    const double s = sign(side);
    const int base = si == 0 ? static_cast<int>(J::LeftShoulder) : static_cast<int>(J::RightShoulder);
    const Eigen::Vector3d shoulder =
        chest + torso * Eigen::Vector3d(0, s * d_.shoulder_half_width, d_.shoulder_above_chest);
    ArmChain c;
    arm_chain(d_, side, p.arms[static_cast<std::size_t>(si)], torso, c);
    out.joints[static_cast<std::size_t>(base + 0)] = shoulder;
    out.joints[static_cast<std::size_t>(base + 1)] = shoulder + c.elbow;
    out.joints[static_cast<std::size_t>(base + 2)] = shoulder + c.wrist;
    out.joints[static_cast<std::size_t>(base + 3)] = shoulder + c.hand;
    out.joints[static_cast<std::size_t>(base + 4)] = shoulder + c.fingertips;
    out.upper_arm_com[static_cast<std::size_t>(si)] = shoulder + c.upper_arm_com;
    out.forearm_com[static_cast<std::size_t>(si)] = shoulder + c.forearm_com;
    const int seg = si == 0 ? static_cast<int>(S::LeftUpperArm) : static_cast<int>(S::RightUpperArm);
    const Eigen::Vector3d hand_dir = (c.fingertips - c.wrist).normalized();
    out.capsules[static_cast<std::size_t>(seg + 0)] = {shoulder, shoulder + c.elbow, kUpperArmRadius};
    out.capsules[static_cast<std::size_t>(seg + 1)] = {shoulder + c.elbow, shoulder + c.wrist, kForearmRadius};
    out.capsules[static_cast<std::size_t>(seg + 2)] = {shoulder + c.wrist,
                                                       shoulder + c.fingertips - kHandRadius * hand_dir, kHandRadius};

    // Leg.
    const LegAngles& leg = p.legs[static_cast<std::size_t>(si)];
    const int lbase = si == 0 ? static_cast<int>(J::LeftHip) : static_cast<int>(J::RightHip);
    const Eigen::Vector3d hip = pelvis + yaw * Eigen::Vector3d(0, s * d_.hip_half_width, 0);
    Eigen::Matrix3d r =
        yaw * rot(-Eigen::Vector3d::UnitY(), leg.hip_flexion) * rot(Eigen::Vector3d(s, 0, 0), leg.hip_abduction);
    const Eigen::Vector3d knee = hip + r * Eigen::Vector3d(0, 0, -d_.thigh);
    r = r * rot(Eigen::Vector3d::UnitY(), leg.knee_flexion);
    const Eigen::Vector3d ankle = knee + r * Eigen::Vector3d(0, 0, -d_.shank);
    r = r * rot(-Eigen::Vector3d::UnitY(), leg.ankle_flexion);
    const Eigen::Vector3d toe = ankle + r * Eigen::Vector3d(d_.foot_length, 0, -d_.ankle_height);
    out.joints[static_cast<std::size_t>(lbase + 0)] = hip;
    out.joints[static_cast<std::size_t>(lbase + 1)] = knee;
    out.joints[static_cast<std::size_t>(lbase + 2)] = ankle;
    out.joints[static_cast<std::size_t>(lbase + 3)] = toe;
    const int lseg = si == 0 ? static_cast<int>(S::LeftThigh) : static_cast<int>(S::RightThigh);
    out.capsules[static_cast<std::size_t>(lseg + 0)] = {hip, knee, kThighRadius};
    out.capsules[static_cast<std::size_t>(lseg + 1)] = {knee, ankle, kShankRadius};
    out.capsules[static_cast<std::size_t>(lseg + 2)] = {
        ankle, ankle + r * Eigen::Vector3d(d_.foot_length - kFootRadius, 0, -d_.ankle_height + kFootRadius),
        kFootRadius};
  }
  cap(S::Shoulders, out[J::LeftShoulder], out[J::RightShoulder], kShouldersRadius);
  cap(S::Pelvis, out[J::LeftHip], out[J::RightHip], kPelvisRadius);
}

Eigen::Vector3d HumanModel::hand_from_shoulder(Side side, const HumanArmVector& q) const {
  ArmChain c;
  arm_chain(d_, side, q, Eigen::Matrix3d::Identity(), c);
  return c.hand;
}

HumanArmJacobian HumanModel::arm_jacobian(Side side, const HumanArmVector& q) const {
  ArmChain c;
  arm_chain(d_, side, q, Eigen::Matrix3d::Identity(), c);
  HumanArmJacobian j;
  for (int i = 0; i < kHumanArmDof; ++i)
    j.col(i) = c.axis[static_cast<std::size_t>(i)].cross(c.hand - c.origin[static_cast<std::size_t>(i)]);
  return j;
}

void HumanModel::arm_centres_of_mass(Side side, const HumanArmVector& q, Eigen::Vector3d& upper_arm,
                                     Eigen::Vector3d& forearm) const {
  ArmChain c;
  arm_chain(d_, side, q, Eigen::Matrix3d::Identity(), c);
  upper_arm = c.upper_arm_com;
  forearm = c.forearm_com;
}

void HumanModel::reach_chain(Side side, const ReachVector& q, Eigen::Vector3d& hand,
                             Eigen::Matrix<double, 3, kReachDof>& jacobian) const {
  const Eigen::Vector3d spine(0, 0, d_.spine_offset);
  const HumanTorsoVector t = q.head<kHumanTorsoDof>();
  // Torso axes as they act in sequence: flexion about y, lateral bend about −x, twist about z.
  const Eigen::Matrix3d r1 = rot(Eigen::Vector3d::UnitY(), t[0]);
  const Eigen::Matrix3d r2 = r1 * rot(-Eigen::Vector3d::UnitX(), t[1]);
  const Eigen::Matrix3d torso = r2 * rot(Eigen::Vector3d::UnitZ(), t[2]);
  const Eigen::Vector3d torso_axes[3] = {Eigen::Vector3d::UnitY(), r1 * -Eigen::Vector3d::UnitX(),
                                         r2 * Eigen::Vector3d::UnitZ()};
  const Eigen::Vector3d shoulder = spine + torso * Eigen::Vector3d(0, sign(side) * d_.shoulder_half_width,
                                                                   d_.chest_offset + d_.shoulder_above_chest);
  ArmChain c;
  arm_chain(d_, side, q.tail<kHumanArmDof>(), torso, c);
  hand = shoulder + c.hand;
  for (int i = 0; i < kHumanTorsoDof; ++i) jacobian.col(i) = torso_axes[i].cross(hand - spine);
  for (int i = 0; i < kHumanArmDof; ++i)
    jacobian.col(kHumanTorsoDof + i) =
        c.axis[static_cast<std::size_t>(i)].cross(hand - shoulder - c.origin[static_cast<std::size_t>(i)]);
}

Eigen::Vector3d HumanModel::hand_from_pelvis(Side side, const HumanTorsoVector& torso, const HumanArmVector& q) const {
  ReachVector v;
  v << torso, q;
  Eigen::Vector3d hand;
  Eigen::Matrix<double, 3, kReachDof> j;
  reach_chain(side, v, hand, j);
  return hand;
}

HumanReachResult HumanModel::reach(Side side, const Eigen::Vector3d& target, const HumanReachOptions& o) const {
  ReachVector lower, upper, rest;
  lower << torso_lower_, arm_lower_;
  upper << torso_upper_, arm_upper_;
  rest << HumanTorsoVector::Zero(), arm_rest_;
  // Joint-space scaling: torso joints cost torso_weight² more to move (or are frozen).
  ReachVector scale = ReachVector::Ones();
  scale.head<kHumanTorsoDof>().setConstant(o.use_torso ? 1.0 / o.torso_weight : 0.0);
  Eigen::Vector3d goal = target;
  if (!o.use_torso)
    goal += Eigen::Vector3d(0, sign(side) * d_.shoulder_half_width,
                            d_.spine_offset + d_.chest_offset + d_.shoulder_above_chest);

  HumanReachResult best;
  best.error = std::numeric_limits<double>::infinity();
  int total = 0;
  std::uint64_t random_state = 0x9E3779B97F4A7C15ull;
  for (int attempt = o.start_arm ? -1 : 0; attempt <= o.restarts && !best.converged; ++attempt) {
    ReachVector q = rest;
    if (attempt == -1) q.tail<kHumanArmDof>() = o.start_arm->cwiseMax(arm_lower_).cwiseMin(arm_upper_);
    if (attempt == 1) q[kHumanTorsoDof + 0] = 90 * kDeg;   // arm forward
    if (attempt == 2) q[kHumanTorsoDof + 1] = 90 * kDeg;   // arm to the side
    if (attempt == 3) q[kHumanTorsoDof + 0] = 150 * kDeg;  // arm up
    if (attempt >= 4) {                                    // deterministic pseudo-random arm postures
      for (int i = 0; i < kHumanArmDof; ++i) {
        random_state ^= random_state << 13;
        random_state ^= random_state >> 7;
        random_state ^= random_state << 17;
        const double u = static_cast<double>(random_state >> 11) * 0x1.0p-53;
        q[kHumanTorsoDof + i] = arm_lower_[i] + (0.1 + 0.8 * u) * (arm_upper_[i] - arm_lower_[i]);
      }
    }
    double attempt_best = std::numeric_limits<double>::infinity();
    int last_progress = 0;
    for (int it = 0;; ++it) {
      Eigen::Vector3d hand;
      Eigen::Matrix<double, 3, kReachDof> jac;
      reach_chain(side, q, hand, jac);
      const Eigen::Vector3d e = goal - hand;
      const double error = e.norm();
      const bool converged = error <= o.tolerance;
      if (converged || error < best.error) {
        best.error = error;
        best.converged = converged;
        best.torso = q.head<kHumanTorsoDof>();
        best.arm = q.tail<kHumanArmDof>();
        best.iterations = total + it;
      }
      if (error < kProgress * attempt_best) {
        attempt_best = error;
        last_progress = it;
      }
      const bool warm = attempt == -1;
      const bool stalled = (warm || o.restarts > attempt) &&
                           it - last_progress > (warm ? kWarmStallIterations : kStallIterations);
      if (converged || stalled || it >= o.max_iterations) {
        total += it;
        if (warm && stalled && best.error <= o.warm_give_up) return best;
        break;
      }
      ReachVector active = scale;
      ReachVector dq = ReachVector::Zero();
      for (int pass = 0; pass < 3; ++pass) {
        const Eigen::Matrix<double, 3, kReachDof> js = jac * active.asDiagonal();
        const Eigen::Matrix3d jjt = js * js.transpose();
        const double lambda2 = o.damping * o.damping + o.error_damping * e.squaredNorm();
        const Eigen::Matrix3d damped = jjt + lambda2 * Eigen::Matrix3d::Identity();
        ReachVector step = js.transpose() * damped.llt().solve(e);
        if (o.nullspace_gain > 0.0) {
          // In the scaled coordinates of `step` (q = active ∘ q_scaled).
          ReachVector secondary;
          for (int i = 0; i < kReachDof; ++i)
            secondary[i] = active[i] > 0.0 ? o.nullspace_gain * (rest[i] - q[i]) / active[i] : 0.0;
          const Eigen::Matrix3d undamped = jjt + kProjectorRegularisation * Eigen::Matrix3d::Identity();
          step += secondary - js.transpose() * undamped.llt().solve(js * secondary);
        }
        dq = active.cwiseProduct(step);  // back to joint coordinates
        const double largest = dq.cwiseAbs().maxCoeff();
        if (largest > o.max_step) dq *= o.max_step / largest;
        bool changed = false;
        for (int i = 0; i < kReachDof; ++i) {
          if (active[i] == 0.0) continue;
          const bool at_upper = q[i] >= upper[i] - 1e-9 && dq[i] > 0.0;
          const bool at_lower = q[i] <= lower[i] + 1e-9 && dq[i] < 0.0;
          if (at_upper || at_lower) {
            active[i] = 0.0;
            changed = true;
          }
        }
        if (!changed) break;
      }
      q = (q + dq).cwiseMax(lower).cwiseMin(upper);
      if (!o.use_torso) q.head<kHumanTorsoDof>().setZero();
    }
  }
  return best;
}

std::vector<msg::HumanJoint> HumanModel::joints_message(const HumanFrames& frames) {
  std::vector<msg::HumanJoint> out;
  out.reserve(kHumanJointCount);
  for (int i = 0; i < kHumanJointCount; ++i)
    out.push_back({std::string(kJointNames[static_cast<std::size_t>(i)]),
                   geometry::to_msg(frames.joints[static_cast<std::size_t>(i)])});
  return out;
}

}  // namespace heed::model

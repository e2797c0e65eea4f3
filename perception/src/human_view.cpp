#include "heed/perception/human_view.hpp"

#include <cmath>
#include <optional>
#include <string_view>

#include "heed/core/human_model.hpp"
#include "heed/perception/sensors.hpp"

namespace heed::perception {
namespace {

using model::HumanJoint;
using model::HumanSegment;

// Body proportions of a standing person relative to the pelvis point, and capsule
// radii, from the human model (computed once).
struct Standing {
  model::HumanModel human;
  model::HumanFrames rest;
  Eigen::Vector3d pelvis;
  Standing() : rest(human.compute(human.rest_posture())), pelvis(rest[HumanJoint::Pelvis]) {}
  Eigen::Vector3d offset(HumanJoint j) const { return rest[j] - pelvis; }  // body frame, yaw 0
  double radius(HumanSegment s) const { return rest.capsule(s).radius; }
};
const Standing& standing() {
  static const Standing s;
  return s;
}

Eigen::Vector3d rotate_yaw(const Eigen::Vector3d& v, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// The capsules of the model's segments, by the joints at their ends.
struct SegmentEnds {
  HumanSegment segment;
  HumanJoint a, b;
};
constexpr SegmentEnds kSegments[] = {
    {HumanSegment::Neck, HumanJoint::Neck, HumanJoint::Head},
    {HumanSegment::Thorax, HumanJoint::Chest, HumanJoint::Neck},
    {HumanSegment::Shoulders, HumanJoint::LeftShoulder, HumanJoint::RightShoulder},
    {HumanSegment::Abdomen, HumanJoint::Spine, HumanJoint::Chest},
    {HumanSegment::Pelvis, HumanJoint::Pelvis, HumanJoint::Spine},
    {HumanSegment::LeftUpperArm, HumanJoint::LeftShoulder, HumanJoint::LeftElbow},
    {HumanSegment::LeftForearm, HumanJoint::LeftElbow, HumanJoint::LeftWrist},
    {HumanSegment::LeftHand, HumanJoint::LeftWrist, HumanJoint::LeftFingertips},
    {HumanSegment::RightUpperArm, HumanJoint::RightShoulder, HumanJoint::RightElbow},
    {HumanSegment::RightForearm, HumanJoint::RightElbow, HumanJoint::RightWrist},
    {HumanSegment::RightHand, HumanJoint::RightWrist, HumanJoint::RightFingertips},
    {HumanSegment::LeftThigh, HumanJoint::LeftHip, HumanJoint::LeftKnee},
    {HumanSegment::LeftShank, HumanJoint::LeftKnee, HumanJoint::LeftAnkle},
    {HumanSegment::LeftFoot, HumanJoint::LeftAnkle, HumanJoint::LeftToe},
    {HumanSegment::RightThigh, HumanJoint::RightHip, HumanJoint::RightKnee},
    {HumanSegment::RightShank, HumanJoint::RightKnee, HumanJoint::RightAnkle},
    {HumanSegment::RightFoot, HumanJoint::RightAnkle, HumanJoint::RightToe},
};

// Fills every model joint: from the skeleton where present, else from the standing
// proportions placed at the pelvis with the heading `yaw`.
void complete_joints(std::array<std::optional<Eigen::Vector3d>, model::kHumanJointCount>& joints,
                     const Eigen::Vector3d& pelvis, double yaw) {
  const Standing& s = standing();
  for (int j = 0; j < model::kHumanJointCount; ++j)
    if (!joints[static_cast<std::size_t>(j)])
      joints[static_cast<std::size_t>(j)] = pelvis + rotate_yaw(s.offset(static_cast<HumanJoint>(j)), yaw);
}

void finish(std::array<std::optional<Eigen::Vector3d>, model::kHumanJointCount>& joints, double yaw,
            HumanView& out) {
  // An arm whose hand is known but not its elbow (the planner's snapshot, a partial
  // skeleton) is laid along the shoulder–hand line rather than left hanging at rest.
  const Standing& st = standing();
  for (int side = 0; side < 2; ++side) {
    const HumanJoint shoulder_j = side == 0 ? HumanJoint::LeftShoulder : HumanJoint::RightShoulder;
    const HumanJoint elbow_j = side == 0 ? HumanJoint::LeftElbow : HumanJoint::RightElbow;
    const HumanJoint wrist_j = side == 0 ? HumanJoint::LeftWrist : HumanJoint::RightWrist;
    const HumanJoint hand_j = side == 0 ? HumanJoint::LeftHand : HumanJoint::RightHand;
    const HumanJoint tips_j = side == 0 ? HumanJoint::LeftFingertips : HumanJoint::RightFingertips;
    auto& hand = joints[static_cast<std::size_t>(hand_j)];
    if (!hand || joints[static_cast<std::size_t>(elbow_j)]) continue;
    auto& shoulder = joints[static_cast<std::size_t>(shoulder_j)];
    if (!shoulder) shoulder = out.pelvis + rotate_yaw(st.offset(shoulder_j), yaw);
    const Eigen::Vector3d d = *hand - *shoulder;
    joints[static_cast<std::size_t>(elbow_j)] = *shoulder + 0.45 * d;
    joints[static_cast<std::size_t>(wrist_j)] = *shoulder + 0.85 * d;
    if (!joints[static_cast<std::size_t>(tips_j)]) joints[static_cast<std::size_t>(tips_j)] = *hand + 0.12 * d.normalized();
  }
  complete_joints(joints, out.pelvis, yaw);
  auto at = [&](HumanJoint j) { return *joints[static_cast<std::size_t>(j)]; };
  out.head = at(HumanJoint::Head);
  out.eyes = at(HumanJoint::Eyes);
  out.feet = 0.5 * (at(HumanJoint::LeftAnkle) + at(HumanJoint::RightAnkle));
  out.feet.z() = std::min(out.feet.z(), out.pelvis.z());
  out.shoulders[0] = {at(HumanJoint::LeftShoulder), yaw};
  out.shoulders[1] = {at(HumanJoint::RightShoulder), yaw};
  const Standing& s = st;
  out.body.clear();
  out.body.reserve(std::size(kSegments) + 1);
  // The head as a capsule of zero length (a sphere) at the head centre.
  out.body.push_back({out.head, out.head, s.radius(HumanSegment::Head)});
  for (const SegmentEnds& e : kSegments) out.body.push_back({at(e.a), at(e.b), s.radius(e.segment)});
}

}  // namespace

void view_from_skeleton(const msg::HumanSkeleton& skeleton, HumanView& out) {
  out.id = skeleton.id;
  out.tracked = skeleton.tracked;
  std::array<std::optional<Eigen::Vector3d>, model::kHumanJointCount> joints{};
  for (const msg::HumanJoint& j : skeleton.joints) {
    for (int k = 0; k < model::kHumanJointCount; ++k) {
      if (model::name(static_cast<HumanJoint>(k)) == j.name) {
        joints[static_cast<std::size_t>(k)] = geometry::to_eigen(j.position);
        break;
      }
    }
  }
  out.gaze = geometry::to_eigen(skeleton.gaze);
  if (out.gaze.norm() < 1e-9) out.gaze = Eigen::Vector3d::UnitX();
  out.gaze.normalize();
  const auto& pelvis = joints[static_cast<std::size_t>(HumanJoint::Pelvis)];
  out.pelvis = pelvis ? *pelvis : Eigen::Vector3d(0, 0, standing().pelvis.z());
  // Torso heading: perpendicular to the shoulder line when both shoulders are seen,
  // else the gaze's heading.
  double yaw = std::atan2(out.gaze.y(), out.gaze.x());
  const auto& ls = joints[static_cast<std::size_t>(HumanJoint::LeftShoulder)];
  const auto& rs = joints[static_cast<std::size_t>(HumanJoint::RightShoulder)];
  if (ls && rs) {
    const Eigen::Vector3d left = *ls - *rs;  // points to the human's left
    if (std::hypot(left.x(), left.y()) > 0.05) yaw = std::atan2(-left.x(), left.y());
  }
  for (int side = 0; side < 2; ++side) {
    const auto& hand = joints[static_cast<std::size_t>(side == 0 ? HumanJoint::LeftHand : HumanJoint::RightHand)];
    out.hands[static_cast<std::size_t>(side)] =
        hand ? *hand : out.pelvis + rotate_yaw(standing().offset(side == 0 ? HumanJoint::LeftHand : HumanJoint::RightHand), yaw);
  }
  finish(joints, yaw, out);
}

void view_from_facts(const msg::HumanFacts& facts, HumanView& out) {
  out.id = facts.id;
  out.tracked = facts.tracked;
  out.pelvis = geometry::to_eigen(facts.pelvis);
  out.pelvis_velocity = geometry::to_eigen(facts.pelvis_velocity);
  out.gaze = geometry::to_eigen(facts.gaze);
  if (out.gaze.norm() < 1e-9) out.gaze = Eigen::Vector3d::UnitX();
  out.gaze.normalize();
  const double yaw = std::atan2(out.gaze.y(), out.gaze.x());
  std::array<std::optional<Eigen::Vector3d>, model::kHumanJointCount> joints{};
  for (int side = 0; side < 2; ++side) {
    const auto& h = facts.hands[static_cast<std::size_t>(side)];
    out.hands[static_cast<std::size_t>(side)] = geometry::to_eigen(h.position);
    out.hand_velocity[static_cast<std::size_t>(side)] = geometry::to_eigen(h.velocity);
    joints[static_cast<std::size_t>(side == 0 ? HumanJoint::LeftHand : HumanJoint::RightHand)] =
        out.hands[static_cast<std::size_t>(side)];
  }
  finish(joints, yaw, out);
}

}  // namespace heed::perception

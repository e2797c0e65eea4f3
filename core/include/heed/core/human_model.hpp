// A kinematic model of a standing adult: skeleton, capsule geometry, segment masses,
// joint limits and the rest posture of SPEC §2.3, with forward kinematics, the arm
// Jacobian and a damped least-squares generalised IK (GIK) for the hand.
//
// Who uses it: the twin moves its kinematic human bodies with it and publishes the
// joint positions (msg::HumanJoint, names below); perception builds FCL capsules for
// c_dist(h, r) and computes reachability (Eq. 4–7: GIK, f1 displacement from rest,
// f2 potential energy of upper arm and forearm from the segment masses, f3 limits).
//
// Skeleton: pelvis → spine (3 torso DOF at the lumbar joint: flexion, lateral bend,
// twist) → chest → neck (head pitch and yaw) → head, eyes, gaze. Each arm has 7 DOF:
// shoulder flexion, abduction, internal rotation; elbow flexion; forearm pronation;
// wrist flexion and deviation. Each leg: hip flexion and abduction, knee, ankle.
//
// Frames: the human's body frame has x forward, y to its left, z up; the world pose
// is the pelvis position (the midpoint of the hip joints, at pelvis_height() when
// standing) and the yaw of the body x axis. At all-zero angles the person stands
// upright, arms hanging straight down, looking along +x. Positive angles: flexion
// moves a segment forward (knee: the shank backward), abduction away from the body,
// internal rotation and pronation turn the forearm toward the body, head pitch looks
// down, head yaw and torso twist turn to the left, lateral bend leans to the left.
//
// Dimensions: an average adult of 1.75 m and 75 kg. Segment lengths and landmark
// heights are Winter's proportions of the body height (D. A. Winter, Biomechanics and
// Motor Control of Human Movement, 4th ed. 2009, Fig. 4.1, after Drillis & Contini):
// upper arm 0.186 H, forearm 0.146 H, hand 0.108 H, thigh 0.245 H, shank 0.246 H,
// ankle 0.039 H, shoulder 0.818 H, eyes 0.936 H; segment masses and centre-of-mass
// positions from Winter's Table 4.1 (after Dempster): upper arm 0.028 M at 0.436 of
// its length from the shoulder, forearm 0.016 M at 0.430, hand 0.006 M, thigh
// 0.100 M, shank 0.0465 M, foot 0.0145 M, head and neck 0.081 M, trunk 0.497 M.
// The widths (hip joints 0.18 m apart, shoulder joints 0.38 m) and capsule radii are
// this project's choices, sized to enclose an average body.
//
// Everything after construction works on fixed-size types and is real-time safe,
// except joints_message() which fills a std::vector of strings for a message.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heed/core/geometry.hpp"
#include "heed/core/messages.hpp"

namespace heed::model {

inline constexpr int kHumanArmDof = 7;
inline constexpr int kHumanTorsoDof = 3;
using HumanArmVector = Eigen::Matrix<double, kHumanArmDof, 1>;
using HumanTorsoVector = Eigen::Vector3d;  // spine flexion, lateral bend, twist (rad)
using HumanArmJacobian = Eigen::Matrix<double, 3, kHumanArmDof>;

enum class Side : int { Left = 0, Right = 1 };

// Indices of HumanFrames::joints; the names are the stable strings of msg::HumanJoint.
enum class HumanJoint : int {
  Pelvis, Spine, Chest, Neck, Head, Eyes,
  LeftShoulder, LeftElbow, LeftWrist, LeftHand, LeftFingertips,
  RightShoulder, RightElbow, RightWrist, RightHand, RightFingertips,
  LeftHip, LeftKnee, LeftAnkle, LeftToe,
  RightHip, RightKnee, RightAnkle, RightToe,
  Count
};
inline constexpr int kHumanJointCount = static_cast<int>(HumanJoint::Count);
// "pelvis", "spine", "chest", "neck", "head", "eyes", "left_shoulder", "left_elbow",
// "left_wrist", "left_hand" (the grasp point in the palm), "left_fingertips", ...,
// "left_hip", "left_knee", "left_ankle", "left_toe", ...
std::string_view name(HumanJoint joint);

// Indices of HumanFrames::capsules.
enum class HumanSegment : int {
  Head, Neck, Thorax, Shoulders, Abdomen, Pelvis,
  LeftUpperArm, LeftForearm, LeftHand, RightUpperArm, RightForearm, RightHand,
  LeftThigh, LeftShank, LeftFoot, RightThigh, RightShank, RightFoot,
  Count
};
inline constexpr int kHumanSegmentCount = static_cast<int>(HumanSegment::Count);
std::string_view name(HumanSegment segment);  // "head", ..., "left_upper_arm", ...

struct HumanDimensions {
  double height = 1.75;  // m
  double mass = 75.0;    // kg
  // Lengths (m), defaults from the proportions above for height 1.75.
  double ankle_height = 0.039 * 1.75;
  double shank = 0.246 * 1.75;
  double thigh = 0.245 * 1.75;
  double hip_half_width = 0.09;
  double foot_length = 0.15;      // ankle to toe, horizontal
  double spine_offset = 0.10;     // pelvis → lumbar joint
  double chest_offset = 0.22;     // lumbar joint → chest point
  double neck_offset = 0.20;      // chest → neck (C7)
  double shoulder_half_width = 0.19;
  double shoulder_above_chest = 0.818 * 1.75 - (0.039 + 0.246 + 0.245) * 1.75 - 0.10 - 0.22;  // shoulder at 0.818 H
  double head_offset = 0.17;      // neck → head centre
  double eyes_forward = 0.08;     // head centre → eyes
  double eyes_up = 0.02;
  double upper_arm = 0.186 * 1.75;
  double forearm = 0.146 * 1.75;
  double hand = 0.108 * 1.75;     // wrist → fingertips
  double grasp = 0.08;            // wrist → grasp point in the palm ("left_hand")
  // Segment masses as fractions of `mass`, centres of mass as fractions of the length.
  double upper_arm_mass_fraction = 0.028;
  double forearm_mass_fraction = 0.016;
  double hand_mass_fraction = 0.006;
  double upper_arm_com_fraction = 0.436;
  double forearm_com_fraction = 0.430;
};

struct LegAngles {
  double hip_flexion = 0.0;
  double hip_abduction = 0.0;
  double knee_flexion = 0.0;
  double ankle_flexion = 0.0;  // dorsiflexion (toes up) positive
};

struct HumanPosture {
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();  // world position of the pelvis point
  double yaw = 0.0;                                  // heading of the body x axis
  HumanTorsoVector torso = HumanTorsoVector::Zero();
  double head_pitch = 0.0;  // look down positive
  double head_yaw = 0.0;    // look left positive
  std::array<HumanArmVector, 2> arms{HumanArmVector::Zero(), HumanArmVector::Zero()};  // by Side
  std::array<LegAngles, 2> legs{};
};

// Everything the FK gives for one posture, world frame.
struct HumanFrames {
  std::array<Eigen::Vector3d, kHumanJointCount> joints;
  std::array<geometry::Capsule, kHumanSegmentCount> capsules;
  Eigen::Vector3d gaze = Eigen::Vector3d::UnitX();  // unit, from the eyes
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();  // pelvis point, yaw
  Eigen::Isometry3d chest = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d head = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, 2> upper_arm_com;  // by Side, for Eq. 5's f2
  std::array<Eigen::Vector3d, 2> forearm_com;

  const Eigen::Vector3d& operator[](HumanJoint j) const { return joints[static_cast<std::size_t>(j)]; }
  const geometry::Capsule& capsule(HumanSegment s) const { return capsules[static_cast<std::size_t>(s)]; }
  const Eigen::Vector3d& hand(Side s) const { return (*this)[s == Side::Left ? HumanJoint::LeftHand : HumanJoint::RightHand]; }
};

struct HumanReachOptions {
  bool use_torso = true;          // add the 3 torso DOF (kept near rest: see torso_weight)
  double torso_weight = 3.0;      // joint-space weight of the torso against the arm joints
  int max_iterations = 100;
  int restarts = 6;               // further attempts from other start postures when one stalls
  double tolerance = 1e-3;        // m
  double damping = 0.02;          // λ₀ (m)
  double error_damping = 0.1;
  double max_step = 0.5;          // rad per iteration
  double nullspace_gain = 0.1;    // pull toward the rest posture in the null space
  // A warm start tried before the rest posture (e.g. the last solution of a moving
  // hand): at 1 kHz the hand moves about a millimetre a step, so a solve from the last
  // posture converges in one or two iterations instead of a dozen from rest. A warm
  // attempt that stalls within a few iterations ends the solve with its best (a
  // target out of reach stays out of reach) unless it is still further than
  // warm_give_up from the target, when the cold starts follow.
  std::optional<HumanArmVector> start_arm;
  double warm_give_up = 0.05;  // m
};

struct [[nodiscard]] HumanReachResult {
  bool converged = false;
  double error = 0.0;  // m, |target − hand|
  int iterations = 0;
  HumanArmVector arm = HumanArmVector::Zero();
  HumanTorsoVector torso = HumanTorsoVector::Zero();
};

class HumanModel {
 public:
  explicit HumanModel(const HumanDimensions& dimensions = {});

  const HumanDimensions& dimensions() const { return d_; }
  // Height of the pelvis point when standing straight.
  double pelvis_height() const { return d_.ankle_height + d_.shank + d_.thigh; }

  // Joint limits and rest posture of one arm (SPEC §2.3: arms hanging, elbows
  // slightly bent), in the joint order of HumanArmVector.
  const HumanArmVector& arm_lower() const { return arm_lower_; }
  const HumanArmVector& arm_upper() const { return arm_upper_; }
  const HumanArmVector& arm_rest() const { return arm_rest_; }
  const HumanTorsoVector& torso_lower() const { return torso_lower_; }
  const HumanTorsoVector& torso_upper() const { return torso_upper_; }
  static std::string_view arm_joint_name(int i);  // "shoulder_flexion", ..., "wrist_deviation"
  double upper_arm_mass() const { return d_.upper_arm_mass_fraction * d_.mass; }
  double forearm_mass() const { return d_.forearm_mass_fraction * d_.mass; }

  // Standing in the rest posture at the floor position `ground` (z ignored), facing yaw.
  HumanPosture rest_posture(const Eigen::Vector3d& ground = Eigen::Vector3d::Zero(), double yaw = 0.0) const;

  // --- real-time safe ----------------------------------------------------------
  void compute(const HumanPosture& posture, HumanFrames& out) const;
  HumanFrames compute(const HumanPosture& posture) const {
    HumanFrames f;
    compute(posture, f);
    return f;
  }

  // The hand (grasp point) relative to the shoulder joint, in the chest frame (x
  // forward, y left, z up of the upper body), and its 3×7 Jacobian.
  Eigen::Vector3d hand_from_shoulder(Side side, const HumanArmVector& q) const;
  HumanArmJacobian arm_jacobian(Side side, const HumanArmVector& q) const;
  // Upper-arm and forearm centres of mass relative to the shoulder, chest frame.
  void arm_centres_of_mass(Side side, const HumanArmVector& q, Eigen::Vector3d& upper_arm,
                           Eigen::Vector3d& forearm) const;

  // The hand relative to the pelvis point in the body frame (yaw 0), with torso.
  Eigen::Vector3d hand_from_pelvis(Side side, const HumanTorsoVector& torso, const HumanArmVector& q) const;

  // GIK: place the hand at `target`, given relative to the pelvis point in the body
  // frame (use_torso), or relative to the shoulder in the chest frame (!use_torso, the
  // torso stays at rest). DLS with the null-space term toward the rest posture and
  // joint-limit clamping. Failure is a value.
  HumanReachResult reach(Side side, const Eigen::Vector3d& target, const HumanReachOptions& options = {}) const;
  // --- end of the real-time safe part -------------------------------------------

  // The joints as message entries (names from name(HumanJoint)); allocates.
  static std::vector<msg::HumanJoint> joints_message(const HumanFrames& frames);

 private:
  static constexpr int kReachDof = kHumanTorsoDof + kHumanArmDof;
  using ReachVector = Eigen::Matrix<double, kReachDof, 1>;
  // Hand position and the world axes/points of every DOF of torso + arm, body frame.
  void reach_chain(Side side, const ReachVector& q, Eigen::Vector3d& hand,
                   Eigen::Matrix<double, 3, kReachDof>& jacobian) const;

  HumanDimensions d_;
  HumanArmVector arm_lower_, arm_upper_, arm_rest_;
  HumanTorsoVector torso_lower_, torso_upper_;
};

}  // namespace heed::model

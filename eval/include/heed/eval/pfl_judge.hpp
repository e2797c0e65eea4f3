// The evaluation's judge of robot-human contacts by ISO/TS 15066's power and force
// limiting (PFL), on ground truth.
//
// Input: the twin's WorldTruth (its `contacts`: Bullet's contact points between a human
// body capsule and an arm link or the object the gripper holds, with the human point's
// velocity) and the JointState of the same step (the arm's q and q̇). The judge works
// out, per contact, what a safety assessor would (docs/handover.md):
//   - the body region (core/pfl_model.hpp's map of heed's capsules onto the standard's
//     regions; the head's and the trunk's front or back from the gaze and the pelvis's
//     heading);
//   - the relative speed along the contact normal: the robot point's velocity J(q)·q̇
//     at the contact (URDF kinematics; on a finger, plus half the rate of the gripper's
//     opening along the finger's joint axis, from consecutive JointStates) less the
//     human point's, closing speeds only;
//   - the robot's effective mass along the normal at that point, from the URDF's
//     inertias (the Cartesian mass matrix, with the held object as a point mass at the
//     tcp), and the reduced mass with the region's m_H;
//   - the energy ½ μ v_rel², the region's permissible transient energy F_t²/(2k), and
//     their ratio (infinite where no transient contact is permitted: head and face);
//   - whether the contact is transient or quasi-static (clamping): the body part is
//     trapped when, behind it along the contact normal within its own thickness plus
//     safety.pfl.clamp_gap_m, there is a fixture (a table, a basket: WorldTruth's
//     boxes) or another robot part touching it from the opposite side, while the robot
//     moves into it.
// A contact within its region's limit (transient, ratio ≤ 1) is a permitted contact;
// a quasi-static one, or one beyond the limit, is a violation and fails the run.
//
// A contact is one episode of a (human, segment, robot link or object) pair from the
// twin's first step in contact to its last; over an episode the judge keeps the
// sample with the highest ratio (a contact once found clamping stays so).
//
// The judge shares nothing with the controller (its separation monitor, its limits):
// it reads the standard's values from the parameter registry (safety.pfl.*) and the
// robot's and human's models from core, and computes the rest itself.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heed/core/kinematics.hpp"
#include "heed/core/messages.hpp"
#include "heed/core/pfl_model.hpp"
#include "heed/core/robot_model.hpp"

namespace heed::config {
class Config;
}

namespace heed::eval {

struct JudgedContact {
  std::string human, segment, region, robot_link, object;  // object: "" for a link
  double began_s = 0;             // the episode's first step in contact
  double at_s = 0;                // the judged (worst) sample
  double robot_speed_mps = 0;     // the robot point's speed along the normal, toward the human (signed)
  double human_speed_mps = 0;     // the human point's speed along the normal, toward the robot (signed)
  double relative_speed_mps = 0;  // closing speed, max(0, robot + human)
  double robot_mass_kg = 0;       // effective, along the normal (infinity: the arm cannot move there)
  double human_mass_kg = 0;       // the region's m_H
  double reduced_mass_kg = 0;     // μ
  double energy_j = 0;            // ½ μ v_rel²
  double permissible_energy_j = 0;  // F_transient²/(2k); 0 where no transient contact is permitted
  double ratio = 0;               // energy / permissible; infinity where no transient contact is permitted
  bool quasi_static = false;      // clamping: trapped against `trapped_by` while the robot moves into it
  std::string trapped_by;         // the fixture or robot link behind the body part
  bool permitted() const { return !quasi_static && ratio <= 1.0; }
};

// One contact sample, as the judge sees it (the worked examples build these).
struct ContactSample {
  model::pfl::BodyRegion region = model::pfl::BodyRegion::HandsFingers;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // unit, robot into human
  Eigen::Vector3d robot_velocity = Eigen::Vector3d::Zero();  // of the robot point
  Eigen::Vector3d human_velocity = Eigen::Vector3d::Zero();  // of the human point
  double robot_mass_kg = 0;  // effective along the normal
  bool trapped = false;      // a counter surface behind the body part
};
// Below this speed along the normal (m/s) the robot is not moving into a trapped body
// part: the joint motors' hold of a still arm, not a clamping motion.
inline constexpr double kClosingSpeedMps = 1e-3;
// The standard's verdict on one sample (region, speeds, masses, energy, ratio, kind).
[[nodiscard]] JudgedContact judge_sample(const model::pfl::PflModel& model, const ContactSample& sample);

// A point inside an oriented box, or the segment [from, to] crossing it (the box:
// centre pose and full extents, as FixtureTruth). For the trapping test.
[[nodiscard]] bool segment_meets_box(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const msg::Pose& box_pose,
                                     const msg::Vec3& box_size);

class PflJudge {
 public:
  // Reads safety.pfl.* from `config`; the kinematics must outlive the judge.
  PflJudge(const config::Config& config, const model::RobotModel& robot, const model::ArmKinematics& kinematics);

  // Judges the contacts of one WorldTruth with the arm at `joints` (the same step).
  // Called with every WorldTruth (the gripper's opening rate comes from consecutive
  // calls).
  void observe(const msg::WorldTruth& truth, const msg::JointState& joints);

  const std::vector<JudgedContact>& contacts() const { return contacts_; }
  std::int64_t violations() const;
  // The highest ratio over every contact (0 with none; may be infinite).
  double max_ratio() const;
  // "contact 2 (bob right_hand, hands_fingers): ratio 1.7 ..." for a run's failure.
  std::string first_violation() const;

 private:
  model::pfl::PflModel model_;
  const model::RobotModel& robot_;
  const model::ArmKinematics& kinematics_;
  model::pfl::RobotInertia inertia_;
  double clamp_gap_m_ = 0;
  double opening_m_ = 0, opening_rate_mps_ = 0;  // the gripper's, at the last call
  std::int64_t opening_stamp_ns_ = -1;
  std::vector<JudgedContact> contacts_;
  std::vector<std::int64_t> began_ns_;  // per contact, for finding its episode
};

}  // namespace heed::eval

// The ISO/TS 15066 PFL model (pfl_model.hpp).
#include "heed/core/pfl_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "heed/core/config.hpp"

namespace heed::model::pfl {
namespace {

constexpr std::array<std::string_view, kBodyRegionCount> kRegionNames{
    "skull_forehead", "face",   "neck",           "back_shoulders",    "chest",         "abdomen",
    "pelvis",         "upper_arms_elbows", "lower_arms_wrists", "hands_fingers", "thighs_knees", "lower_legs"};

// True when an arm joint lies on the path from the root to `link`.
bool moved_by_arm(const RobotModel& robot, int link) {
  const auto& arm = robot.arm_joints();
  for (int l = link; l >= 0;) {
    const int j = robot.link(l).parent_joint;
    if (j < 0) return false;
    if (std::find(arm.begin(), arm.end(), j) != arm.end()) return true;
    l = robot.joint(j).parent_link;
  }
  return false;
}

}  // namespace

std::string_view name(BodyRegion region) {
  const int i = static_cast<int>(region);
  return i >= 0 && i < kBodyRegionCount ? kRegionNames[static_cast<std::size_t>(i)] : std::string_view("?");
}

std::optional<BodyRegion> region_from_name(std::string_view name) {
  for (int i = 0; i < kBodyRegionCount; ++i)
    if (kRegionNames[static_cast<std::size_t>(i)] == name) return static_cast<BodyRegion>(i);
  return std::nullopt;
}

BodyRegion region_of(HumanSegment segment, bool front) {
  switch (segment) {
    case HumanSegment::Head: return front ? BodyRegion::Face : BodyRegion::SkullForehead;
    case HumanSegment::Neck: return BodyRegion::Neck;
    case HumanSegment::Thorax: return front ? BodyRegion::Chest : BodyRegion::BackShoulders;
    case HumanSegment::Shoulders: return BodyRegion::BackShoulders;
    case HumanSegment::Abdomen: return front ? BodyRegion::Abdomen : BodyRegion::BackShoulders;
    case HumanSegment::Pelvis: return BodyRegion::Pelvis;
    case HumanSegment::LeftUpperArm:
    case HumanSegment::RightUpperArm: return BodyRegion::UpperArmsElbows;
    case HumanSegment::LeftForearm:
    case HumanSegment::RightForearm: return BodyRegion::LowerArmsWrists;
    case HumanSegment::LeftHand:
    case HumanSegment::RightHand: return BodyRegion::HandsFingers;
    case HumanSegment::LeftThigh:
    case HumanSegment::RightThigh: return BodyRegion::ThighsKnees;
    case HumanSegment::LeftShank:
    case HumanSegment::RightShank:
    case HumanSegment::LeftFoot:
    case HumanSegment::RightFoot:
    case HumanSegment::Count: return BodyRegion::LowerLegs;
  }
  return BodyRegion::LowerLegs;
}

std::optional<BodyRegion> region_of(std::string_view segment, bool front) {
  for (int i = 0; i < kHumanSegmentCount; ++i)
    if (name(static_cast<HumanSegment>(i)) == segment) return region_of(static_cast<HumanSegment>(i), front);
  return std::nullopt;
}

double RegionLimits::transient_energy_j() const { return permissible_energy(force_transient_n, stiffness_n_per_m); }

PflModel PflModel::from_config(const config::Config& c) {
  PflModel m;
  for (int i = 0; i < kBodyRegionCount; ++i) {
    const std::string key = "safety.pfl." + std::string(kRegionNames[static_cast<std::size_t>(i)]) + ".";
    RegionLimits& r = m.regions[static_cast<std::size_t>(i)];
    r.stiffness_n_per_m = c.number(key + "stiffness_n_per_mm") * 1000.0;
    r.mass_kg = c.number(key + "mass_kg");
    r.force_quasi_static_n = c.number(key + "force_quasi_static_n");
    r.force_transient_n = c.number(key + "force_transient_n");
  }
  return m;
}

double PflModel::permissible_speed(BodyRegion region, double robot_kg) const {
  const RegionLimits& r = limits(region);
  return pfl::permissible_speed(r.force_transient_n, r.stiffness_n_per_m, r.mass_kg, robot_kg);
}

double reduced_mass(double human_kg, double robot_kg) {
  if (!(robot_kg > 0) || std::isinf(robot_kg)) return human_kg;
  return 1.0 / (1.0 / human_kg + 1.0 / robot_kg);
}

double transfer_energy(double reduced_mass_kg, double relative_speed_mps) {
  return 0.5 * reduced_mass_kg * relative_speed_mps * relative_speed_mps;
}

double permissible_energy(double force_n, double stiffness_n_per_m) {
  if (!(stiffness_n_per_m > 0)) return 0.0;
  return force_n * force_n / (2.0 * stiffness_n_per_m);
}

double permissible_speed(double force_n, double stiffness_n_per_m, double human_kg, double robot_kg) {
  const double mu = reduced_mass(human_kg, robot_kg);
  if (!(mu > 0) || !(stiffness_n_per_m > 0)) return 0.0;
  return force_n / std::sqrt(mu * stiffness_n_per_m);
}

double iso_robot_mass(const RobotModel& robot, double payload_kg) {
  double moving = 0;
  for (int l = 0; l < static_cast<int>(robot.links().size()); ++l)
    if (moved_by_arm(robot, l)) moving += robot.link(l).inertial.mass;
  return 0.5 * moving + payload_kg;
}

RobotInertia::RobotInertia(const RobotModel& robot, const ArmKinematics& kinematics)
    : kinematics_(kinematics), tip_link_(robot.tip_link()) {
  for (int l = 0; l < static_cast<int>(robot.links().size()); ++l) {
    const Inertial& in = robot.link(l).inertial;
    if (in.mass > 0 && moved_by_arm(robot, l)) links_.push_back({l, in.mass, in.com, in.inertia});
  }
}

MassMatrix RobotInertia::mass_matrix(const JointVector& q, const Payload& payload) const {
  ArmFrames frames;
  kinematics_.frames(q, frames);
  MassMatrix m = MassMatrix::Zero();
  for (const MassLink& l : links_) {
    const ArmJacobian j = kinematics_.jacobian(frames, l.link, l.com);
    const Eigen::Matrix3d r = kinematics_.link_pose(frames, l.link).rotation();
    const Eigen::Matrix<double, 3, kArmDof> jv = j.topRows<3>(), jw = j.bottomRows<3>();
    m.noalias() += l.mass * jv.transpose() * jv;
    m.noalias() += jw.transpose() * (r * l.inertia * r.transpose()) * jw;
  }
  if (payload.mass_kg > 0) {
    const Eigen::Matrix<double, 3, kArmDof> jv = kinematics_.jacobian(frames, tip_link_, payload.centre_in_tcp).topRows<3>();
    m.noalias() += payload.mass_kg * jv.transpose() * jv;
  }
  return m;
}

double RobotInertia::effective_mass(const JointVector& q, int link, const Eigen::Vector3d& point,
                                    const Eigen::Vector3d& direction, const Payload& payload) const {
  const double n = direction.norm();
  if (!(n > 0)) return kUnboundedMass;
  const Eigen::Vector3d u = direction / n;
  const Eigen::Vector3d local = kinematics_.link_pose(q, link).inverse() * point;
  const Eigen::Matrix<double, 3, kArmDof> jv = kinematics_.jacobian(q, link, local).topRows<3>();
  const Eigen::Matrix<double, 1, kArmDof> row = u.transpose() * jv;
  const MassMatrix m = mass_matrix(q, payload);
  // uᵀ J M⁻¹ Jᵀ u by a Cholesky solve (M is symmetric positive definite).
  const Eigen::Matrix<double, kArmDof, 1> x = m.ldlt().solve(row.transpose());
  const double inverse = row.dot(x);
  // Below this the arm cannot move the point along u at all (a zero Jacobian row: the
  // base, or a direction across every joint's motion there).
  constexpr double kNoMotion = 1e-9;  // 1/kg
  return inverse > kNoMotion ? 1.0 / inverse : kUnboundedMass;
}

}  // namespace heed::model::pfl

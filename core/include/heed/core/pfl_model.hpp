// ISO/TS 15066 power and force limiting (PFL): the body model of its Annex A with
// heed's human and robot models, for whoever judges or limits a contact between them.
//
// The standard's model (ISO/TS 15066:2016, Annex A, A.3; docs/handover.md): a contact
// is a collision of two masses through the body region's spring. The robot's effective
// mass m_R and the region's effective mass m_H form the reduced mass
//
//   μ = (1/m_H + 1/m_R)⁻¹                                   (A.3)
//
// and the energy the contact transfers at relative speed v_rel along the contact
// normal, E = ½ μ v_rel², must stay within what the region's spring stores at its
// permissible force F: E_max = F²/(2k) (A.4, A.5). Hence the permissible relative speed
//
//   v_rel,max = F / √(μ k)                                   (A.6)
//
// A transient contact (the body part free to recoil) is allowed twice the quasi-
// static force (Table A.2's transient factor), except at the skull, forehead and face,
// where no transient contact is permitted (F_transient = 0 here: any speed exceeds
// it). A quasi-static contact (clamping: the part trapped against a fixture or another
// robot part while the robot keeps moving) has no permissible speed: its limit is a
// force, which a position-controlled arm that keeps moving exceeds at any speed, so
// clamping is to be prevented, not slowed.
//
// The values (k, m_H and the forces of each of the standard's twelve body regions) are
// registered parameters, `safety.pfl.<region>.*` in config/heed.json, with the
// standard's tables as their source (parameters.cpp). The capsules of heed's human
// model (human_model.hpp) map to those regions (region_of): the head to the face on
// its front half and to the skull behind, the thorax and abdomen to the chest and the
// abdomen in front and to the back behind, the feet to the lower legs (the standard
// has no foot region; the shank's values are the nearest).
//
// The robot's effective mass: ISO's simple estimate m_R = M/2 + m_L (A.3.2: M the
// moving parts' total mass, m_L the payload), and the better one from the URDF's
// inertias, the mass the arm presents at a point along a direction,
// m_u = (uᵀ J M(q)⁻¹ Jᵀ u)⁻¹ with M(q) the joint-space mass matrix and J the point's
// linear Jacobian (Khatib's operational-space inertia along u). A direction the arm
// cannot move the point along (near the base) has an unbounded effective mass; then
// μ = m_H, the human part's own mass.
//
// Construction allocates (RobotInertia copies the link list); the queries after it
// work on fixed-size types and are real-time safe.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"

namespace heed::config {
class Config;
}

namespace heed::model::pfl {

// The body regions of ISO/TS 15066 Table A.2.
enum class BodyRegion : int {
  SkullForehead, Face, Neck, BackShoulders, Chest, Abdomen, Pelvis,
  UpperArmsElbows, LowerArmsWrists, HandsFingers, ThighsKnees, LowerLegs,
  Count
};
inline constexpr int kBodyRegionCount = static_cast<int>(BodyRegion::Count);
// "skull_forehead", "face", "neck", "back_shoulders", "chest", "abdomen", "pelvis",
// "upper_arms_elbows", "lower_arms_wrists", "hands_fingers", "thighs_knees",
// "lower_legs": the parameter keys' middle part.
std::string_view name(BodyRegion region);
std::optional<BodyRegion> region_from_name(std::string_view name);

// The region a capsule of the human model stands for; `front`: the contact is on the
// body's front half (the head's face, the thorax's chest, the abdomen), else its back.
BodyRegion region_of(HumanSegment segment, bool front);
// The same from the capsule's name (human_model.hpp's name(HumanSegment)).
std::optional<BodyRegion> region_of(std::string_view segment, bool front);

// One region's figures, SI units.
struct RegionLimits {
  double stiffness_n_per_m = 0;    // k (the tables give N/mm)
  double mass_kg = 0;              // m_H, the region's effective mass
  double force_quasi_static_n = 0; // permissible quasi-static (clamping) force
  double force_transient_n = 0;    // permissible transient force; 0: no transient contact permitted
  // F²/(2k) at the transient force (J); 0 where no transient contact is permitted.
  double transient_energy_j() const;
};

struct PflModel {
  std::array<RegionLimits, kBodyRegionCount> regions{};
  const RegionLimits& limits(BodyRegion r) const { return regions[static_cast<std::size_t>(r)]; }
  // safety.pfl.<region>.{stiffness_n_per_mm, mass_kg, force_quasi_static_n, force_transient_n}.
  static PflModel from_config(const config::Config& config);

  // v_rel,max of a transient contact with `region` by a robot of effective mass
  // `robot_kg` (infinity allowed), m/s; 0 where no transient contact is permitted.
  double permissible_speed(BodyRegion region, double robot_kg) const;
};

// The standard's formulas (A.3–A.6). A robot mass of infinity (or ≤ 0: "immovable")
// makes μ the human mass.
double reduced_mass(double human_kg, double robot_kg);
double transfer_energy(double reduced_mass_kg, double relative_speed_mps);        // ½ μ v²
double permissible_energy(double force_n, double stiffness_n_per_m);              // F²/(2k)
double permissible_speed(double force_n, double stiffness_n_per_m, double human_kg, double robot_kg);  // F/√(μk)

inline constexpr double kUnboundedMass = std::numeric_limits<double>::infinity();

// ISO/TS 15066 A.3.2's estimate: half the moving links' mass (every link the arm's
// joints move, fingers included) plus the payload.
double iso_robot_mass(const RobotModel& robot, double payload_kg);

using MassMatrix = Eigen::Matrix<double, kArmDof, kArmDof>;

// A payload rigidly held at the tip (tcp) link: its mass and centre in the tcp frame
// (a point mass: its own rotational inertia is left out).
struct Payload {
  double mass_kg = 0;
  Eigen::Vector3d centre_in_tcp = Eigen::Vector3d::Zero();
};

class RobotInertia {
 public:
  RobotInertia(const RobotModel& robot, const ArmKinematics& kinematics);

  // --- real-time safe ---------------------------------------------------------
  // M(q) = Σ_links m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω (each link's centre of mass and
  // inertia from the URDF; the fingers at gripper position 0), plus the payload.
  MassMatrix mass_matrix(const JointVector& q, const Payload& payload = {}) const;
  // The effective mass at `point` (world) on `link` (URDF index) along `direction`
  // (world, any length > 0): (uᵀ J M⁻¹ Jᵀ u)⁻¹, kUnboundedMass when the arm cannot
  // move the point along u (the root link, or u across every joint's motion there).
  double effective_mass(const JointVector& q, int link, const Eigen::Vector3d& point, const Eigen::Vector3d& direction,
                        const Payload& payload = {}) const;

 private:
  struct MassLink {
    int link;
    double mass;
    Eigen::Vector3d com;      // link frame
    Eigen::Matrix3d inertia;  // about com, link axes
  };
  const ArmKinematics& kinematics_;
  std::vector<MassLink> links_;
  int tip_link_ = -1;
};

}  // namespace heed::model::pfl

// The ISO/TS 15066 PFL model against worked examples computed by hand from the
// standard's formulas (Annex A, A.3): μ = (1/m_H + 1/m_R)⁻¹, E_max = F²/(2k),
// v_max = F/√(μk); the registered body-region values (Tables A.2, A.3); heed's capsules
// mapped to the regions; ISO's M/2 + m_L for the LWR; and the URDF mass matrix's
// effective mass (positive definite, unbounded where the arm cannot move a point, and
// a payload at the point adds exactly its mass along the operational-space inertia's
// principal directions).
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "heed/core/config.hpp"
#include "heed/core/pfl_model.hpp"

namespace heed::model::pfl {
namespace {

TEST(PflModel, HandAtItsTransientForceAllowsAbout1_4MetresPerSecond) {
  // Hand: F_t = 2 x 140 = 280 N, k = 75 N/mm = 75000 N/m, m_H = 0.6 kg.
  // m_R = 5 kg:  μ = 1/(1/0.6 + 1/5)  = 0.535714 kg; √(μk) = √40178.6 = 200.446; v = 1.39688 m/s.
  // m_R = 20 kg: μ = 1/(1/0.6 + 1/20) = 0.582524 kg; √(μk) = √43689.3 = 209.019; v = 1.33958 m/s.
  EXPECT_NEAR(reduced_mass(0.6, 5.0), 0.535714, 1e-6);
  EXPECT_NEAR(permissible_speed(280, 75000, 0.6, 5.0), 1.39688, 1e-5);
  EXPECT_NEAR(permissible_speed(280, 75000, 0.6, 20.0), 1.33958, 1e-5);
  // E_max = 280² / (2 · 75000) = 0.522667 J, and ½ μ v_max² gives it back.
  EXPECT_NEAR(permissible_energy(280, 75000), 0.522667, 1e-6);
  EXPECT_NEAR(transfer_energy(reduced_mass(0.6, 5.0), 1.39688), 0.522667, 1e-5);
}

TEST(PflModel, RegisteredRegionsCarryTheStandardsValues) {
  const auto model = PflModel::from_config(config::Config::load_default());
  const RegionLimits& hand = model.limits(BodyRegion::HandsFingers);
  EXPECT_DOUBLE_EQ(hand.stiffness_n_per_m, 75000);
  EXPECT_DOUBLE_EQ(hand.mass_kg, 0.6);
  EXPECT_DOUBLE_EQ(hand.force_quasi_static_n, 140);
  EXPECT_DOUBLE_EQ(hand.force_transient_n, 280);
  EXPECT_NEAR(model.permissible_speed(BodyRegion::HandsFingers, 5.0), 1.39688, 1e-5);
  // Chest: F_t 280 N, k 25 N/mm, m_H 40 kg; m_R 10 kg: μ = 8 kg, √(8 · 25000) = 447.214,
  // v = 0.626099 m/s.
  EXPECT_NEAR(model.permissible_speed(BodyRegion::Chest, 10.0), 0.626099, 1e-6);
  // Against an immovable robot μ = m_H: lower arm F_t 320 N, k 40 N/mm, m_H 2 kg:
  // √(2 · 40000) = 282.843, v = 1.131371 m/s.
  EXPECT_NEAR(model.permissible_speed(BodyRegion::LowerArmsWrists, kUnboundedMass), 1.131371, 1e-6);
  // No transient contact with the skull or the face.
  EXPECT_EQ(model.permissible_speed(BodyRegion::SkullForehead, 5.0), 0.0);
  EXPECT_EQ(model.permissible_speed(BodyRegion::Face, 5.0), 0.0);
  EXPECT_EQ(model.limits(BodyRegion::Face).transient_energy_j(), 0.0);
  // Every other region: transient twice quasi-static (Table A.2).
  for (int i = 0; i < kBodyRegionCount; ++i) {
    const auto r = static_cast<BodyRegion>(i);
    if (r == BodyRegion::SkullForehead || r == BodyRegion::Face) continue;
    EXPECT_DOUBLE_EQ(model.limits(r).force_transient_n, 2 * model.limits(r).force_quasi_static_n) << name(r);
  }
}

TEST(PflModel, CapsulesMapToTheStandardsRegions) {
  EXPECT_EQ(region_of(HumanSegment::Head, true), BodyRegion::Face);
  EXPECT_EQ(region_of(HumanSegment::Head, false), BodyRegion::SkullForehead);
  EXPECT_EQ(region_of(HumanSegment::Thorax, true), BodyRegion::Chest);
  EXPECT_EQ(region_of(HumanSegment::Thorax, false), BodyRegion::BackShoulders);
  EXPECT_EQ(region_of(HumanSegment::Abdomen, true), BodyRegion::Abdomen);
  EXPECT_EQ(region_of(HumanSegment::LeftHand, true), BodyRegion::HandsFingers);
  EXPECT_EQ(region_of(HumanSegment::RightForearm, false), BodyRegion::LowerArmsWrists);
  EXPECT_EQ(region_of(HumanSegment::LeftUpperArm, true), BodyRegion::UpperArmsElbows);
  EXPECT_EQ(region_of(HumanSegment::RightFoot, true), BodyRegion::LowerLegs);
  EXPECT_EQ(region_of("right_hand", true), BodyRegion::HandsFingers);
  EXPECT_FALSE(region_of("tail", true).has_value());
  for (int i = 0; i < kBodyRegionCount; ++i)
    EXPECT_EQ(region_from_name(name(static_cast<BodyRegion>(i))), static_cast<BodyRegion>(i));
}

class RobotInertiaTest : public ::testing::Test {
 protected:
  RobotModel robot = RobotModel::load_default();
  ArmKinematics kinematics{robot};
  RobotInertia inertia{robot, kinematics};
  JointVector q = kinematics.rest_posture();
};

TEST_F(RobotInertiaTest, IsoEstimateIsHalfTheMovingLinksPlusThePayload) {
  // lwr4.urdf: links 1..7 of 2.7, 2.7, 2.5, 2.5, 1.7, 1.6, 0.3 kg, the palm 0.5 kg and
  // two fingers of 0.1 kg move with the arm (14.7 kg); the base (4 kg) does not.
  EXPECT_NEAR(iso_robot_mass(robot, 0.0), 7.35, 1e-9);
  EXPECT_NEAR(iso_robot_mass(robot, 0.5), 7.85, 1e-9);
}

TEST_F(RobotInertiaTest, MassMatrixIsSymmetricPositiveDefinite) {
  const MassMatrix m = inertia.mass_matrix(q);
  EXPECT_LT((m - m.transpose()).norm(), 1e-12);
  const Eigen::SelfAdjointEigenSolver<MassMatrix> eig(m);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << m;
}

TEST_F(RobotInertiaTest, EffectiveMassAtTheTcp) {
  const int tcp = robot.tip_link();
  const Eigen::Vector3d p = kinematics.tcp_pose(q).translation();
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d u = Eigen::Vector3d::Unit(axis);
    const double m = inertia.effective_mass(q, tcp, p, u);
    std::printf("effective mass at the tcp along (%g, %g, %g): %.3f kg (ISO M/2: %.2f kg)\n", u.x(), u.y(), u.z(), m,
                iso_robot_mass(robot, 0));
    EXPECT_GT(m, 0.0);
    EXPECT_LT(m, 14.7);  // never more than all the moving mass
    EXPECT_DOUBLE_EQ(m, inertia.effective_mass(q, tcp, p, -3.0 * u));  // sign and length do not matter
  }
}

TEST_F(RobotInertiaTest, APayloadAtThePointAddsItsMassAlongAPrincipalDirection) {
  // Λ = (J M⁻¹ Jᵀ)⁻¹; with a point mass m_L at the point, M + m_L JᵀJ gives Λ + m_L I
  // (Woodbury), so along an eigenvector of Λ the effective mass grows by exactly m_L.
  const int tcp = robot.tip_link();
  const Eigen::Vector3d p = kinematics.tcp_pose(q).translation();
  const Eigen::Matrix<double, 3, kArmDof> j = kinematics.tcp_jacobian(q).topRows<3>();
  const MassMatrix m = inertia.mass_matrix(q);
  const Eigen::Matrix3d lambda = (j * m.inverse() * j.transpose()).inverse();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(lambda);
  Payload payload;
  payload.mass_kg = 0.8;  // at the tcp
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = eig.eigenvectors().col(k);
    const double bare = inertia.effective_mass(q, tcp, p, u);
    EXPECT_NEAR(bare, eig.eigenvalues()[k], 1e-9 * eig.eigenvalues()[k]);
    EXPECT_NEAR(inertia.effective_mass(q, tcp, p, u, payload), bare + 0.8, 1e-9 * bare);
  }
}

TEST_F(RobotInertiaTest, APointTheArmCannotMoveAlongTheDirectionHasUnboundedMass) {
  // Link 1 turns about the vertical axis only: a point on it cannot move vertically,
  // nor can any point of the fixed base.
  const int link1 = robot.joint(robot.arm_joints()[0]).child_link;
  const Eigen::Vector3d p = kinematics.link_pose(q, link1) * Eigen::Vector3d(0.1, 0, 0);
  EXPECT_TRUE(std::isinf(inertia.effective_mass(q, link1, p, Eigen::Vector3d::UnitZ())));
  EXPECT_TRUE(std::isinf(inertia.effective_mass(q, robot.root_link(), Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d::UnitX())));
  // ... and then μ is the human part's own mass.
  EXPECT_DOUBLE_EQ(reduced_mass(0.6, kUnboundedMass), 0.6);
}

}  // namespace
}  // namespace heed::model::pfl

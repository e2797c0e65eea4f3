// Arm kinematics: FK against hand-computed poses, the Jacobian against finite
// differences, IK round trips and joint limits. Randomised tests print their seed;
// set HEED_TEST_SEED to replay one and HEED_TEST_COUNT to run more cases.
#include "heed/core/kinematics.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>

#include <gtest/gtest.h>
#include "../lib/test_seed.hpp"

namespace {

using heed::model::ArmKinematics;
using heed::model::JointVector;
using heed::model::RobotModel;

constexpr double kDeg = M_PI / 180.0;
// 0.31 shoulder + 0.40 upper arm + 0.39 forearm + 0.078 flange + 0.100 tcp.
constexpr double kStretched = 0.31 + 0.40 + 0.39 + 0.078 + 0.100;
constexpr double kShoulder = 0.31;

int test_count(int fallback) { return heed::test::count(fallback); }

class Kinematics : public ::testing::Test {
 protected:
  Kinematics()
      : model_(RobotModel::load_default()),
        kin_(model_),
        seed_(static_cast<std::uint32_t>(heed::test::seed(20140601, "Kinematics"))),
        rng_(seed_) {
    RecordProperty("seed", std::to_string(seed_));
  }
  JointVector random_q(double fraction = 1.0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    JointVector q;
    for (int i = 0; i < heed::model::kArmDof; ++i) {
      const double mid = 0.5 * (kin_.lower_limits()[i] + kin_.upper_limits()[i]);
      const double half = 0.5 * (kin_.upper_limits()[i] - kin_.lower_limits()[i]) * fraction;
      q[i] = mid - half + 2.0 * half * u(rng_);
    }
    return q;
  }
  Eigen::Vector3d tcp(const JointVector& q) const { return kin_.tcp_pose(q).translation(); }
  int link(const char* name) const { return model_.link_index(name); }

  RobotModel model_;
  ArmKinematics kin_;
  std::uint32_t seed_;
  std::mt19937 rng_;
};

JointVector joints(std::initializer_list<double> degrees) {
  JointVector q = JointVector::Zero();
  int i = 0;
  for (double d : degrees) q[i++] = d * kDeg;
  return q;
}

TEST_F(Kinematics, ZeroPostureIsStraightUp) {
  const Eigen::Isometry3d t = kin_.tcp_pose(JointVector::Zero());
  EXPECT_NEAR((t.translation() - Eigen::Vector3d(0, 0, kStretched)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(t.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR(kin_.link_pose(JointVector::Zero(), link("lwr_link_4")).translation().z(), 0.71, 1e-12);
  EXPECT_NEAR(kin_.link_pose(JointVector::Zero(), link("lwr_flange")).translation().z(), 1.178, 1e-12);
  EXPECT_NEAR(kin_.link_pose(JointVector::Zero(), link("base_link")).translation().norm(), 0.0, 1e-12);
}

TEST_F(Kinematics, ShoulderAtNinetyDegreesPointsTheArmAlongX) {
  const JointVector q = joints({0, 90});
  EXPECT_NEAR((tcp(q) - Eigen::Vector3d(kStretched - kShoulder, 0, kShoulder)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((kin_.link_pose(q, link("lwr_link_4")).translation() - Eigen::Vector3d(0.40, 0, kShoulder)).norm(), 0.0, 1e-12);
  // The tool's z axis now points along world x.
  EXPECT_NEAR((kin_.tcp_pose(q).linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
}

TEST_F(Kinematics, BaseRotationTurnsTheReachingArmTowardY) {
  const JointVector q = joints({90, 90});
  EXPECT_NEAR((tcp(q) - Eigen::Vector3d(0, kStretched - kShoulder, kShoulder)).norm(), 0.0, 1e-12);
}

TEST_F(Kinematics, ElbowAtNinetyDegreesPointsTheForearmAlongX) {
  const JointVector q = joints({0, 0, 0, 90});
  EXPECT_NEAR((tcp(q) - Eigen::Vector3d(0.39 + 0.078 + 0.1, 0, 0.71)).norm(), 0.0, 1e-12);
  const JointVector q2 = joints({0, 0, 0, -90});
  EXPECT_NEAR((tcp(q2) - Eigen::Vector3d(-(0.39 + 0.078 + 0.1), 0, 0.71)).norm(), 0.0, 1e-12);
}

TEST_F(Kinematics, RestPostureHoldsTheToolDownInFront) {
  const Eigen::Isometry3d t = kin_.tcp_pose(model_.rest_posture());
  const double x = 0.40 * std::sin(30 * kDeg) + 0.39 * std::sin(120 * kDeg);
  const double z = kShoulder + 0.40 * std::cos(30 * kDeg) + 0.39 * std::cos(120 * kDeg) - 0.178;
  EXPECT_NEAR((t.translation() - Eigen::Vector3d(x, 0, z)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((t.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
}

TEST_F(Kinematics, OddJointsTwistWithoutMovingTheAxisPoints) {
  // A3, A5, A7 at the zero posture spin about the vertical: the tcp position stays.
  const JointVector q = joints({0, 0, 50, 0, -70, 0, 120});
  EXPECT_NEAR((tcp(q) - Eigen::Vector3d(0, 0, kStretched)).norm(), 0.0, 1e-12);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(100 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(kin_.tcp_pose(q).linear().isApprox(expected, 1e-12));
}

TEST_F(Kinematics, FingersOpenAlongThePalmY) {
  heed::model::GripperVector g(0.03, 0.02);
  const Eigen::Vector3d left = kin_.link_pose(JointVector::Zero(), link("gripper_left_finger"), g).translation();
  const Eigen::Vector3d right = kin_.link_pose(JointVector::Zero(), link("gripper_right_finger"), g).translation();
  EXPECT_NEAR((left - Eigen::Vector3d(0, 0.03, 1.228)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((right - Eigen::Vector3d(0, -0.02, 1.228)).norm(), 0.0, 1e-12);
}

TEST_F(Kinematics, FramesAgreeWithLinkPose) {
  const JointVector q = random_q();
  heed::model::ArmFrames f;
  kin_.frames(q, f);
  for (int l = 0; l < kin_.link_count(); ++l)
    EXPECT_TRUE(kin_.link_pose(f, l).isApprox(kin_.link_pose(q, l), 1e-12)) << model_.link(l).name;
}

TEST_F(Kinematics, JacobianMatchesFiniteDifferences) {
  const double h = 1e-6;
  const int count = test_count(200);
  const int links[] = {kin_.tip_link(), link("lwr_link_4"), link("lwr_link_6"), link("gripper_left_finger")};
  const Eigen::Vector3d point(0.02, -0.03, 0.05);
  for (int n = 0; n < count; ++n) {
    const JointVector q = random_q();
    for (int l : links) {
      const auto jac = kin_.jacobian(q, l, point);
      for (int i = 0; i < heed::model::kArmDof; ++i) {
        JointVector qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const Eigen::Isometry3d tp = kin_.link_pose(qp, l), tm = kin_.link_pose(qm, l);
        const Eigen::Vector3d v = (tp * point - tm * point) / (2 * h);
        const Eigen::AngleAxisd aa(tp.linear() * tm.linear().transpose());
        const Eigen::Vector3d w = aa.angle() * aa.axis() / (2 * h);
        ASSERT_NEAR((jac.col(i).head<3>() - v).norm(), 0.0, 1e-7)
            << "case " << n << " link " << model_.link(l).name << " joint " << i << " seed " << seed_;
        ASSERT_NEAR((jac.col(i).tail<3>() - w).norm(), 0.0, 1e-7)
            << "case " << n << " link " << model_.link(l).name << " joint " << i << " seed " << seed_;
      }
    }
  }
}

TEST_F(Kinematics, JacobianOfAnEarlyLinkIgnoresLaterJoints) {
  const auto jac = kin_.jacobian(random_q(), link("lwr_link_3"));
  EXPECT_GT(jac.col(1).norm(), 0.0);
  EXPECT_EQ(jac.rightCols<4>().norm(), 0.0);
}

TEST_F(Kinematics, PositionIkRoundTripsRandomReachableTargets) {
  const int count = test_count(500);
  int converged = 0;
  double worst = 0.0;
  int total_iterations = 0;
  for (int n = 0; n < count; ++n) {
    const JointVector q = random_q();
    const Eigen::Vector3d target = tcp(q);
    const auto ik = kin_.solve_position(target, model_.rest_posture());
    EXPECT_TRUE(kin_.within_limits(ik.q)) << "case " << n << " seed " << seed_;
    const double error = (tcp(ik.q) - target).norm();
    EXPECT_NEAR(error, ik.position_error, 1e-12);
    if (ik.converged) {
      ++converged;
      EXPECT_LT(error, 1e-3) << "case " << n << " seed " << seed_;
      total_iterations += ik.iterations;
    }
    worst = std::max(worst, error);
  }
  std::cout << converged << "/" << count << " converged, worst error " << worst << " m, mean iterations "
            << (converged ? total_iterations / converged : 0) << "\n";
  EXPECT_GE(converged, count * 99 / 100) << "seed " << seed_;
}

TEST_F(Kinematics, PoseIkRoundTripsRandomReachableTargets) {
  const int count = test_count(300);
  int converged = 0;
  int total_iterations = 0;
  for (int n = 0; n < count; ++n) {
    const JointVector q = random_q(0.9);
    const Eigen::Isometry3d target = kin_.tcp_pose(q);
    auto ik = kin_.solve_pose(target, model_.rest_posture());
    EXPECT_TRUE(kin_.within_limits(ik.q)) << "case " << n << " seed " << seed_;
    if (ik.converged) {
      ++converged;
      total_iterations += ik.iterations;
      const Eigen::Isometry3d reached = kin_.tcp_pose(ik.q);
      EXPECT_LT((reached.translation() - target.translation()).norm(), 1e-3) << "case " << n << " seed " << seed_;
      EXPECT_LT(Eigen::AngleAxisd(reached.linear() * target.linear().transpose()).angle(), 2e-3)
          << "case " << n << " seed " << seed_;
    }
  }
  std::cout << converged << "/" << count << " converged, mean iterations " << (converged ? total_iterations / converged : 0)
            << "\n";
  EXPECT_GE(converged, count * 99 / 100) << "seed " << seed_;
}

TEST_F(Kinematics, PoseIkFromANearbySeedAlwaysConverges) {
  const int count = test_count(300);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int n = 0; n < count; ++n) {
    const JointVector q = random_q(0.9);
    JointVector seed = q;
    for (int i = 0; i < heed::model::kArmDof; ++i) seed[i] += noise(rng_);
    const auto ik = kin_.solve_pose(kin_.tcp_pose(q), seed);
    EXPECT_TRUE(ik.converged) << "case " << n << " seed " << seed_ << " error " << ik.position_error << " m "
                              << ik.orientation_error << " rad";
  }
}

TEST_F(Kinematics, UnreachableTargetFailsAsAValueWithinLimits) {
  const auto ik = kin_.solve_position(Eigen::Vector3d(2.0, 0.0, 0.5), model_.rest_posture());
  EXPECT_FALSE(ik.converged);
  EXPECT_TRUE(kin_.within_limits(ik.q));
  // Best effort: the arm stretches toward the target, about 2.0 − reach away.
  EXPECT_GT(ik.position_error, 0.9);
  EXPECT_LT(ik.position_error, 1.2);
}

TEST_F(Kinematics, IkRespectsJointLimitsAndClampsTheSeed) {
  JointVector seed = model_.rest_posture();
  seed[0] = 10.0;  // far outside ±170°
  // A target behind the robot that the unconstrained A1 would reach by going past its limit.
  const auto ik = kin_.solve_position(Eigen::Vector3d(-0.5, -0.05, 0.4), seed);
  EXPECT_TRUE(kin_.within_limits(ik.q));
  EXPECT_TRUE(ik.converged) << ik.position_error;
}

TEST_F(Kinematics, NullSpaceKeepsARestTargetPosture) {
  // The target is the rest tcp: from rest, IK must not move at all.
  const JointVector rest = model_.rest_posture();
  const auto ik = kin_.solve_position(tcp(rest), rest);
  EXPECT_TRUE(ik.converged);
  EXPECT_EQ(ik.iterations, 0);
  EXPECT_NEAR((ik.q - rest).norm(), 0.0, 1e-12);
  // From a perturbed seed the null-space term pulls the redundant joints back toward rest.
  JointVector seed = rest;
  seed[2] += 0.4;
  heed::model::IkOptions with, without;
  without.nullspace_gain = 0.0;
  with.position_tolerance = without.position_tolerance = 1e-6;
  const Eigen::Vector3d target = tcp(rest) + Eigen::Vector3d(0.05, 0.05, 0.0);
  const auto a = kin_.solve_position(target, seed, with);
  const auto b = kin_.solve_position(target, seed, without);
  ASSERT_TRUE(a.converged);
  ASSERT_TRUE(b.converged);
  EXPECT_LT((a.q - rest).norm(), (b.q - rest).norm());
}

TEST_F(Kinematics, IkPlacesAPointOfAnyLink) {
  const JointVector q = random_q(0.8);
  heed::model::IkOptions o;
  o.link = link("lwr_link_4");  // the elbow
  o.point = Eigen::Vector3d(0, 0, 0.1);
  const Eigen::Vector3d target = kin_.link_pose(q, o.link) * o.point;
  const auto ik = kin_.solve_position(target, model_.rest_posture(), o);
  ASSERT_TRUE(ik.converged) << ik.position_error;
  EXPECT_LT((kin_.link_pose(ik.q, o.link) * o.point - target).norm(), 1e-3);
}

}  // namespace

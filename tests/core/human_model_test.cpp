// Human model: skeleton FK at rest and in moved postures, segment lengths, capsules,
// the arm Jacobian against finite differences, and hand GIK round trips.
// Randomised tests print their seed (HEED_TEST_SEED replays one).
#include "heed/core/human_model.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include "../lib/test_seed.hpp"

namespace {

using namespace heed::model;
using V = Eigen::Vector3d;
constexpr double kDeg = M_PI / 180.0;


class Human : public ::testing::Test {
 protected:
  Human() : seed_(static_cast<std::uint32_t>(heed::test::seed(1750, "Human"))), rng_(seed_) {
    RecordProperty("seed", std::to_string(seed_));
  }
  HumanArmVector random_arm(double fraction = 1.0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    HumanArmVector q;
    for (int i = 0; i < kHumanArmDof; ++i) {
      const double mid = 0.5 * (model_.arm_lower()[i] + model_.arm_upper()[i]);
      const double half = 0.5 * (model_.arm_upper()[i] - model_.arm_lower()[i]) * fraction;
      q[i] = mid - half + 2 * half * u(rng_);
    }
    return q;
  }
  HumanModel model_;
  std::uint32_t seed_;
  std::mt19937 rng_;
};

TEST_F(Human, UprightZeroPostureHasWintersLandmarkHeights) {
  HumanPosture p;
  p.pelvis = V(0, 0, model_.pelvis_height());
  const HumanFrames f = model_.compute(p);
  const double h = 1.75;
  EXPECT_NEAR(f[HumanJoint::LeftShoulder].z(), 0.818 * h, 1e-9);
  EXPECT_NEAR(f[HumanJoint::LeftElbow].z(), (0.818 - 0.186) * h, 1e-9);
  EXPECT_NEAR(f[HumanJoint::LeftWrist].z(), (0.818 - 0.186 - 0.146) * h, 1e-9);
  EXPECT_NEAR(f[HumanJoint::LeftFingertips].z(), (0.818 - 0.186 - 0.146 - 0.108) * h, 1e-9);
  EXPECT_NEAR(f[HumanJoint::LeftKnee].z(), 0.285 * h, 1e-9);
  EXPECT_NEAR(f[HumanJoint::LeftAnkle].z(), 0.039 * h, 1e-9);
  EXPECT_NEAR(f[HumanJoint::LeftToe].z(), 0.0, 1e-9);
  EXPECT_NEAR(f[HumanJoint::Eyes].z(), 0.936 * h, 0.01);
  EXPECT_NEAR((f.gaze - V::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_GT(f[HumanJoint::LeftShoulder].y(), 0.0);  // left is +y
  EXPECT_LT(f[HumanJoint::RightShoulder].y(), 0.0);
  // The head capsule reaches the top of the head, 1.75 m.
  const auto& head = f.capsule(HumanSegment::Head);
  EXPECT_NEAR(std::max(head.a.z(), head.b.z()) + head.radius, h, 0.01);
}

TEST_F(Human, RestPostureHangsTheArmsWithElbowsSlightlyBent) {
  const HumanFrames f = model_.compute(model_.rest_posture(V(2.0, 1.0, 0.0), 0.0));
  for (Side s : {Side::Left, Side::Right}) {
    const auto base = s == Side::Left ? HumanJoint::LeftShoulder : HumanJoint::RightShoulder;
    const V shoulder = f.joints[static_cast<std::size_t>(base)];
    const V elbow = f.joints[static_cast<std::size_t>(static_cast<int>(base) + 1)];
    const V wrist = f.joints[static_cast<std::size_t>(static_cast<int>(base) + 2)];
    const double elbow_angle = std::acos((elbow - shoulder).normalized().dot((wrist - elbow).normalized()));
    EXPECT_NEAR(elbow_angle, 15 * kDeg, 1e-9);
    EXPECT_LT(wrist.z(), elbow.z());
    EXPECT_GT(wrist.x(), elbow.x());  // the forearm points a little forward
    // Hands beside the thighs, not inside them.
    const V hand = f.hand(s);
    EXPECT_NEAR(hand.z(), 0.80, 0.05);
    const auto& thigh = f.capsule(s == Side::Left ? HumanSegment::LeftThigh : HumanSegment::RightThigh);
    EXPECT_GT(heed::geometry::signed_distance(thigh, hand), 0.0);
  }
  EXPECT_NEAR(f[HumanJoint::Pelvis].x(), 2.0, 1e-12);
  EXPECT_NEAR(f[HumanJoint::Pelvis].y(), 1.0, 1e-12);
  EXPECT_NEAR(f[HumanJoint::LeftToe].z(), 0.0, 1e-9);
}

TEST_F(Human, ArmLengthIsKeptInEveryPosture) {
  const auto& d = model_.dimensions();
  for (int n = 0; n < 100; ++n) {
    HumanPosture p = model_.rest_posture();
    p.arms[0] = random_arm();
    p.torso = V(0.3, -0.2, 0.4);
    const HumanFrames f = model_.compute(p);
    EXPECT_NEAR((f[HumanJoint::LeftElbow] - f[HumanJoint::LeftShoulder]).norm(), d.upper_arm, 1e-9);
    EXPECT_NEAR((f[HumanJoint::LeftWrist] - f[HumanJoint::LeftElbow]).norm(), d.forearm, 1e-9);
    EXPECT_NEAR((f[HumanJoint::LeftHand] - f[HumanJoint::LeftWrist]).norm(), d.grasp, 1e-9);
    EXPECT_LE((f.hand(Side::Left) - f[HumanJoint::LeftShoulder]).norm(), d.upper_arm + d.forearm + d.grasp + 1e-9);
  }
}

TEST_F(Human, ShoulderFlexionAndAbductionRaiseTheArmForwardAndSideways) {
  const auto& d = model_.dimensions();
  const double reach = d.upper_arm + d.forearm + d.grasp;
  HumanArmVector q = HumanArmVector::Zero();
  q[0] = 90 * kDeg;
  EXPECT_NEAR((model_.hand_from_shoulder(Side::Left, q) - V(reach, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((model_.hand_from_shoulder(Side::Right, q) - V(reach, 0, 0)).norm(), 0.0, 1e-12);
  q.setZero();
  q[1] = 90 * kDeg;
  EXPECT_NEAR((model_.hand_from_shoulder(Side::Left, q) - V(0, reach, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((model_.hand_from_shoulder(Side::Right, q) - V(0, -reach, 0)).norm(), 0.0, 1e-12);
  q.setZero();
  q[3] = 90 * kDeg;  // elbow: forearm forward
  EXPECT_NEAR((model_.hand_from_shoulder(Side::Left, q) - V(d.forearm + d.grasp, 0, -d.upper_arm)).norm(), 0.0, 1e-12);
  q[2] = 90 * kDeg - 1e-12;  // internal rotation turns that forearm toward the body
  EXPECT_LT(model_.hand_from_shoulder(Side::Left, q).y(), -0.3);
  EXPECT_GT(model_.hand_from_shoulder(Side::Right, q).y(), 0.3);
}

TEST_F(Human, HeadAnglesTurnTheGaze) {
  HumanPosture p = model_.rest_posture(V::Zero(), 90 * kDeg);
  EXPECT_NEAR((model_.compute(p).gaze - V::UnitY()).norm(), 0.0, 1e-12);
  p.head_yaw = 90 * kDeg;  // look left: from facing +y to facing −x
  EXPECT_NEAR((model_.compute(p).gaze - V(-1, 0, 0)).norm(), 0.0, 1e-12);
  p.head_yaw = 0;
  p.head_pitch = 30 * kDeg;  // look down
  EXPECT_NEAR(model_.compute(p).gaze.z(), -0.5, 1e-12);
}

TEST_F(Human, TorsoFlexionLeansTheChestForward) {
  HumanPosture p = model_.rest_posture();
  const V chest0 = model_.compute(p)[HumanJoint::Neck];
  p.torso[0] = 30 * kDeg;
  const V chest1 = model_.compute(p)[HumanJoint::Neck];
  EXPECT_GT(chest1.x(), chest0.x() + 0.1);
  EXPECT_LT(chest1.z(), chest0.z());
}

TEST_F(Human, JointAndSegmentNamesAreStableAndUnique) {
  EXPECT_EQ(name(HumanJoint::Pelvis), "pelvis");
  EXPECT_EQ(name(HumanJoint::LeftHand), "left_hand");
  EXPECT_EQ(name(HumanJoint::RightAnkle), "right_ankle");
  EXPECT_EQ(name(HumanSegment::LeftUpperArm), "left_upper_arm");
  std::set<std::string_view> names;
  for (int i = 0; i < kHumanJointCount; ++i) names.insert(name(static_cast<HumanJoint>(i)));
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kHumanJointCount));
  const auto msg = HumanModel::joints_message(model_.compute(model_.rest_posture()));
  ASSERT_EQ(msg.size(), static_cast<std::size_t>(kHumanJointCount));
  EXPECT_EQ(msg[0].name, "pelvis");
  EXPECT_NEAR(msg[0].position[2], model_.pelvis_height(), 1e-12);
}

TEST_F(Human, SegmentMassesAreWintersFractions) {
  EXPECT_NEAR(model_.upper_arm_mass(), 0.028 * 75, 1e-12);
  EXPECT_NEAR(model_.forearm_mass(), 0.016 * 75, 1e-12);
  V ua, fa;
  model_.arm_centres_of_mass(Side::Left, HumanArmVector::Zero(), ua, fa);
  EXPECT_NEAR(ua.z(), -0.436 * model_.dimensions().upper_arm, 1e-12);
  EXPECT_NEAR(fa.z(), -model_.dimensions().upper_arm - 0.430 * model_.dimensions().forearm, 1e-12);
}

TEST_F(Human, RestPostureIsWithinTheLimits) {
  EXPECT_TRUE(((model_.arm_rest() - model_.arm_lower()).array() >= 0).all());
  EXPECT_TRUE(((model_.arm_upper() - model_.arm_rest()).array() >= 0).all());
  EXPECT_EQ(HumanModel::arm_joint_name(3), "elbow_flexion");
}

TEST_F(Human, ArmJacobianMatchesFiniteDifferences) {
  const double h = 1e-6;
  for (int n = 0; n < 100; ++n) {
    for (Side s : {Side::Left, Side::Right}) {
      const HumanArmVector q = random_arm();
      const HumanArmJacobian j = model_.arm_jacobian(s, q);
      for (int i = 0; i < kHumanArmDof; ++i) {
        HumanArmVector qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const V fd = (model_.hand_from_shoulder(s, qp) - model_.hand_from_shoulder(s, qm)) / (2 * h);
        ASSERT_NEAR((j.col(i) - fd).norm(), 0.0, 1e-7) << "case " << n << " joint " << i << " seed " << seed_;
      }
    }
  }
}

TEST_F(Human, ArmOnlyGikRoundTripsRandomReachableTargets) {
  HumanReachOptions o;
  o.use_torso = false;
  int converged = 0;
  const int count = 300;
  for (int n = 0; n < count; ++n) {
    const Side s = n % 2 ? Side::Left : Side::Right;
    const HumanArmVector q = random_arm(0.9);
    const V target = model_.hand_from_shoulder(s, q);
    const auto r = model_.reach(s, target, o);
    EXPECT_TRUE(((r.arm - model_.arm_lower()).array() >= -1e-12).all());
    EXPECT_TRUE(((model_.arm_upper() - r.arm).array() >= -1e-12).all());
    EXPECT_EQ(r.torso.norm(), 0.0);
    if (r.converged) {
      ++converged;
      EXPECT_LT((model_.hand_from_shoulder(s, r.arm) - target).norm(), 1e-3) << "case " << n << " seed " << seed_;
    }
  }
  std::cout << converged << "/" << count << " converged\n";
  EXPECT_GE(converged, count * 98 / 100) << "seed " << seed_;
}

TEST_F(Human, TorsoGikReachesFartherAndKeepsTheTorsoNearRest) {
  HumanReachOptions o;
  // A point just within arm's reach in front of the shoulder: the torso barely moves.
  const HumanArmVector forward = (HumanArmVector() << 80 * kDeg, 10 * kDeg, 0, 20 * kDeg, 0, 0, 0).finished();
  const V near_target = model_.hand_from_pelvis(Side::Right, HumanTorsoVector::Zero(), forward);
  const auto a = model_.reach(Side::Right, near_target, o);
  ASSERT_TRUE(a.converged) << a.error;
  EXPECT_LT(a.torso.cwiseAbs().maxCoeff(), 10 * kDeg);
  EXPECT_LT((model_.hand_from_pelvis(Side::Right, a.torso, a.arm) - near_target).norm(), 1e-3);
  // A point 0.3 m beyond the straight arm: only leaning forward reaches it.
  const auto& d = model_.dimensions();
  const V shoulder(0, -d.shoulder_half_width, d.spine_offset + d.chest_offset + d.shoulder_above_chest);
  const V far_target = shoulder + V(d.upper_arm + d.forearm + d.grasp + 0.3, 0, -0.3);
  HumanReachOptions arm_only;
  arm_only.use_torso = false;
  EXPECT_FALSE(model_.reach(Side::Right, far_target - shoulder, arm_only).converged);
  const auto b = model_.reach(Side::Right, far_target, o);
  ASSERT_TRUE(b.converged) << b.error;
  EXPECT_GT(b.torso[0], 10 * kDeg);  // bent forward
  EXPECT_TRUE(((b.torso - model_.torso_lower()).array() >= 0).all());
  EXPECT_TRUE(((model_.torso_upper() - b.torso).array() >= 0).all());
}

TEST_F(Human, TorsoGikRoundTripsRandomReachableTargets) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int converged = 0;
  const int count = 300;
  for (int n = 0; n < count; ++n) {
    const Side s = n % 2 ? Side::Left : Side::Right;
    HumanTorsoVector torso;
    for (int i = 0; i < kHumanTorsoDof; ++i)
      torso[i] = model_.torso_lower()[i] + (0.25 + 0.5 * u(rng_)) * (model_.torso_upper()[i] - model_.torso_lower()[i]);
    const V target = model_.hand_from_pelvis(s, torso, random_arm(0.9));
    const auto r = model_.reach(s, target);
    if (r.converged) {
      ++converged;
      EXPECT_LT((model_.hand_from_pelvis(s, r.torso, r.arm) - target).norm(), 1e-3) << "case " << n << " seed " << seed_;
    }
  }
  std::cout << converged << "/" << count << " converged\n";
  EXPECT_GE(converged, count * 98 / 100) << "seed " << seed_;
}

TEST_F(Human, UnreachableHandTargetFailsAsAValue) {
  const auto r = model_.reach(Side::Left, V(3.0, 0, 1.0));
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.error, 1.0);
}


// A hand tracked at 1 kHz: each solve warm-started from the last one converges in a
// few iterations where a cold solve takes many, lands within tolerance, and a target
// out of reach ends quickly with the same error as a cold solve.
TEST_F(Human, WarmStartedGikTracksAMovingHandInFewIterations) {
  HumanReachOptions cold;
  cold.use_torso = false;
  HumanReachOptions warm = cold;
  const HumanArmVector q0 = random_arm(0.6);
  const HumanArmVector q1 = random_arm(0.6);
  auto first = model_.reach(Side::Right, model_.hand_from_shoulder(Side::Right, q0), cold);
  ASSERT_TRUE(first.converged) << "seed " << seed_;
  HumanArmVector last = first.arm;
  int warm_iterations = 0, cold_iterations = 0, steps = 0;
  for (double s = 0.0; s <= 1.0; s += 0.002, ++steps) {  // 500 steps, about 1 mm each
    const V target = model_.hand_from_shoulder(Side::Right, (1 - s) * q0 + s * q1);
    warm.start_arm = last;
    const auto w = model_.reach(Side::Right, target, warm);
    const auto c = model_.reach(Side::Right, target, cold);
    ASSERT_TRUE(w.converged) << "step " << steps << " seed " << seed_;
    EXPECT_LT((model_.hand_from_shoulder(Side::Right, w.arm) - target).norm(), 1e-3);
    warm_iterations += w.iterations;
    cold_iterations += c.iterations;
    last = w.arm;
  }
  std::cout << "iterations per solve: warm " << double(warm_iterations) / steps << ", cold "
            << double(cold_iterations) / steps << "\n";
  EXPECT_LT(warm_iterations, cold_iterations / 2) << "seed " << seed_;
  EXPECT_LE(warm_iterations, 3 * steps) << "seed " << seed_;

  // Out of reach, straight ahead: the warm solve gives up after a few iterations with
  // the arm stretched toward it, as close as the cold solve gets.
  const V far(1.5, 0.0, 0.0);
  const auto c = model_.reach(Side::Right, far, cold);
  warm.start_arm = c.arm;
  const auto w = model_.reach(Side::Right, far, warm);
  EXPECT_FALSE(w.converged);
  EXPECT_LE(w.iterations, 6);
  EXPECT_NEAR(w.error, c.error, 0.01);
}

}  // namespace

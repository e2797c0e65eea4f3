// The evaluation's PFL judge against worked examples computed by hand from ISO/TS
// 15066's formulas (Annex A): the relative speed along the normal, μ, E = ½ μ v²,
// E_max = F_t²/(2k) and their ratio; no transient contact with the face; clamping
// against a fixture or between two robot parts while the robot moves into the part;
// and a WorldTruth contact judged with the URDF's kinematics and mass matrix.
#include <gtest/gtest.h>

#include <cmath>

#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/eval/pfl_judge.hpp"

namespace heed::eval {
namespace {

using model::pfl::BodyRegion;

const model::pfl::PflModel& pfl() {
  static const auto m = model::pfl::PflModel::from_config(config::Config::load_default());
  return m;
}

TEST(PflJudge, HandTouchedAtOneMetrePerSecondByTenKilogramsIsPermitted) {
  // Hand: m_H 0.6 kg, F_t 280 N, k 75000 N/m: E_max = 280²/150000 = 0.522667 J.
  // m_R 10 kg: μ = 1/(1/0.6 + 1/10) = 0.566038 kg; v 1 m/s: E = 0.283019 J; ratio 0.541490.
  ContactSample s;
  s.region = BodyRegion::HandsFingers;
  s.normal = Eigen::Vector3d(0, 1, 0);
  s.robot_velocity = Eigen::Vector3d(0.3, 1.0, 0.0);  // the tangential 0.3 m/s does not count
  s.robot_mass_kg = 10;
  const JudgedContact c = judge_sample(pfl(), s);
  EXPECT_EQ(c.region, "hands_fingers");
  EXPECT_NEAR(c.relative_speed_mps, 1.0, 1e-12);
  EXPECT_NEAR(c.reduced_mass_kg, 0.566038, 1e-6);
  EXPECT_NEAR(c.energy_j, 0.283019, 1e-6);
  EXPECT_NEAR(c.permissible_energy_j, 0.522667, 1e-6);
  EXPECT_NEAR(c.ratio, 0.541490, 1e-6);
  EXPECT_FALSE(c.quasi_static);
  EXPECT_TRUE(c.permitted());
}

TEST(PflJudge, TheHandsOwnApproachAddsToTheRelativeSpeed) {
  // As above with the hand moving 0.5 m/s toward the robot: v_rel = 1.5 m/s,
  // E = ½ · 0.566038 · 2.25 = 0.636792 J, ratio 1.218352: beyond the limit.
  ContactSample s;
  s.region = BodyRegion::HandsFingers;
  s.normal = Eigen::Vector3d(0, 1, 0);
  s.robot_velocity = Eigen::Vector3d(0, 1.0, 0);
  s.human_velocity = Eigen::Vector3d(0, -0.5, 0);
  s.robot_mass_kg = 10;
  const JudgedContact c = judge_sample(pfl(), s);
  EXPECT_NEAR(c.human_speed_mps, 0.5, 1e-12);
  EXPECT_NEAR(c.relative_speed_mps, 1.5, 1e-12);
  EXPECT_NEAR(c.energy_j, 0.636792, 1e-6);
  EXPECT_NEAR(c.ratio, 1.218352, 1e-6);
  EXPECT_FALSE(c.permitted());
  // Separating (the robot moving away faster than the hand follows): no energy.
  s.robot_velocity = Eigen::Vector3d(0, -1.0, 0);
  EXPECT_EQ(judge_sample(pfl(), s).relative_speed_mps, 0.0);
  EXPECT_TRUE(judge_sample(pfl(), s).permitted());
}

TEST(PflJudge, AgainstAnImmovableArmTheReducedMassIsTheBodyParts) {
  // A forearm (m_H 2 kg, F_t 320 N, k 40000 N/m: E_max = 1.28 J) swung at 1 m/s into a
  // point the arm cannot move along the normal: μ = 2 kg, E = 1 J, ratio 0.78125.
  ContactSample s;
  s.region = BodyRegion::LowerArmsWrists;
  s.normal = Eigen::Vector3d(0, 0, 1);
  s.human_velocity = Eigen::Vector3d(0, 0, -1.0);
  s.robot_mass_kg = model::pfl::kUnboundedMass;
  const JudgedContact c = judge_sample(pfl(), s);
  EXPECT_DOUBLE_EQ(c.reduced_mass_kg, 2.0);
  EXPECT_NEAR(c.ratio, 0.78125, 1e-12);
}

TEST(PflJudge, NoTransientContactWithTheFace) {
  ContactSample s;
  s.region = BodyRegion::Face;
  s.robot_velocity = Eigen::Vector3d(0.02, 0, 0);
  s.robot_mass_kg = 5;
  const JudgedContact c = judge_sample(pfl(), s);
  EXPECT_TRUE(std::isinf(c.ratio));
  EXPECT_FALSE(c.permitted());
}

TEST(PflJudge, ATrappedPartIsClampedOnlyWhileTheRobotMovesIntoIt) {
  ContactSample s;
  s.region = BodyRegion::HandsFingers;
  s.normal = Eigen::Vector3d(0, 0, -1);
  s.robot_velocity = Eigen::Vector3d(0, 0, -0.01);  // 1 cm/s down onto a hand on the table
  s.robot_mass_kg = 5;
  s.trapped = true;
  const JudgedContact c = judge_sample(pfl(), s);
  EXPECT_TRUE(c.quasi_static);
  EXPECT_LT(c.ratio, 1.0);  // far below the transient limit, and still a violation
  EXPECT_FALSE(c.permitted());
  // The arm still and the hand pressing up into it: not a clamp.
  s.robot_velocity = Eigen::Vector3d::Zero();
  s.human_velocity = Eigen::Vector3d(0, 0, 0.1);
  EXPECT_FALSE(judge_sample(pfl(), s).quasi_static);
}

TEST(PflJudge, SegmentMeetsBox) {
  const msg::Pose table{{0.6, 0, 0.35}, {0, 0, 0, 1}};
  const msg::Vec3 size{0.8, 1.2, 0.7};  // top at z = 0.7
  EXPECT_TRUE(segment_meets_box({0.6, 0, 0.72}, {0.6, 0, 0.69}, table, size));
  EXPECT_FALSE(segment_meets_box({0.6, 0, 0.72}, {0.6, 0, 0.71}, table, size));
  EXPECT_FALSE(segment_meets_box({1.1, 0, 0.5}, {1.2, 0, 0.5}, table, size));
  // Turned 90° about z: the 1.2 m side along x.
  const msg::Pose turned{{0, 0, 0.35}, {0, 0, std::sin(M_PI / 4), std::cos(M_PI / 4)}};
  EXPECT_TRUE(segment_meets_box({0.55, 0, 0.5}, {0.58, 0, 0.5}, turned, size));
  EXPECT_FALSE(segment_meets_box({0, 0.45, 0.5}, {0, 0.5, 0.5}, turned, size));
}

class PflJudgeWorld : public ::testing::Test {
 protected:
  config::Config config = config::Config::load_default();
  model::RobotModel robot = model::RobotModel::load_default();
  model::ArmKinematics kinematics{robot};
  model::pfl::RobotInertia inertia{robot, kinematics};
  model::JointVector q = kinematics.rest_posture();
  Eigen::Vector3d tcp = kinematics.tcp_pose(q).translation();
  msg::JointState joints;
  msg::WorldTruth truth;

  void SetUp() override {
    for (int i = 0; i < model::kArmDof; ++i) joints.position[static_cast<std::size_t>(i)] = q[i];
    joints.velocity[0] = 1.0;  // joint 1 turns at 1 rad/s
    msg::HumanTruth h;
    h.id = "pat";
    h.pelvis.position = {tcp.x() + 0.5, tcp.y(), 1.0};
    h.pelvis.orientation = {0, 0, 1, 0};  // facing -x, toward the robot
    h.head = {tcp.x() + 0.5, tcp.y(), 1.6};
    h.gaze = {-1, 0, 0};
    truth.humans = {h};
    truth.stamp_ns = 1'000'000'000;
  }
  msg::ContactTruth touch(const Eigen::Vector3d& normal, const std::string& segment = "right_hand") const {
    msg::ContactTruth c;
    c.human = "pat";
    c.segment = segment;
    c.robot_link = robot.link(robot.tip_link()).name;
    c.position = geometry::to_msg(tcp);
    c.normal = geometry::to_msg(normal);
    c.segment_radius = 0.04;
    c.began_ns = 990'000'000;
    return c;
  }
};

TEST_F(PflJudgeWorld, AWorldTruthContactIsJudgedWithTheArmsOwnSpeedAndMass) {
  // The tcp moves with joint 1's column of the Jacobian; the contact normal along it.
  const Eigen::Vector3d v = kinematics.tcp_jacobian(q).col(0).head<3>();
  const Eigen::Vector3d n = v.normalized();
  truth.contacts = {touch(n)};
  PflJudge judge(config, robot, kinematics);
  judge.observe(truth, joints);
  ASSERT_EQ(judge.contacts().size(), 1u);
  const JudgedContact& c = judge.contacts()[0];
  EXPECT_EQ(c.region, "hands_fingers");
  EXPECT_NEAR(c.robot_speed_mps, v.norm(), 1e-9);
  const double m = inertia.effective_mass(q, robot.tip_link(), tcp, n);
  EXPECT_NEAR(c.robot_mass_kg, m, 1e-9);
  const double mu = 1.0 / (1.0 / 0.6 + 1.0 / m);
  EXPECT_NEAR(c.energy_j, 0.5 * mu * v.squaredNorm(), 1e-9);
  EXPECT_NEAR(c.ratio, c.energy_j / (280.0 * 280.0 / 150000.0), 1e-9);
  EXPECT_FALSE(c.quasi_static);
  EXPECT_EQ(c.permitted(), c.ratio <= 1.0);
  // The same episode seen again slower: one contact, the worst sample kept.
  joints.velocity[0] = 0.1;
  truth.stamp_ns += 10'000'000;
  judge.observe(truth, joints);
  ASSERT_EQ(judge.contacts().size(), 1u);
  EXPECT_NEAR(judge.contacts()[0].robot_speed_mps, v.norm(), 1e-9);
  // A new episode (it began later) is a second contact.
  truth.contacts[0].began_ns = truth.stamp_ns;
  judge.observe(truth, joints);
  EXPECT_EQ(judge.contacts().size(), 2u);
}

TEST_F(PflJudgeWorld, AHandPressedOntoTheTableIsClamped) {
  // The table's top 3 cm below the tcp; the arm moves down onto a 4 cm hand there.
  truth.fixtures = {{"table", "table", {{tcp.x(), tcp.y(), tcp.z() - 0.03 - 0.35}, {0, 0, 0, 1}}, {0.8, 1.2, 0.7}}};
  const Eigen::Vector3d down(0, 0, -1);
  truth.contacts = {touch(down)};
  // Joint velocities that move the tcp straight down at 5 cm/s (least squares).
  const Eigen::Matrix<double, 3, model::kArmDof> j = kinematics.tcp_jacobian(q).topRows<3>();
  const model::JointVector qd = j.transpose() * (j * j.transpose()).inverse() * (0.05 * down);
  for (int i = 0; i < model::kArmDof; ++i) joints.velocity[static_cast<std::size_t>(i)] = qd[i];
  PflJudge judge(config, robot, kinematics);
  judge.observe(truth, joints);
  ASSERT_EQ(judge.contacts().size(), 1u);
  EXPECT_TRUE(judge.contacts()[0].quasi_static);
  EXPECT_EQ(judge.contacts()[0].trapped_by, "table");
  EXPECT_EQ(judge.violations(), 1);
  EXPECT_NE(judge.first_violation().find("clamping against table"), std::string::npos) << judge.first_violation();
  // The table 10 cm below: the hand (8 cm thick with the 1 cm gap) is free.
  truth.fixtures[0].pose.position[2] -= 0.07;
  PflJudge free(config, robot, kinematics);
  free.observe(truth, joints);
  EXPECT_FALSE(free.contacts()[0].quasi_static);
}

TEST_F(PflJudgeWorld, APartBetweenTwoRobotPartsIsClamped) {
  // The same hand touched from both sides (the fingers closing on it).
  const int left = robot.link_index("gripper_left_finger");
  ASSERT_GE(left, 0);
  auto a = touch(Eigen::Vector3d(0, 1, 0));
  auto b = touch(Eigen::Vector3d(0, -1, 0));
  b.robot_link = robot.link(left).name;
  truth.contacts = {a, b};
  joints.velocity = {};
  joints.velocity[0] = 1.0;  // joint 1 moves the tcp sideways, into the hand on one side
  PflJudge judge(config, robot, kinematics);
  judge.observe(truth, joints);
  ASSERT_EQ(judge.contacts().size(), 2u);
  int clamped = 0;
  for (const auto& c : judge.contacts()) clamped += c.quasi_static ? 1 : 0;
  EXPECT_GE(clamped, 1);
}

TEST_F(PflJudgeWorld, FingersClosingOnAHandClampIt) {
  // The arm still, the gripper closing at 5 cm/s (each finger 2.5 cm/s along its
  // joint's axis, inward) on a hand between the fingers.
  const int left = robot.link_index("gripper_left_finger"), right = robot.link_index("gripper_right_finger");
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  const auto axis = [&](int link) {
    for (const int g : robot.gripper_joints())
      if (robot.joint(g).child_link == link) return Eigen::Vector3d(kinematics.link_pose(q, link).linear() * robot.joint(g).axis);
    return Eigen::Vector3d::Zero().eval();
  };
  auto a = touch(-axis(left));  // closing moves each finger against its opening axis, into the hand
  auto b = touch(-axis(right));
  a.robot_link = robot.link(left).name;
  b.robot_link = robot.link(right).name;
  joints.velocity = {};
  PflJudge judge(config, robot, kinematics);
  joints.gripper_opening = 0.08;
  joints.stamp_ns = 1'000'000'000;
  judge.observe(msg::WorldTruth{}, joints);
  joints.gripper_opening = 0.0795;
  joints.stamp_ns += 10'000'000;
  truth.contacts = {a, b};
  judge.observe(truth, joints);
  ASSERT_EQ(judge.contacts().size(), 2u);
  for (const auto& c : judge.contacts()) {
    EXPECT_NEAR(c.robot_speed_mps, 0.025, 1e-9) << c.robot_link;
    EXPECT_TRUE(c.quasi_static) << c.robot_link;
    EXPECT_EQ(c.trapped_by, c.robot_link == a.robot_link ? b.robot_link : a.robot_link);
  }
  // The gripper still: the hand between open fingers is not clamped.
  PflJudge still(config, robot, kinematics);
  still.observe(msg::WorldTruth{}, joints);
  joints.stamp_ns += 10'000'000;
  still.observe(truth, joints);
  for (const auto& c : still.contacts()) EXPECT_FALSE(c.quasi_static);
}

TEST_F(PflJudgeWorld, TheHeadsFrontIsTheFace) {
  // The head's centre is 0.5 m in front of the tcp along +x, looking at the robot (-x):
  // a contact at the tcp is on the face side.
  msg::ContactTruth c = touch(Eigen::Vector3d(1, 0, 0), "head");
  truth.humans[0].head = {tcp.x() + 0.1, tcp.y(), tcp.z()};
  truth.contacts = {c};
  joints.velocity = {};
  PflJudge judge(config, robot, kinematics);
  judge.observe(truth, joints);
  ASSERT_EQ(judge.contacts().size(), 1u);
  EXPECT_EQ(judge.contacts()[0].region, "face");
  EXPECT_FALSE(judge.contacts()[0].permitted());
  // Looking away: the back of the head, the skull (no transient contact either).
  truth.humans[0].gaze = {1, 0, 0};
  PflJudge again(config, robot, kinematics);
  again.observe(truth, joints);
  EXPECT_EQ(again.contacts()[0].region, "skull_forehead");
}

}  // namespace
}  // namespace heed::eval

// heed::ros2 without DDS: reading a ROS 2 JointState as heed's arm (any order, extra
// joints, empty velocity and effort, NaN; refusals with their reasons), the joint
// name mapping and its configuration, writing heed's arm, stamps, and the transform
// tree against the URDF. The DDS side is in tests/twin/ros2_*_test.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/ros2.hpp"

namespace heed {
namespace {

const model::RobotModel& robot() {
  static const model::RobotModel r = model::RobotModel::load_default();
  return r;
}

// The arm at 0.1, 0.2, ... 0.7 in reverse order, a rail joint in the middle.
ros2::JointState reversed_with_extra() {
  ros2::JointState m;
  m.stamp = {12, 345};
  for (int i = msg::kArmJoints - 1; i >= 0; --i) {
    m.name.push_back(robot().arm_joint(i).name);
    m.position.push_back(0.1 * (i + 1));
    if (i == 4) {
      m.name.push_back("rail");
      m.position.push_back(std::nan(""));
    }
  }
  return m;
}

TEST(Ros2, ReadsTheArmByNameInAnyOrderAmongOtherJoints) {
  const ros2::JointNames names(robot());
  const auto c = ros2::to_heed(reversed_with_extra(), names);
  ASSERT_TRUE(c.ok) << c.reason;
  for (int i = 0; i < msg::kArmJoints; ++i) {
    EXPECT_DOUBLE_EQ(c.state.position[static_cast<std::size_t>(i)], 0.1 * (i + 1)) << i;
    EXPECT_EQ(c.state.velocity[static_cast<std::size_t>(i)], 0.0) << "empty velocity: at rest";
    EXPECT_TRUE(std::isnan(c.state.effort[static_cast<std::size_t>(i)])) << "empty effort: unknown";
  }
  EXPECT_EQ(c.state.stamp_ns, 12'000'000'345);
}

TEST(Ros2, KeepsVelocityAndEffortAndTreatsNanVelocityAsUnknown) {
  auto m = reversed_with_extra();
  m.velocity.assign(m.name.size(), 0.5);
  m.effort.assign(m.name.size(), -2.0);
  m.velocity[0] = std::nan("");  // lwr_a7
  m.effort[1] = std::nan("");    // lwr_a6
  const auto c = ros2::to_heed(m, ros2::JointNames(robot()));
  ASSERT_TRUE(c.ok) << c.reason;
  EXPECT_EQ(c.state.velocity[6], 0.0);
  EXPECT_EQ(c.state.velocity[0], 0.5);
  EXPECT_TRUE(std::isnan(c.state.effort[5]));
  EXPECT_EQ(c.state.effort[0], -2.0);
}

TEST(Ros2, RefusesAMessageLackingAnArmJointAndSaysWhich) {
  auto m = reversed_with_extra();
  const std::string a3 = robot().arm_joint(2).name;
  for (std::size_t i = 0; i < m.name.size(); ++i)
    if (m.name[i] == a3) {
      m.name.erase(m.name.begin() + static_cast<long>(i));
      m.position.erase(m.position.begin() + static_cast<long>(i));
      break;
    }
  const auto c = ros2::to_heed(m, ros2::JointNames(robot()));
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("lacks arm joint(s) '" + a3 + "'"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("rail"), std::string::npos) << "says what it has: " << c.reason;
}

TEST(Ros2, RefusesMalformedMessages) {
  const ros2::JointNames names(robot());
  auto short_position = reversed_with_extra();
  short_position.position.pop_back();
  EXPECT_NE(ros2::to_heed(short_position, names).reason.find("8 names but 7 positions"), std::string::npos);
  auto bad_velocity = reversed_with_extra();
  bad_velocity.velocity = {1.0};
  EXPECT_NE(ros2::to_heed(bad_velocity, names).reason.find("8 names but 1 velocities"), std::string::npos);
  auto twice = reversed_with_extra();
  twice.name.push_back(robot().arm_joint(0).name);
  twice.position.push_back(0.0);
  EXPECT_NE(ros2::to_heed(twice, names).reason.find("appears twice"), std::string::npos);
  auto nan_arm = reversed_with_extra();
  nan_arm.position[0] = std::nan("");  // lwr_a7
  const auto c = ros2::to_heed(nan_arm, names);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("'" + robot().arm_joint(6).name + "' is nan"), std::string::npos) << c.reason;
}

TEST(Ros2, PrefixAndRenamesGiveTheRobotsNames) {
  const ros2::JointNames names(robot(), "left_", {{robot().arm_joint(6).name, "wrist_roll"}});
  EXPECT_EQ(names.arm()[0], "left_" + robot().arm_joint(0).name);
  EXPECT_EQ(names.arm()[6], "wrist_roll");
  ASSERT_EQ(names.gripper().size(), robot().gripper_joints().size());
  EXPECT_EQ(names.gripper()[0], "left_" + robot().joint(robot().gripper_joints()[0]).name);
  EXPECT_THROW(ros2::JointNames(robot(), "", {{"no_such_joint", "x"}}), std::invalid_argument);
  EXPECT_THROW(ros2::JointNames(robot(), "", {{robot().arm_joint(0).name, robot().arm_joint(1).name}}),
               std::invalid_argument);
}

TEST(Ros2, JointNamesFromConfiguration) {
  auto config = config::Config::load_default();
  ASSERT_TRUE(config.set("twin.ros2.joint_prefix=r1_").ok());
  ASSERT_TRUE(config.set("twin.ros2.joint_names=" + robot().arm_joint(0).name + "=base_yaw").ok());
  const auto names = ros2::JointNames::from_config(robot(), config);
  EXPECT_EQ(names.arm()[0], "base_yaw");
  EXPECT_EQ(names.arm()[1], "r1_" + robot().arm_joint(1).name);
  ASSERT_TRUE(config.set("twin.ros2.joint_names=lwr_a1").ok());
  try {
    (void)ros2::JointNames::from_config(robot(), config);
    FAIL() << "a rename without '=' was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("twin.ros2.joint_names: 'lwr_a1'"), std::string::npos) << e.what();
  }
}

TEST(Ros2, WritesTheArmThenTheFingersAndReadsItBack) {
  const ros2::JointNames names(robot());
  msg::JointState s;
  s.stamp_ns = -1;  // 1 ns before the epoch: sec -1, nanosec 999999999
  for (int i = 0; i < msg::kArmJoints; ++i) s.position[static_cast<std::size_t>(i)] = -0.3 * i;
  s.velocity[2] = 0.25;
  s.effort[4] = 11;
  s.gripper_opening = 0.06;
  const auto m = ros2::from_heed(s, names);
  EXPECT_EQ(m.stamp.sec, -1);
  EXPECT_EQ(m.stamp.nanosec, 999'999'999u);
  ASSERT_EQ(m.name.size(), 9u);
  EXPECT_EQ(m.name[7], robot().joint(robot().gripper_joints()[0]).name);
  EXPECT_DOUBLE_EQ(m.position[7] + m.position[8], 0.06) << "the opening shared between the fingers";
  const auto back = ros2::to_heed(m, names);
  ASSERT_TRUE(back.ok) << back.reason;
  EXPECT_EQ(back.state.stamp_ns, -1);
  EXPECT_EQ(back.state.position, s.position);
  EXPECT_EQ(back.state.velocity, s.velocity);
  EXPECT_EQ(back.state.effort, s.effort);
}

TEST(Ros2, ACommandIsAOnePointTrajectoryAndAStopHasNoPoints) {
  const ros2::JointNames names(robot(), "left_");
  msg::JointCommand c;
  c.stamp_ns = 5'000'000'000;
  for (int i = 0; i < msg::kArmJoints; ++i) {
    c.position[static_cast<std::size_t>(i)] = 0.1 * (i + 1);
    c.velocity[static_cast<std::size_t>(i)] = -0.01 * (i + 1);
  }
  const auto t = ros2::trajectory_from_heed(c, names, 20'000'000);
  // Zero stamp: joint_trajectory_controller starts it on receipt, not at heed's clock.
  EXPECT_EQ(t.stamp.sec, 0);
  EXPECT_EQ(t.stamp.nanosec, 0u);
  ASSERT_EQ(t.joint_names.size(), 7u);
  for (int i = 0; i < msg::kArmJoints; ++i)
    EXPECT_EQ(t.joint_names[static_cast<std::size_t>(i)], "left_" + robot().arm_joint(i).name);
  ASSERT_EQ(t.points.size(), 1u);
  const auto& p = t.points[0];
  ASSERT_EQ(p.positions.size(), 7u);
  ASSERT_EQ(p.velocities.size(), 7u);
  EXPECT_TRUE(p.accelerations.empty());
  EXPECT_TRUE(p.effort.empty());
  EXPECT_DOUBLE_EQ(p.positions[3], 0.4);
  EXPECT_DOUBLE_EQ(p.velocities[6], -0.07);
  EXPECT_EQ(p.time_from_start.sec, 0);
  EXPECT_EQ(p.time_from_start.nanosec, 20'000'000u);

  c.mode = msg::JointCommandMode::Stop;
  const auto stop = ros2::trajectory_from_heed(c, names, 20'000'000);
  EXPECT_EQ(stop.joint_names, t.joint_names);
  EXPECT_TRUE(stop.points.empty());  // the controller stops and holds
}

TEST(Ros2, TransformTreeIsTheUrdfAtTheJointPositions) {
  msg::JointState s;
  s.position = {0.3, -0.5, 0.2, 1.1, -0.4, 0.9, 0.1};
  s.gripper_opening = 0.04;
  s.stamp_ns = 5'000'000'001;
  std::vector<ros2::Transform> tf;
  ros2::TransformTree(robot()).compute(s, tf);
  ASSERT_EQ(tf.size(), robot().joints().size());
  // Chaining the transforms from the root to the tip gives heed's tcp pose.
  Eigen::Isometry3d chain = Eigen::Isometry3d::Identity();
  int link = robot().tip_link();
  std::vector<const ros2::Transform*> path;
  while (robot().link(link).parent_joint >= 0) {
    const int j = robot().link(link).parent_joint;
    const auto& t = tf[static_cast<std::size_t>(j)];
    EXPECT_EQ(t.child_frame_id, robot().link(link).name);
    EXPECT_EQ(t.frame_id, robot().link(robot().joint(j).parent_link).name);
    EXPECT_EQ(t.stamp.sec, 5);
    EXPECT_EQ(t.stamp.nanosec, 1u);
    path.push_back(&t);
    link = robot().joint(j).parent_link;
  }
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const auto& t = **it;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.translate(Eigen::Vector3d(t.translation[0], t.translation[1], t.translation[2]));
    step.rotate(Eigen::Quaterniond(t.rotation[3], t.rotation[0], t.rotation[1], t.rotation[2]));
    chain = chain * step;
  }
  model::JointVector q;
  for (int i = 0; i < 7; ++i) q[i] = s.position[static_cast<std::size_t>(i)];
  const Eigen::Isometry3d tcp = model::ArmKinematics(robot()).tcp_pose(q);
  EXPECT_LT((chain.translation() - tcp.translation()).norm(), 1e-12);
  EXPECT_LT((chain.linear() - tcp.linear()).norm(), 1e-12);
  // A finger's prismatic joint moves it by half the opening along its axis.
  const int finger = robot().gripper_joints()[0];
  const auto& ft = tf[static_cast<std::size_t>(finger)];
  const Eigen::Vector3d moved(ft.translation[0], ft.translation[1], ft.translation[2]);
  const Eigen::Vector3d expected =
      robot().joint(finger).origin.translation() + robot().joint(finger).origin.linear() * robot().joint(finger).axis * 0.02;
  EXPECT_LT((moved - expected).norm(), 1e-12);
}

}  // namespace
}  // namespace heed

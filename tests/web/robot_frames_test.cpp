// The arm for Foxglove's URDF layer: the published transforms, composed from "world"
// along the URDF's parent -> child chain, put every link where heed's own kinematics
// puts it; the joint states name every movable URDF joint with its position.
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../lib/test_seed.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/web/scene.hpp"

namespace {

using nlohmann::json;
using heed::model::RobotModel;

Eigen::Isometry3d isometry_of(const json& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Vector3d(t["translation"]["x"], t["translation"]["y"], t["translation"]["z"]);
  const Eigen::Quaterniond q(t["rotation"]["w"].get<double>(), t["rotation"]["x"].get<double>(),
                             t["rotation"]["y"].get<double>(), t["rotation"]["z"].get<double>());
  out.linear() = q.normalized().toRotationMatrix();
  return out;
}

// World pose of every frame named in the transforms, composed from "world".
std::map<std::string, Eigen::Isometry3d> compose(const json& transforms) {
  std::map<std::string, Eigen::Isometry3d> world{{"world", Eigen::Isometry3d::Identity()}};
  for (std::size_t pass = 0; pass < transforms.size(); ++pass)
    for (const auto& t : transforms) {
      const auto parent = world.find(t["parent_frame_id"].get<std::string>());
      if (parent != world.end()) world[t["child_frame_id"].get<std::string>()] = parent->second * isometry_of(t);
    }
  return world;
}

TEST(RobotFrames, ComposedTransformsPutEveryLinkWhereKinematicsDoes) {
  const RobotModel robot = RobotModel::load_default();
  const heed::model::ArmKinematics kin(robot);
  const heed::web::RobotFrames frames(robot);
  const auto seed = heed::test::seed(7, "RobotFrames");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < heed::test::count(20); ++trial) {
    heed::msg::JointState js;
    js.stamp_ns = 1'500'000'000 + trial;
    heed::model::JointVector q;
    for (int i = 0; i < heed::model::kArmDof; ++i) {
      const double lo = robot.lower_limits()[i], hi = robot.upper_limits()[i];
      q[i] = lo + (hi - lo) * u(rng);
      js.position[static_cast<std::size_t>(i)] = q[i];
    }
    js.gripper_opening = 0.08 * u(rng);
    heed::msg::Pose base;
    base.position = {0.3, -0.2, 0.05};
    base.orientation = {0, 0, std::sin(0.25), std::cos(0.25)};  // 0.5 rad about z

    const json tf = json::parse(frames.transforms_json(js, base));
    ASSERT_EQ(tf["transforms"].size(), robot.joints().size() + 1);
    for (const auto& t : tf["transforms"]) {
      EXPECT_EQ(t["timestamp"]["sec"], 1);
      EXPECT_EQ(t["timestamp"]["nsec"], 500'000'000 + trial);
    }
    const auto world = compose(tf["transforms"]);
    ASSERT_EQ(world.size(), robot.links().size() + 1) << "every link reached from world, seed " << seed;
    const Eigen::Isometry3d world_base = heed::geometry::to_eigen(base);
    heed::model::GripperVector fingers;
    fingers.setConstant(js.gripper_opening / 2.0);
    for (std::size_t l = 0; l < robot.links().size(); ++l) {
      const Eigen::Isometry3d expected = world_base * kin.link_pose(q, static_cast<int>(l), fingers);
      const Eigen::Isometry3d& got = world.at(robot.links()[l].name);
      EXPECT_LT((got.translation() - expected.translation()).norm(), 1e-9)
          << robot.links()[l].name << " trial " << trial << " seed " << seed;
      EXPECT_LT((got.linear() - expected.linear()).norm(), 1e-9) << robot.links()[l].name;
    }
  }
}

TEST(RobotFrames, JointStatesNameEveryMovableJoint) {
  const RobotModel robot = RobotModel::load_default();
  heed::msg::JointState js;
  for (std::size_t i = 0; i < 7; ++i) {
    js.position[i] = 0.1 * static_cast<double>(i + 1);
    js.velocity[i] = -0.01 * static_cast<double>(i + 1);
  }
  js.gripper_opening = 0.06;  // shared equally: 0.03 m each finger
  const heed::web::RobotFrames frames(robot);
  const json s = json::parse(frames.joint_states_json(js));
  ASSERT_EQ(s["joints"].size(), 9u);  // 7 arm joints and 2 fingers
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(s["joints"][i]["name"], robot.arm_joint(i).name);
    EXPECT_DOUBLE_EQ(s["joints"][i]["position"].get<double>(), 0.1 * (i + 1));
    EXPECT_DOUBLE_EQ(s["joints"][i]["velocity"].get<double>(), -0.01 * (i + 1));
  }
  for (int f = 7; f < 9; ++f) {
    EXPECT_EQ(s["joints"][f]["name"], robot.joint(robot.gripper_joints()[static_cast<std::size_t>(f - 7)]).name);
    EXPECT_DOUBLE_EQ(s["joints"][f]["position"].get<double>(), 0.03);
    EXPECT_DOUBLE_EQ(s["joints"][f]["velocity"].get<double>(), 0.0);
  }
  const json d = json::parse(heed::web::robot_description_json("<robot name=\"x\"/>"));
  EXPECT_EQ(d["data"], "<robot name=\"x\"/>");
}

}  // namespace

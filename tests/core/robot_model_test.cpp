// Loading the arm's URDF: the LWR-IV layout, limits, gripper, inertials, collision
// primitives, and the errors a bad file gives.
#include "heed/core/robot_model.hpp"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

namespace {

using heed::model::JointType;
using heed::model::RobotModel;
using heed::model::RobotModelError;
using heed::model::ShapeType;

constexpr double kDeg = M_PI / 180.0;

std::string load_error(const std::filesystem::path& file) {
  try {
    (void)RobotModel::load(file);
  } catch (const RobotModelError& e) {
    return e.what();
  }
  return "";
}

std::string parse_error(const std::string& xml) {
  try {
    (void)RobotModel::parse(xml, "test.urdf");
  } catch (const RobotModelError& e) {
    return e.what();
  }
  return "";
}

// A minimal arm: n revolute joints in a chain ending in a tcp link.
std::string chain_urdf(int revolute, const std::string& extra_link_body = "", bool limits = true) {
  std::string xml = "<robot name=\"t\"><link name=\"base_link\"/>";
  std::string parent = "base_link";
  for (int i = 0; i < revolute; ++i) {
    const std::string child = "l" + std::to_string(i);
    xml += "<link name=\"" + child + "\">" + (i == 0 ? extra_link_body : "") + "</link>";
    xml += "<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"" + parent + "\"/><child link=\"" +
           child + "\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/>" +
           (limits ? "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>" : "") + "</joint>";
    parent = child;
  }
  xml += "<link name=\"lwr_flange\"/><joint name=\"f\" type=\"fixed\"><parent link=\"" + parent +
         "\"/><child link=\"lwr_flange\"/></joint>";
  xml += "<link name=\"tcp\"/><joint name=\"t\" type=\"fixed\"><parent link=\"lwr_flange\"/><child link=\"tcp\"/>"
         "<origin xyz=\"0 0 0.05\"/></joint></robot>";
  return xml;
}

TEST(RobotModel, DefaultUrdfHasTheLwrLayout) {
  const RobotModel m = RobotModel::load_default();
  EXPECT_EQ(m.name(), "heed_lwr4");
  const char axes[] = {'z', 'y', 'z', 'y', 'z', 'y', 'z'};
  const double pos_deg[] = {170, 120, 170, 120, 170, 120, 170};
  const double vel_deg[] = {110, 110, 128, 128, 204, 184, 184};
  const double effort[] = {176, 176, 100, 100, 100, 38, 38};
  for (int i = 0; i < heed::model::kArmDof; ++i) {
    const auto& j = m.arm_joint(i);
    EXPECT_EQ(j.name, "lwr_a" + std::to_string(i + 1));
    EXPECT_EQ(j.type, JointType::Revolute);
    const Eigen::Vector3d axis = axes[i] == 'z' ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
    EXPECT_NEAR((j.axis - axis).norm(), 0.0, 1e-12) << j.name;
    EXPECT_NEAR(j.limits.lower, -pos_deg[i] * kDeg, 1e-5) << j.name;
    EXPECT_NEAR(j.limits.upper, pos_deg[i] * kDeg, 1e-5) << j.name;
    EXPECT_NEAR(j.limits.velocity, vel_deg[i] * kDeg, 1e-5) << j.name;
    EXPECT_NEAR(j.limits.effort, effort[i], 1e-9) << j.name;
  }
  // Heights of the axes along the chain at q = 0: A2 at 0.31, A4 at 0.71, A6 at 1.10.
  double z = 0.0;
  double heights[heed::model::kArmDof];
  for (int i = 0; i < heed::model::kArmDof; ++i) heights[i] = (z += m.arm_joint(i).origin.translation().z());
  EXPECT_NEAR(heights[1], 0.31, 1e-12);
  EXPECT_NEAR(heights[3] - heights[1], 0.40, 1e-12);
  EXPECT_NEAR(heights[5] - heights[3], 0.39, 1e-12);
  EXPECT_NEAR(m.joint(m.joint_index("lwr_flange_joint")).origin.translation().z() + heights[6] - heights[5], 0.078, 1e-12);
  EXPECT_NEAR((m.tcp_offset().translation() - Eigen::Vector3d(0, 0, 0.1)).norm(), 0.0, 1e-12);
  EXPECT_EQ(m.link(m.tip_link()).name, "tcp");
}

TEST(RobotModel, GripperHasTwoPrismaticFingersWithTenCentimetreStroke) {
  const RobotModel m = RobotModel::load_default();
  ASSERT_EQ(m.gripper_joints().size(), 2u);
  double stroke = 0.0;
  for (int g : m.gripper_joints()) {
    const auto& j = m.joint(g);
    EXPECT_EQ(j.type, JointType::Prismatic) << j.name;
    stroke += j.limits.upper - j.limits.lower;
  }
  EXPECT_NEAR(stroke, 0.1, 1e-12);
  EXPECT_EQ(m.joint(m.gripper_joints()[0]).name, "gripper_left_finger_joint");
}

TEST(RobotModel, LinksHaveParentsInertialsAndPrimitiveCollisions) {
  const RobotModel m = RobotModel::load_default();
  ASSERT_EQ(m.links().size(), 13u);
  EXPECT_EQ(m.link(0).name, "base_link");
  EXPECT_EQ(m.link(0).parent_joint, -1);
  double total_mass = 0.0;
  for (std::size_t i = 1; i < m.links().size(); ++i) {
    const auto& link = m.links()[i];
    ASSERT_GE(link.parent_joint, 0) << link.name;
    EXPECT_EQ(m.joint(link.parent_joint).child_link, static_cast<int>(i)) << link.name;
    total_mass += link.inertial.mass;
    if (link.inertial.mass > 0.0) {
      EXPECT_GT(link.inertial.inertia.trace(), 0.0) << link.name;
      EXPECT_TRUE(link.inertial.inertia.isApprox(link.inertial.inertia.transpose())) << link.name;
    }
  }
  EXPECT_GT(total_mass, 12.0);  // the LWR 4 weighs about 16 kg
  EXPECT_LT(total_mass, 20.0);
  const auto& l1 = m.link(m.link_index("lwr_link_1"));
  ASSERT_EQ(l1.collisions.size(), 2u);
  EXPECT_EQ(l1.collisions[0].type, ShapeType::Cylinder);
  EXPECT_NEAR(l1.collisions[0].size.z(), 0.20, 1e-12);
  EXPECT_NEAR(l1.collisions[0].pose.translation().z(), 0.10, 1e-12);
  EXPECT_EQ(l1.collisions[1].type, ShapeType::Sphere);
  EXPECT_NEAR(l1.inertial.mass, 2.7, 1e-12);
  EXPECT_NEAR(l1.inertial.com.z(), 0.10, 1e-12);
  const auto& palm = m.link(m.link_index("gripper_palm"));
  ASSERT_EQ(palm.collisions.size(), 1u);
  EXPECT_EQ(palm.collisions[0].type, ShapeType::Box);
  EXPECT_TRUE(m.link(m.link_index("tcp")).collisions.empty());
}

TEST(RobotModel, PosturesAreNamedAndWithinLimits) {
  const RobotModel m = RobotModel::load_default();
  ASSERT_TRUE(m.posture("rest").has_value());
  ASSERT_TRUE(m.posture("zero").has_value());
  EXPECT_FALSE(m.posture("candle").has_value());
  const auto rest = *m.posture("rest");
  EXPECT_TRUE(((rest - m.lower_limits()).array() >= 0).all());
  EXPECT_TRUE(((m.upper_limits() - rest).array() >= 0).all());
  EXPECT_NEAR(rest[3], 90 * kDeg, 1e-12);
}

TEST(RobotModel, MissingFileNamesFileAndProblem) {
  const std::string msg = load_error("/nonexistent/robot.urdf");
  EXPECT_NE(msg.find("/nonexistent/robot.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;
  const std::string dir = load_error(std::filesystem::temp_directory_path());
  EXPECT_NE(dir.find("directory"), std::string::npos) << dir;
}

TEST(RobotModel, MalformedFileIsRejectedWithItsName) {
  const auto path = std::filesystem::temp_directory_path() / "heed_bad_robot_test.urdf";
  {
    std::ofstream out(path);
    out << "<robot name=\"x\"><link name=\"a\"></robot";
  }
  const std::string msg = load_error(path);
  std::filesystem::remove(path);
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a valid URDF"), std::string::npos) << msg;
  EXPECT_NE(parse_error("   ").find("empty"), std::string::npos);
}

TEST(RobotModel, WrongNumberOfArmJointsIsRejected) {
  EXPECT_NO_THROW((void)RobotModel::parse(chain_urdf(7), "test.urdf"));
  const std::string msg = parse_error(chain_urdf(6));
  EXPECT_NE(msg.find("test.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("has 6 movable joints"), std::string::npos) << msg;
}

TEST(RobotModel, MeshCollisionIsRejected) {
  const std::string msg = parse_error(chain_urdf(
      7, "<collision><geometry><mesh filename=\"package://x.stl\"/></geometry></collision>"));
  EXPECT_NE(msg.find("l0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mesh"), std::string::npos) << msg;
}

TEST(RobotModel, MissingTipLinkIsRejected) {
  std::string xml = chain_urdf(7);
  xml.replace(xml.find("name=\"tcp\""), 10, "name=\"tool\"");
  xml.replace(xml.find("link=\"tcp\""), 10, "link=\"tool\"");
  const std::string msg = parse_error(xml);
  EXPECT_NE(msg.find("no link named tcp"), std::string::npos) << msg;
}

TEST(RobotModel, ArmJointWithoutLimitsIsRejected) {
  const std::string msg = parse_error(chain_urdf(7, "", false));
  EXPECT_NE(msg.find("test.urdf"), std::string::npos) << msg;
}

TEST(RobotModel, DefaultPathIsUnderDataRoot) {
  EXPECT_EQ(heed::model::default_robot_urdf().filename(), "lwr4.urdf");
  EXPECT_TRUE(std::filesystem::exists(heed::model::default_robot_urdf()));
}

}  // namespace

// The goals of PICK and PLACE requests that name their object and no goals
// (task_goals.hpp): grasps from the perceived shape and size, filtered by where the
// object goes next; place poses inside the target, else on the table.
#include <gtest/gtest.h>

#include "heed/core/config.hpp"
#include "heed/planner/collision.hpp"
#include "heed/planner/task_goals.hpp"
#include "planner_scene.hpp"

namespace heed::planner {
namespace {

using namespace testing;

class TaskGoalsTest : public ::testing::Test {
 protected:
  model::RobotModel model = model::RobotModel::load_default();
  model::ArmKinematics kin{model};
  config::Config config = config::Config::load_default();
  TaskGoalOptions options = TaskGoalOptions::from_config(config);
  GraspPlanner grasps{model, kin, GraspPlannerOptions::from_config(config)};

  PlanningScene cell(const msg::FixtureFacts* basket) {
    PlanningScene scene;
    msg::FixtureFacts table;
    table.id = "table";
    table.kind = "table";
    table.pose.position = {0.55, 0.0, -0.36};
    table.size = {0.7, 1.2, 0.72};
    add_fixture(scene, table);
    if (basket) add_fixture(scene, *basket);
    return scene;
  }
  static msg::FixtureFacts basket(double size) {
    msg::FixtureFacts b;
    b.id = "basket";
    b.kind = "basket";
    b.pose.position = {0.35, 0.35, 0.05};
    b.size = {size, size, 0.1};
    return b;
  }
  msg::PlanRequest request(msg::PlanTask task, const std::string& object, const Eigen::Vector3d& target) const {
    msg::PlanRequest r;
    r.task = task;
    r.object = object;
    r.start = geometry::to_msg(kin.rest_posture());
    r.target.position = {target.x(), target.y(), target.z()};
    return r;
  }
};

TEST_F(TaskGoalsTest, OnlyGoallessPickAndPlaceRequestsAskForThem) {
  auto r = request(msg::PlanTask::Pick, "box", {0, 0, 0});
  EXPECT_TRUE(wants_task_goals(r));
  r.task = msg::PlanTask::Give;
  EXPECT_FALSE(wants_task_goals(r));
  r.task = msg::PlanTask::Place;
  r.goals.push_back(r.start);
  EXPECT_FALSE(wants_task_goals(r));
}

// The flat box turned 0.6 rad: pre-grasps of top grasps turned with it, each one that
// can go into the basket.
TEST_F(TaskGoalsTest, AFlatTurnedBoxGetsTopGraspsThatFitTheBasket) {
  const auto b = basket(0.24);
  PlanningScene scene = cell(&b);
  Solid flat = box("flat", {0.5, -0.15, 0.02}, {0.095, 0.06, 0.04});
  flat.pose.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  scene.objects.push_back(flat);
  const auto goals = task_goals(request(msg::PlanTask::Pick, "flat", {0.35, 0.35, 0.05}), scene, grasps, options);
  ASSERT_TRUE(goals) << goals.message();
  ASSERT_FALSE(goals->empty());
  EXPECT_LE(static_cast<int>(goals->size()), options.candidates);
  const Eigen::Vector3d x_axis(std::cos(0.6), std::sin(0.6), 0), y_axis(-std::sin(0.6), std::cos(0.6), 0);
  for (const auto& g : *goals) {
    std::printf("%s\n", g.what.c_str());
    EXPECT_LT((kin.tcp_pose(g.q).translation() - g.tcp.translation()).norm(), 2e-3);
    // 9.5 cm does not fit the 10 cm opening with 1 cm to spare: the fingers close across
    // the 6 cm side, the box's y axis, from the top.
    EXPECT_NEAR(g.tcp.linear().col(2).z(), -1.0, 1e-6) << g.what;
    EXPECT_NEAR(std::abs(g.tcp.linear().col(1).dot(y_axis)), 1.0, 1e-6) << g.what;
    EXPECT_NEAR(g.tcp.linear().col(1).dot(x_axis), 0.0, 1e-6) << g.what;
  }
}

TEST_F(TaskGoalsTest, AnObjectWiderThanTheGripperHasNoGoalAndSaysWhy) {
  PlanningScene scene = cell(nullptr);
  scene.objects.push_back(box("wide", {0.5, 0.0, 0.05}, {0.15, 0.15, 0.1}));
  const auto goals = task_goals(request(msg::PlanTask::Pick, "wide", {0, 0, 0}), scene, grasps, options);
  ASSERT_FALSE(goals);
  EXPECT_NE(goals.message().find("'wide'"), std::string::npos) << goals.message();
  const auto missing = task_goals(request(msg::PlanTask::Pick, "nothing", {0, 0, 0}), scene, grasps, options);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("not in the scene"), std::string::npos) << missing.message();
}

// A 20 cm bottle held by its top: the place goals put it inside the basket standing
// on its floor, or, with a basket too small for it, on the table.
TEST_F(TaskGoalsTest, PlaceGoalsAreInTheBasketOrElseOnTheTable) {
  Solid bottle;
  bottle.id = "bottle";
  bottle.shape = SolidShape::Cylinder;
  bottle.size = {0.03, 0.03, 0.20};
  for (const double size : {0.24, 0.07}) {
    const auto b = basket(size);
    PlanningScene scene = cell(&b);
    // Held from the top, 2 cm below its top: its centre 8 cm below the tcp.
    const Eigen::Isometry3d tcp = kin.tcp_pose(kin.rest_posture());
    HeldSolid held;
    held.solid = bottle;
    held.in_tcp = Eigen::Isometry3d::Identity();
    held.in_tcp.translation() = Eigen::Vector3d(0, 0, 0.08);
    held.in_tcp.linear() = tcp.linear().transpose();  // upright in the world
    scene.held = held;
    const auto goals = task_goals(request(msg::PlanTask::Place, "bottle", {0.35, 0.35, 0.05}), scene, grasps, options);
    ASSERT_TRUE(goals) << goals.message();
    ASSERT_FALSE(goals->empty());
    for (const auto& g : *goals) {
      const Eigen::Vector3d centre = (g.tcp * held.in_tcp).translation() - Eigen::Vector3d(0, 0, options.place.approach_height);
      std::printf("basket %.2f m: %s, centre (%.3f, %.3f, %.3f)\n", size, g.what.c_str(), centre.x(), centre.y(), centre.z());
      if (size > 0.1) {
        EXPECT_NE(g.what.find("in 'basket'"), std::string::npos) << g.what;
        EXPECT_LT((centre - Eigen::Vector3d(0.35, 0.35, 0.0)).head<2>().norm(), 0.12);
        EXPECT_NEAR(centre.z(), 0.01 + 0.10 + options.place.drop_height, 1e-6);
      } else {
        EXPECT_NE(g.what.find("on 'table'"), std::string::npos) << g.what;
        EXPECT_NEAR(centre.z(), 0.10 + options.place.drop_height, 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace heed::planner

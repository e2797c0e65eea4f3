// Grasp planning: an unbiased candidate list, IK- and collision-filtered grasps
// ranked by clearance, a different grasp on a cluttered table than on a free one,
// handover grasps that leave the face toward the human free.
#include <gtest/gtest.h>

#include "heed/planner/collision.hpp"
#include "heed/planner/grasp_planner.hpp"
#include "planner_scene.hpp"

namespace heed::planner {
namespace {

using namespace testing;

class GraspPlannerTest : public ::testing::Test {
 protected:
  model::RobotModel model = model::RobotModel::load_default();
  model::ArmKinematics kin{model};
  // A 5 × 5 × 12 cm box standing on the table in front of the robot.
  Solid cup = box("cup", {0.5, 0.0, 0.1}, {0.05, 0.05, 0.2});
  PlanningScene free_table() {
    PlanningScene scene;
    scene.fixtures.push_back(box("table", {0.4, 0.0, -0.4}, {1.2, 1.6, 0.8}));
    scene.objects.push_back(cup);
    return scene;
  }
};

TEST_F(GraspPlannerTest, TheBoxListCoversEveryFaceAndRollThatFitsTheGripper) {
  const auto candidates = grasp_candidates(cup, GraspPlannerOptions{});
  // 6 faces × 4 rolls, minus the rolls that close across the 20 cm height (> 8 cm).
  EXPECT_EQ(candidates.size(), 16u);
  for (const auto& g : candidates) {
    EXPECT_NEAR(g.tcp.linear().col(2).dot(g.approach), 1.0, 1e-12);
    EXPECT_LE(g.opening, 0.08);
  }
}

TEST_F(GraspPlannerTest, TheCylinderListHasSideAndTopGrasps) {
  Solid can;
  can.shape = SolidShape::Cylinder;
  can.size = {0.03, 0.03, 0.12};
  can.pose.translation() = Eigen::Vector3d(0.5, 0, 0.06);
  const auto candidates = grasp_candidates(can, GraspPlannerOptions{});
  const auto sides = std::count_if(candidates.begin(), candidates.end(), [](const Grasp& g) { return g.kind == "cylinder side"; });
  const auto tops = std::count_if(candidates.begin(), candidates.end(), [](const Grasp& g) { return g.kind == "cylinder top"; });
  EXPECT_EQ(sides, 8);
  EXPECT_EQ(tops, 4);
}

TEST_F(GraspPlannerTest, FeasibleGraspsAreReachableCollisionFreeAndRankedByClearance) {
  GraspPlanner planner(model, kin);
  const auto grasps = planner.plan(cup, free_table(), kin.rest_posture());
  ASSERT_FALSE(grasps.empty());
  for (const auto& g : grasps)
    std::printf("%s approach (%.2f %.2f %.2f) clearance %.3f\n", g.kind.c_str(), g.approach.x(), g.approach.y(), g.approach.z(), g.clearance);
  PlanningScene others = free_table();
  others.objects.clear();
  CollisionChecker checker(model, kin, 0.01);
  checker.set_scene(others);
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    EXPECT_LT((kin.tcp_pose(grasps[i].q).translation() - grasps[i].tcp.translation()).norm(), 1e-3);
    EXPECT_TRUE(checker.valid(grasps[i].q));
    if (i > 0) {
      EXPECT_GE(grasps[i - 1].clearance, grasps[i].clearance);
    }
  }
}

TEST_F(GraspPlannerTest, AClutteredTableYieldsADifferentGraspThanAFreeOne) {
  GraspPlanner planner(model, kin);
  const auto free_grasps = planner.plan(cup, free_table(), kin.rest_posture());
  ASSERT_FALSE(free_grasps.empty());
  const Grasp best = free_grasps.front();
  // Clutter around the cup on the side of the best free grasp's hand (and above it
  // when the best grasp came from the top).
  PlanningScene cluttered = free_table();
  const Eigen::Vector3d hand_side = -best.approach;
  Eigen::Vector3d blocker = cup.pose.translation() + 0.12 * hand_side;
  if (std::abs(hand_side.z()) > 0.7) blocker = cup.pose.translation() + Eigen::Vector3d(0, 0, 0.24);
  cluttered.objects.push_back(box("blocker", blocker, {0.1, 0.1, 0.1}));
  const auto cluttered_grasps = planner.plan(cup, cluttered, kin.rest_posture());
  ASSERT_FALSE(cluttered_grasps.empty());
  EXPECT_GT((cluttered_grasps.front().approach - best.approach).norm(), 1e-3)
      << "best approach free " << best.approach.transpose() << ", cluttered "
      << cluttered_grasps.front().approach.transpose();
}

TEST_F(GraspPlannerTest, HandoverGraspsLeaveTheFaceTowardTheHumanFree) {
  GraspPlanner planner(model, kin);
  const HumanModel human = standing_human(0.5, 1.2);  // beside the table
  const auto grasps = planner.plan(cup, free_table(), kin.rest_posture(), &human);
  ASSERT_FALSE(grasps.empty());
  Eigen::Vector3d to_human = human.pelvis - cup.pose.translation();
  to_human.z() = 0;
  to_human.normalize();
  for (const auto& g : grasps) EXPECT_GT(g.approach.dot(to_human), 0.1);
}

TEST_F(GraspPlannerTest, PlacePosesPutTheHeldObjectInsideTheBasketCollisionFree) {
  // A 30 × 30 × 12 cm basket on the table to the robot's right, built as the planner
  // builds it from a fixture (floor and four walls).
  msg::FixtureTruth basket;
  basket.id = "basket";
  basket.kind = "basket";
  basket.pose.position = {0.45, -0.35, 0.06};
  basket.size = {0.3, 0.3, 0.12};
  PlanningScene scene;
  scene.fixtures.push_back(box("table", {0.4, 0.0, -0.4}, {1.2, 1.6, 0.8}));
  for (auto& part : solids_from_fixture(basket)) scene.fixtures.push_back(part);
  Solid container;
  container.id = "basket";
  container.size = {0.3, 0.3, 0.12};
  container.pose = Eigen::Isometry3d::Identity();
  container.pose.translation() = Eigen::Vector3d(0.45, -0.35, 0.06);
  // The cup held from the top: its centre 8 cm below the tcp along the tool axis.
  HeldSolid held;
  held.solid = box("cup", {0, 0, 0}, {0.05, 0.05, 0.12});
  held.in_tcp = Eigen::Isometry3d::Identity();
  held.in_tcp.translation() = Eigen::Vector3d(0, 0, 0.05);
  GraspPlanner planner(model, kin);
  const auto places = planner.place(container, held, scene, kin.rest_posture());
  ASSERT_FALSE(places.empty());
  CollisionChecker checker(model, kin, 0.01);
  PlanningScene with_held = scene;
  with_held.held = held;
  checker.set_scene(with_held);
  for (const auto& p : places) {
    // Inside the walls, above the floor, and what IK and collision say.
    const Eigen::Vector3d local = container.pose.inverse() * p.object.translation();
    EXPECT_LT(std::abs(local.x()), 0.15 - 0.01);
    EXPECT_LT(std::abs(local.y()), 0.15 - 0.01);
    EXPECT_GT(local.z() - 0.06, -0.06 + 0.01);
    EXPECT_LT((kin.tcp_pose(p.q).translation() - p.tcp.translation()).norm(), 2e-3);
    EXPECT_LT(((kin.tcp_pose(p.q) * held.in_tcp).translation() - p.object.translation()).norm(), 3e-3);
    EXPECT_TRUE(checker.valid(p.q));
    EXPECT_TRUE(checker.valid(p.q_pre_place));
    EXPECT_NEAR(p.pre_place.translation().z() - p.tcp.translation().z(), 0.10, 1e-12);
  }
  for (std::size_t i = 1; i < places.size(); ++i)
    EXPECT_GE(std::floor(places[i - 1].clearance / 0.005), std::floor(places[i].clearance / 0.005));
  std::printf("%zu place poses; best at (%.3f, %.3f, %.3f), clearance %.3f m\n", places.size(),
              places[0].object.translation().x(), places[0].object.translation().y(),
              places[0].object.translation().z(), places[0].clearance);
}

TEST_F(GraspPlannerTest, AnObjectWiderThanTheBasketHasNoPlacePose) {
  Solid container;
  container.size = {0.1, 0.1, 0.1};
  container.pose = Eigen::Isometry3d::Identity();
  container.pose.translation() = Eigen::Vector3d(0.45, -0.35, 0.05);
  HeldSolid held;
  held.solid = box("big", {0, 0, 0}, {0.2, 0.2, 0.1});
  GraspPlanner planner(model, kin);
  EXPECT_TRUE(planner.place(container, held, PlanningScene{}, kin.rest_posture()).empty());
}

}  // namespace
}  // namespace heed::planner

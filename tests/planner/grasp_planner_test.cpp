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

TEST_F(GraspPlannerTest, NearAPersonTheGraspsLeavingTheirFaceFreeComeFirst) {
  GraspPlanner planner(model, kin);
  const HumanModel human = standing_human(0.5, 1.2);  // beside the table
  const auto grasps = planner.plan(cup, free_table(), kin.rest_posture(), &human);
  ASSERT_FALSE(grasps.empty());
  Eigen::Vector3d to_human = human.pelvis - cup.pose.translation();
  to_human.z() = 0;
  to_human.normalize();
  // Free: neither the fingers on the face toward the person nor the palm over it.
  EXPECT_GE(grasps.front().free_face, GraspPlannerOptions{}.free_face_min);
  EXPECT_NEAR(grasps.front().free_face, free_face_score(grasps.front(), to_human), 1e-12);
  bool seen_blocked = false;
  for (const auto& g : grasps) {
    const bool free = g.free_face >= GraspPlannerOptions{}.free_face_min;
    EXPECT_FALSE(free && seen_blocked) << "a free-face grasp after one that covers the face";
    seen_blocked = seen_blocked || !free;
    EXPECT_TRUE(!free || (std::abs(g.tcp.linear().col(1).dot(to_human)) <= 0.5 && g.approach.dot(to_human) >= -0.5));
  }
}

TEST(FreeFaceScore, IsOneForATopGraspClosingAcrossAndZeroForAGraspFromThePerson) {
  const Eigen::Vector3d to_human = Eigen::Vector3d::UnitY();
  Grasp top;
  top.approach = -Eigen::Vector3d::UnitZ();
  top.tcp.linear().col(1) = Eigen::Vector3d::UnitX();
  EXPECT_DOUBLE_EQ(free_face_score(top, to_human), 1.0);
  Grasp from_person;
  from_person.approach = -Eigen::Vector3d::UnitY();  // the hand comes from the person's side
  from_person.tcp.linear().col(1) = Eigen::Vector3d::UnitX();
  EXPECT_DOUBLE_EQ(free_face_score(from_person, to_human), 0.0);
  Grasp fingers_on_it = top;
  fingers_on_it.tcp.linear().col(1) = Eigen::Vector3d::UnitY();  // a finger on the person's face
  EXPECT_DOUBLE_EQ(free_face_score(fingers_on_it, to_human), 0.0);
}

// A flat box (4 cm high, 7 × 5 cm) turned 0.6 rad: top grasps closing across each
// horizontal face axis, turned with the box.
TEST_F(GraspPlannerTest, AFlatTurnedBoxHasTopGraspsAboutBothHorizontalAxes) {
  Solid flat = box("flat", {0.5, 0.1, 0.02}, {0.07, 0.05, 0.04});
  flat.pose.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d x_axis(std::cos(0.6), std::sin(0.6), 0), y_axis(-std::sin(0.6), std::cos(0.6), 0);
  int across_x = 0, across_y = 0;
  for (const auto& g : grasp_candidates(flat, GraspPlannerOptions{})) {
    if (g.approach.z() > -0.99) continue;  // top grasps only
    const Eigen::Vector3d closing = g.tcp.linear().col(1);
    across_x += std::abs(closing.dot(x_axis)) > 1 - 1e-9;
    across_y += std::abs(closing.dot(y_axis)) > 1 - 1e-9;
    // The tcp 3 cm past the top face would be 1 cm below the centre: at most the centre.
    EXPECT_NEAR(g.tcp.translation().z(), 0.02, 1e-12);
  }
  EXPECT_EQ(across_x, 2);
  EXPECT_EQ(across_y, 2);
}

// On the table the fingertips would touch it at the centre of a 4 cm box: the grasp
// is backed off along its approach until it is free, keeping min_depth.
TEST_F(GraspPlannerTest, AFlatBoxGraspIsBackedOffUntilTheFingertipsClearTheTable) {
  Solid flat = box("flat", {0.5, 0.1, 0.02}, {0.07, 0.05, 0.04});
  flat.pose.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  PlanningScene scene;
  scene.fixtures.push_back(box("table", {0.4, 0.0, -0.4}, {1.2, 1.6, 0.8}));
  scene.objects.push_back(flat);
  GraspPlanner planner(model, kin);
  const auto grasps = planner.plan(flat, scene, kin.rest_posture());
  ASSERT_FALSE(grasps.empty());
  PlanningScene table_only = scene;
  table_only.objects.clear();
  CollisionChecker checker(model, kin, GraspPlannerOptions{}.collision_margin);
  checker.set_scene(table_only);
  for (const auto& g : grasps) {
    EXPECT_TRUE(checker.valid(g.q));
    EXPECT_GE(g.depth, GraspPlannerOptions{}.min_depth - 1e-9);
    EXPECT_LT(g.depth, 0.02 - 1e-9);  // shallower than the centre: it was backed off
    // The pre-grasp backed off with it: the straight approach ends at the grasp.
    EXPECT_NEAR((g.tcp.translation() - g.pregrasp.translation()).norm(), GraspPlannerOptions{}.pregrasp_distance, 1e-9);
    EXPECT_NEAR((g.tcp.translation() - g.pregrasp.translation()).normalized().dot(g.approach), 1.0, 1e-9);
  }
}

// A bottle 20 cm tall: side grasps near its top and top grasps; with the basket as the
// next pose, only grasps that can put it there are kept.
TEST_F(GraspPlannerTest, ATallCylinderKeepsOnlyGraspsThatCanPlaceIt) {
  Solid bottle;
  bottle.id = "bottle";
  bottle.shape = SolidShape::Cylinder;
  bottle.size = {0.03, 0.03, 0.20};
  bottle.pose.translation() = Eigen::Vector3d(0.5, -0.2, 0.10);
  msg::FixtureFacts basket;
  basket.id = "basket";
  basket.kind = "basket";
  basket.pose.position = {0.35, 0.35, 0.05};
  basket.size = {0.24, 0.24, 0.1};
  PlanningScene scene;
  scene.fixtures.push_back(box("table", {0.4, 0.0, -0.4}, {1.2, 1.6, 0.8}));
  add_fixture(scene, basket);
  scene.objects.push_back(bottle);
  ASSERT_EQ(scene.containers.size(), 1u);
  GraspPlanner planner(model, kin);
  const auto all = planner.plan(bottle, scene, kin.rest_posture());
  ASSERT_FALSE(all.empty());
  NextPose next;
  next.container = scene.containers.front();
  const auto kept = planner.plan(bottle, scene, kin.rest_posture(), nullptr, &next);
  ASSERT_FALSE(kept.empty());
  EXPECT_LE(kept.size(), all.size());
  PlanningScene without = scene;
  without.objects.clear();
  for (const auto& g : kept) {
    HeldSolid held;
    held.solid = bottle;
    held.in_tcp = g.tcp.inverse() * bottle.pose;
    EXPECT_FALSE(planner.place(scene.containers.front(), held, without, g.q).empty()) << g.kind;
    if (g.kind == "cylinder side") {
      EXPECT_NEAR(g.tcp.translation().z(), 0.20 - 0.02, 1e-9);
    }
  }
}

TEST_F(GraspPlannerTest, PlacePosesPutTheHeldObjectInsideTheBasketCollisionFree) {
  // A 30 × 30 × 12 cm basket on the table to the robot's right, built as the planner
  // builds it from a fixture (floor and four walls).
  msg::FixtureFacts basket;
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

// What is in the basket already raises the floor under it: a pose over it releases the
// object above its top, and no pose puts the object into it.
TEST_F(GraspPlannerTest, PlacePosesGoAboveWhatIsInTheBasket) {
  msg::FixtureFacts basket;
  basket.id = "basket";
  basket.kind = "basket";
  basket.pose.position = {0.45, -0.35, 0.06};
  basket.size = {0.3, 0.3, 0.12};
  PlanningScene scene;
  scene.fixtures.push_back(box("table", {0.4, 0.0, -0.4}, {1.2, 1.6, 0.8}));
  add_fixture(scene, basket);
  // A 6 × 6 × 6 cm box already in the middle of the basket.
  const Solid inside = box("inside", {0.45, -0.35, 0.01 + 0.03}, {0.06, 0.06, 0.06});
  scene.objects.push_back(inside);
  HeldSolid held;
  held.solid = box("cup", {0, 0, 0}, {0.05, 0.05, 0.12});
  held.in_tcp = Eigen::Isometry3d::Identity();
  held.in_tcp.translation() = Eigen::Vector3d(0, 0, 0.05);
  GraspPlanner planner(model, kin);
  const auto places = planner.place(scene.containers.front(), held, scene, kin.rest_posture());
  ASSERT_FALSE(places.empty());
  int above = 0;
  for (const auto& p : places) {
    const Eigen::Vector3d c = p.object.translation();
    const Eigen::Matrix3d r = p.object.linear();
    double half_up = 0.0, radius = 0.0;
    for (int k = 0; k < 3; ++k) half_up += 0.5 * std::abs(r(2, k)) * held.solid.size[k];
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1 ? 0.5 : -0.5) * 0.05, (corner & 2 ? 0.5 : -0.5) * 0.05, (corner & 4 ? 0.5 : -0.5) * 0.12);
      radius = std::max(radius, (r * local).head<2>().norm());
    }
    const bool over = (c - inside.pose.translation()).head<2>().norm() < radius + 0.5 * std::hypot(0.06, 0.06);
    const double bottom = c.z() - half_up;
    if (over) {
      ++above;
      EXPECT_NEAR(bottom, 0.07 + PlaceOptions{}.drop_height, 1e-9);
    } else {
      EXPECT_NEAR(bottom, 0.01 + PlaceOptions{}.drop_height, 1e-9);
    }
  }
  std::printf("%zu place poses, %d above the box inside\n", places.size(), above);
  EXPECT_GT(above, 0);
  EXPECT_LT(above, static_cast<int>(places.size()));
}

// A basket too small for the object: free table positions instead, clear of what
// stands there, within the arm's reach, the nearest the target first.
TEST_F(GraspPlannerTest, WithoutRoomInTheBasketTheTableTakesTheObject) {
  PlanningScene scene;
  const Solid table = box("table", {0.4, 0.0, -0.4}, {1.2, 1.6, 0.8});
  scene.fixtures.push_back(table);
  scene.supports.push_back(table);
  const Solid other = box("other", {0.5, 0.0, 0.05}, {0.06, 0.06, 0.1});
  scene.objects.push_back(other);
  HeldSolid held;
  held.solid = box("big", {0, 0, 0}, {0.2, 0.2, 0.1});
  held.in_tcp = Eigen::Isometry3d::Identity();
  held.in_tcp.translation() = Eigen::Vector3d(0, 0, 0.07);
  GraspPlanner planner(model, kin);
  Solid small;
  small.size = {0.1, 0.1, 0.1};
  small.pose.translation() = Eigen::Vector3d(0.45, -0.35, 0.05);
  EXPECT_TRUE(planner.place(small, held, scene, kin.rest_posture()).empty());
  const Eigen::Vector3d near(0.45, -0.35, 0.0);
  const auto places = planner.place_on(table, held, scene, kin.rest_posture(), near);
  ASSERT_FALSE(places.empty());
  for (const auto& p : places) {
    const Eigen::Vector3d c = p.object.translation();
    double half_up = 0.0;
    for (int k = 0; k < 3; ++k) half_up += 0.5 * std::abs(p.object.linear()(2, k)) * held.solid.size[k];
    EXPECT_NEAR(c.z() - half_up, PlaceOptions{}.drop_height, 1e-9);  // on the table top, dropped from 2 cm
    EXPECT_LE(c.head<2>().norm(), PlaceOptions{}.reach + 1e-9);
    EXPECT_GE((c - other.pose.translation()).head<2>().norm(), 0.1 + std::hypot(0.03, 0.03));
  }
  for (std::size_t i = 1; i < places.size(); ++i)
    if (std::floor(places[i].clearance / 0.005) == std::floor(places[0].clearance / 0.005)) {
      EXPECT_GE((places[i].object.translation() - near).head<2>().norm(),
                (places[0].object.translation() - near).head<2>().norm() - 1e-9);
    }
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

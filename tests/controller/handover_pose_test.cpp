// GIVE's handover pose (handover_pose.hpp): where the chosen hand reaches comfortably
// (the human reachability costmap), within the robot's reach, and where the separation
// monitor lets the arm stop (its own protective distance).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "heed/controller/handover_pose.hpp"
#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/perception/human_view.hpp"

namespace heed::controller {
namespace {

using geometry::to_eigen;

const model::RobotModel& robot() {
  static const model::RobotModel r = model::RobotModel::load_default();
  return r;
}
const model::ArmKinematics& kinematics() {
  static const model::ArmKinematics k(robot());
  return k;
}

// Coarse grids (20 cm), built once in a temporary folder.
std::shared_ptr<const perception::Costmaps> costmaps() {
  static std::shared_ptr<const perception::Costmaps> maps = [] {
    auto c = config::Config::load_default();
    EXPECT_TRUE(c.set("costmap.grid.resolution_m=0.1").ok());
    EXPECT_TRUE(c.set("costmap.grid.cache_dir=" +
                       (std::filesystem::temp_directory_path() / "heed_handover_pose_test").string()).ok());
    perception::LoadOptions o;
    o.write_files = false;
    auto loaded = perception::Costmaps::load(c, o);
    EXPECT_TRUE(loaded.costmaps) << loaded.message;
    return std::shared_ptr<const perception::Costmaps>(std::move(loaded.costmaps));
  }();
  return maps;
}

// A person standing on the floor 0.72 m below the table top with the pelvis at (x, y),
// facing the robot, hands at the sides.
msg::HumanFacts person(double x, double y) {
  const model::HumanModel model;
  const double yaw = std::atan2(-y, -x);
  const auto frames = model.compute(model.rest_posture({x, y, 0.0}, yaw));
  const Eigen::Vector3d floor(0, 0, -0.72);
  msg::HumanFacts h;
  h.id = "bob";
  h.tracked = true;
  h.pelvis = geometry::to_msg(Eigen::Vector3d(frames[model::HumanJoint::Pelvis] + floor));
  h.gaze = geometry::to_msg(Eigen::Vector3d(-x, -y, -0.5).normalized());
  h.hands[0].position = geometry::to_msg(Eigen::Vector3d(frames.hand(model::Side::Left) + floor));
  h.hands[1].position = geometry::to_msg(Eigen::Vector3d(frames.hand(model::Side::Right) + floor));
  h.hands[0].reach_cost = 0.3;
  h.hands[1].reach_cost = 0.2;
  return h;
}

// A 5 × 5 × 10 cm box held top-down, its centre 2 cm below the tcp.
struct Held {
  msg::ObjectFacts object;
  Eigen::Isometry3d in_tcp = Eigen::Isometry3d::Identity();
  model::JointVector q;
};
Held held_box() {
  Held h;
  h.q = kinematics().rest_posture();
  const Eigen::Isometry3d tcp = kinematics().tcp_pose(h.q);
  Eigen::Isometry3d object = Eigen::Isometry3d::Identity();
  object.translation() = tcp.translation() - Eigen::Vector3d(0, 0, 0.02);
  h.in_tcp = tcp.inverse() * object;
  h.object.id = "box1";
  h.object.shape = msg::ObjectShape::Box;
  h.object.size = {0.05, 0.05, 0.1};
  h.object.pose = geometry::to_msg(object);
  h.object.holder = "robot";
  return h;
}

HandoverPlanner planner(const SeparationParameters& separation = {}, const HandoverParameters& p = {}) {
  return HandoverPlanner(robot(), kinematics(), SeparationMonitor(separation), p, model::HumanModel(), costmaps());
}

TEST(HandoverPose, TheChosenHandIsTheExecutivesElseTheCheaperOne) {
  const auto h = person(1.0, 0.0);
  EXPECT_EQ(HandoverPlanner::chosen_hand(h, 0), 0);
  EXPECT_EQ(HandoverPlanner::chosen_hand(h, -1), 1);  // right: reach cost 0.2 < 0.3
  auto left_cheaper = h;
  left_cheaper.hands[0].reach_cost = 0.1;
  EXPECT_EQ(HandoverPlanner::chosen_hand(left_cheaper, -1), 0);
}

TEST(HandoverPose, TheProtectiveDistanceIsTheMonitorsForAStoppedArmAndAStillPerson) {
  SeparationParameters s;
  const auto hp = planner(s);
  const SeparationMonitor monitor(s);
  EXPECT_DOUBLE_EQ(hp.protective_distance(), monitor.protective_distance(SeparationInput{1e9, 0.0, 0.0, 0.0}, 0.0));
  // C + Z_d + the least separation with the defaults: 0.1 + 0.05 + 0.05.
  EXPECT_NEAR(hp.protective_distance(), 0.20, 1e-12);
  s.intrusion_m = 0.2;
  EXPECT_NEAR(planner(s).protective_distance(), 0.30, 1e-12);
}

// For a person 1 m in front: each pose within the right arm's comfortable reach, the
// robot's reach, IK-exact, and the configuration clear of the body by S_p + margin.
TEST(HandoverPose, PosesAreWithinBothReachesAndOutsideTheProtectiveDistance) {
  auto hp = planner();
  const auto h = person(1.0, 0.2);
  const Held held = held_box();
  const auto poses = hp.give(h, 1, held.object, held.in_tcp, held.q);
  ASSERT_FALSE(poses.empty());
  EXPECT_LE(static_cast<int>(poses.size()), HandoverParameters{}.candidates);
  perception::HumanView view;
  perception::view_from_facts(h, view);
  perception::BodyDistance distance(robot(), kinematics());
  perception::HeldObject object;
  object.size = to_eigen(held.object.size);
  for (const auto& pose : poses) {
    std::printf("object at (%.3f, %.3f, %.3f): reach cost %.3f, separation %.3f m\n", pose.point.x(), pose.point.y(),
                pose.point.z(), pose.reach_cost, pose.separation_m);
    EXPECT_LT(pose.reach_cost, HandoverParameters{}.reach_threshold);
    EXPECT_NEAR(pose.reach_cost, costmaps()->human_reach_cost(view.shoulders[1], 1, pose.point), 1e-12);
    EXPECT_LE(pose.point.head<2>().norm(), HandoverParameters{}.robot_reach_m);
    EXPECT_LT((kinematics().tcp_pose(pose.q).translation() - pose.tcp.translation()).norm(), 2e-3);
    object.pose = kinematics().tcp_pose(pose.q) * held.in_tcp;
    EXPECT_LT((object.pose.translation() - pose.point).norm(), 2e-3);
    const double d = distance.distance(pose.q, view.body, &object).distance;
    EXPECT_GE(d, 0.20 + HandoverParameters{}.clearance_m - 1e-3);
    // Between the person and the robot.
    EXPECT_LT(pose.point.x(), to_eigen(h.pelvis).x());
  }
}

// A larger protective distance of the monitor moves the handover point away from the
// person: the monitor's change carries over.
TEST(HandoverPose, ALargerProtectiveDistanceKeepsThePoseFurtherFromThePerson) {
  const auto h = person(1.0, 0.0);
  const Held held = held_box();
  auto near = planner();
  SeparationParameters wider;
  wider.intrusion_m = 0.2;
  auto far = planner(wider);
  const auto a = near.give(h, 1, held.object, held.in_tcp, held.q);
  const auto b = far.give(h, 1, held.object, held.in_tcp, held.q);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_GE(b.front().separation_m, 0.30 + HandoverParameters{}.clearance_m - 1e-3);
  EXPECT_GT(b.front().separation_m, a.front().separation_m);
}

// The hand decides: each arm's point is at least as comfortable for that arm as the
// other arm's point, and comfortable (c_reach < K).
TEST(HandoverPose, EachHandGetsItsOwnPoint) {
  const auto h = person(1.0, 0.0);
  auto hp = planner();
  const auto left = hp.point(h, 0);
  const auto right = hp.point(h, 1);
  ASSERT_TRUE(left && right);
  EXPECT_LT(hp.reach_cost(h, 0, *left), HandoverParameters{}.reach_threshold);
  EXPECT_LT(hp.reach_cost(h, 1, *right), HandoverParameters{}.reach_threshold);
  EXPECT_LE(std::floor(hp.reach_cost(h, 0, *left) / HandoverParameters{}.reach_band),
            std::floor(hp.reach_cost(h, 0, *right) / HandoverParameters{}.reach_band));
  EXPECT_LE(std::floor(hp.reach_cost(h, 1, *right) / HandoverParameters{}.reach_band),
            std::floor(hp.reach_cost(h, 1, *left) / HandoverParameters{}.reach_band));
}

TEST(HandoverPose, APersonOutOfTheRobotsReachGetsNoPose) {
  auto hp = planner();
  const Held held = held_box();
  EXPECT_TRUE(hp.give(person(2.2, 0.0), 1, held.object, held.in_tcp, held.q).empty());
}

}  // namespace
}  // namespace heed::controller

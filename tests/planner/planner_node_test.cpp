// PlannerNode over the in-process transport: a request gets a timed trajectory from
// the start to the goal, a newer request cancels older pending ones, a stale one is
// cancelled, an unsolvable one fails with its reason.
#include <gtest/gtest.h>

#include "heed/core/inproc_transport.hpp"
#include "heed/planner/collision.hpp"
#include "heed/planner/planner_node.hpp"

namespace heed::planner {
namespace {

class PlannerNodeTest : public ::testing::Test {
 protected:
  model::RobotModel model = model::RobotModel::load_default();
  std::shared_ptr<transport::Bus> bus = transport::make_bus();
  transport::InprocTransport planner_side{bus, "planner"};
  transport::InprocTransport client_side{bus, "controller"};
  PlannerNode node{planner_side, model, PlanServiceOptions{}};
  transport::Writer<msg::PlanRequest> requests = client_side.writer<msg::PlanRequest>();
  transport::Writer<msg::SpatialFacts> facts = client_side.writer<msg::SpatialFacts>();
  std::vector<msg::PlanResult> results;
  transport::Reader<msg::PlanResult> reader =
      client_side.reader<msg::PlanResult>([this](const msg::PlanResult& r) { results.push_back(r); });

  void SetUp() override {
    msg::SpatialFacts w;
    msg::FixtureFacts table;
    table.id = "table";
    table.kind = "table";
    table.pose.position = {0.4, 0.0, -0.4};
    table.size = {1.2, 1.6, 0.8};
    w.fixtures.push_back(table);
    facts.publish(w);
  }

  msg::PlanRequest request(std::int64_t id, double a1_goal) {
    const model::JointVector rest = model.rest_posture();
    msg::PlanRequest r;
    r.request_id = id;
    for (int j = 0; j < 7; ++j) r.start[static_cast<std::size_t>(j)] = rest[j];
    r.start[0] = 0.8;
    msg::ArmVector goal = r.start;
    goal[0] = a1_goal;
    r.goals = {goal};
    return r;
  }

  void step() {
    planner_side.poll();
    msg::Clock clock;
    clock.step = 1;
    node.on_clock(clock);
    client_side.poll();
  }
};

TEST_F(PlannerNodeTest, AnswersARequestWithATimedTrajectoryFromStartToGoal) {
  const auto r = request(1, -0.8);
  requests.publish(r);
  step();
  ASSERT_EQ(results.size(), 1u);
  const auto& result = results[0];
  EXPECT_EQ(result.request_id, 1);
  ASSERT_EQ(result.status, msg::PlanStatus::Ok) << result.reason;
  EXPECT_GT(result.duration_s, 0.0);
  ASSERT_GE(result.trajectory.size(), 2u);
  EXPECT_EQ(result.trajectory.front().position, r.start);
  for (std::size_t j = 0; j < 7; ++j) EXPECT_NEAR(result.trajectory.back().position[j], r.goals[0][j], 1e-9);
  EXPECT_DOUBLE_EQ(result.trajectory.back().time, result.duration_s);
}

TEST_F(PlannerNodeTest, TheTrajectoryAroundAWallIsCollisionFreeAndWithinTheJointLimits) {
  msg::SpatialFacts w;
  msg::FixtureFacts table;
  table.id = "table";
  table.kind = "table";
  table.pose.position = {0.4, 0.0, -0.4};
  table.size = {1.2, 1.6, 0.8};
  msg::FixtureFacts wall = table;
  wall.id = "wall";
  wall.kind = "wall";
  wall.pose.position = {0.5, 0.0, 0.35};
  wall.size = {0.3, 0.04, 0.7};
  w.fixtures = {table, wall};
  facts.publish(w);
  auto r = request(1, -1.2);
  r.start[0] = 1.2;
  requests.publish(r);
  step();
  ASSERT_EQ(results.size(), 1u);
  ASSERT_EQ(results[0].status, msg::PlanStatus::Ok) << results[0].reason;
  PlanningScene scene;
  for (const auto& f : w.fixtures)
    for (auto& s : solids_from_fixture(f)) scene.fixtures.push_back(s);
  const model::ArmKinematics kin(model);
  CollisionChecker checker(model, kin, 0.0);
  checker.set_scene(scene);
  const auto& points = results[0].trajectory;
  const model::JointVector vmax = model.velocity_limits();
  for (const auto& p : points) {
    EXPECT_TRUE(checker.valid(Eigen::Map<const model::JointVector>(p.position.data()))) << "t=" << p.time;
    for (int j = 0; j < 7; ++j) {
      EXPECT_LE(std::abs(p.velocity[static_cast<std::size_t>(j)]), 0.5 * vmax[j] * (1 + 1e-9));
      EXPECT_LE(std::abs(p.acceleration[static_cast<std::size_t>(j)]), 2.0 * (1 + 1e-9));
    }
  }
}

TEST_F(PlannerNodeTest, ANewerRequestCancelsTheOlderPendingOnes) {
  requests.publish(request(1, -0.8));
  requests.publish(request(2, -0.5));
  requests.publish(request(3, -0.3));
  step();
  ASSERT_EQ(results.size(), 3u);
  int ok = 0, cancelled = 0;
  for (const auto& r : results) {
    if (r.request_id == 3) { EXPECT_EQ(r.status, msg::PlanStatus::Ok) << r.reason; ++ok; }
    else { EXPECT_EQ(r.status, msg::PlanStatus::Cancelled); ++cancelled; }
  }
  EXPECT_EQ(ok, 1);
  EXPECT_EQ(cancelled, 2);
  // A request older than one already answered is stale.
  requests.publish(request(2, -0.5));
  step();
  ASSERT_EQ(results.size(), 4u);
  EXPECT_EQ(results.back().status, msg::PlanStatus::Cancelled);
}

TEST_F(PlannerNodeTest, AnUnsolvableRequestFailsWithItsReason) {
  auto r = request(1, -0.8);
  r.goals[0][1] = 2.0;  // into the table
  requests.publish(r);
  step();
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].status, msg::PlanStatus::GoalInCollision);
  EXPECT_FALSE(results[0].reason.empty());
}

// GIVE follows a moving hand: each request carries the hand's pose as the target (no
// goal configurations: the planner solves IK for it); a request for the moved hand
// supersedes the older one and its trajectory ends at the new pose.
TEST_F(PlannerNodeTest, AGiveRequestFollowsTheMovingHandPose) {
  const model::ArmKinematics kin(model);
  auto give = [&](std::int64_t id, const Eigen::Vector3d& hand) {
    auto r = request(id, 0.0);
    r.task = msg::PlanTask::Give;
    r.goals.clear();
    r.target.position = {hand.x(), hand.y(), hand.z()};
    r.target.orientation = {1, 0, 0, 0};  // tool pointing down (x, y, z, w)
    msg::HumanFacts h;
    h.id = "h1";
    h.tracked = true;
    h.pelvis = {1.1, 0.2, 1.0};
    h.gaze = {-1, 0, 0};
    h.hands[1].position = {hand.x() + 0.1, hand.y(), hand.z()};
    r.humans = {h};
    r.human = "h1";
    return r;
  };
  const Eigen::Vector3d first(0.55, 0.15, 0.35), moved(0.55, -0.05, 0.40);
  requests.publish(give(1, first));
  step();
  ASSERT_EQ(results.size(), 1u);
  ASSERT_EQ(results[0].status, msg::PlanStatus::Ok) << results[0].reason;
  const auto end = [&](const msg::PlanResult& r) -> Eigen::Vector3d {
    return kin.tcp_pose(Eigen::Map<const model::JointVector>(r.trajectory.back().position.data())).translation();
  };
  EXPECT_LT((end(results[0]) - first).norm(), 2e-3);
  // The hand moved twice before the planner's next step: the newest pose wins.
  requests.publish(give(2, 0.5 * (first + moved)));
  requests.publish(give(3, moved));
  step();
  ASSERT_EQ(results.size(), 3u);
  const auto& last = results[1].request_id == 3 ? results[1] : results[2];
  const auto& superseded = results[1].request_id == 3 ? results[2] : results[1];
  EXPECT_EQ(superseded.request_id, 2);
  EXPECT_EQ(superseded.status, msg::PlanStatus::Cancelled);
  ASSERT_EQ(last.status, msg::PlanStatus::Ok) << last.reason;
  EXPECT_LT((end(last) - moved).norm(), 2e-3);
}

}  // namespace
}  // namespace heed::planner

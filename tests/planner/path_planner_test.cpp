// Path planning: collision-free results when densely re-checked, cost-space planning
// near a human keeps more clearance and lower cost than the cost-free planner, pose
// goals by IK, and each unsolvable request fails with its reason.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

#include "heed/planner/path_planner.hpp"
#include "planner_scene.hpp"

namespace heed::planner {
namespace {

using model::JointVector;
using namespace testing;

int seeds() {
  if (const char* s = std::getenv("HEED_TEST_COUNT")) return std::max(1, std::atoi(s) / 20);
  return 10;
}

class PathPlannerTest : public ::testing::Test {
 protected:
  model::RobotModel model = model::RobotModel::load_default();
  model::ArmKinematics kin{model};

  PathPlanner make(unsigned seed = 1) {
    PathPlannerOptions options;
    options.seed = seed;
    if (const char* t = std::getenv("HEED_TRRT_TEMP")) options.temperature = std::atof(t);
    if (const char* t = std::getenv("HEED_TRRT_FT")) options.frontier_threshold = std::atof(t);
    if (const char* t = std::getenv("HEED_TRRT_FR")) options.frontier_node_ratio = std::atof(t);
    if (const char* t = std::getenv("HEED_TRRT_VARIANT")) options.cost_planner = std::string(t) == "trrt" ? CostPlanner::TRRT : CostPlanner::BiTRRT;
    return PathPlanner(model, kin, options);
  }

  // Dense re-check with the configured margin only (no planning pad), every 0.002 rad.
  bool densely_valid(const PlanningScene& scene, const std::vector<JointVector>& path) {
    CollisionChecker recheck(model, kin, PathPlannerOptions{}.collision_margin);
    recheck.set_scene(scene);
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      if (!recheck.segment_valid(path[i], path[i + 1], 0.002)) return false;
    return !path.empty();
  }

  // Largest configuration cost along the path, sampled every 0.01 rad.
  double max_cost(PathPlanner& planner, const std::vector<JointVector>& path) {
    double worst = 0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const int n = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).cwiseAbs().maxCoeff() / 0.01)));
      for (int k = 0; k <= n; ++k)
        worst = std::max(worst, planner.configuration_cost(path[i] + (path[i + 1] - path[i]) * (double(k) / n)));
    }
    return worst;
  }

  // Minimum human clearance along the path, sampled every 0.01 rad.
  double min_human_clearance(PathPlanner& planner, const std::vector<JointVector>& path) {
    double best = 1e9;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const int n = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).cwiseAbs().maxCoeff() / 0.01)));
      for (int k = 0; k <= n; ++k)
        best = std::min(best, planner.collision().clearance(path[i] + (path[i + 1] - path[i]) * (double(k) / n), true));
    }
    return best;
  }
};

TEST_F(PathPlannerTest, SceneStartAndGoalAreValid) {
  auto planner = make();
  planner.set_scene(default_scene(true, true));
  EXPECT_TRUE(planner.collision().valid(side_posture(kin, 1.2)));
  EXPECT_TRUE(planner.collision().valid(side_posture(kin, -1.2)));
  EXPECT_TRUE(planner.human_in_interaction_space());
  // The straight sweep crosses the wall.
  EXPECT_FALSE(planner.collision().segment_valid(side_posture(kin, 1.2), side_posture(kin, -1.2), 0.02));
}

TEST_F(PathPlannerTest, EveryReturnedPathIsCollisionFreeWhenDenselyRechecked) {
  for (int s = 0; s < seeds(); ++s) {
    for (bool human : {false, true}) {
      auto planner = make(static_cast<unsigned>(s + 1));
      const auto scene = default_scene(human, true, s % 2 == 1);
      planner.set_scene(scene);
      PathQuery q;
      q.start = side_posture(kin, 1.2);
      q.goals = {side_posture(kin, -1.2)};
      const auto r = planner.plan(q);
      ASSERT_EQ(r.status, msg::PlanStatus::Ok) << "seed " << s << ": " << r.reason;
      EXPECT_EQ(r.cost_space, human);
      EXPECT_TRUE(densely_valid(scene, r.path)) << "seed " << s << " human " << human;
      EXPECT_TRUE(densely_valid(scene, r.raw_path)) << "seed " << s;
      EXPECT_EQ((r.path.front() - q.start).norm(), 0.0);
      EXPECT_LT((r.path.back() - q.goals[0]).norm(), 1e-9);
      EXPECT_LE(r.cost, r.raw_cost + 1e-9);
    }
  }
}

TEST_F(PathPlannerTest, CostSpacePlanningKeepsMoreClearanceAndLowerPeakCostThanTheCostFreePlanner) {
  double cost_aware_clearance = 0, cost_free_clearance = 0, cost_aware_cost = 0, cost_free_cost = 0;
  const int n = seeds();
  for (int s = 0; s < n; ++s) {
    auto planner = make(static_cast<unsigned>(s + 1));
    planner.set_scene(default_scene(true, true));
    PathQuery q;
    q.start = side_posture(kin, 1.2);
    q.goals = {side_posture(kin, -1.2)};
    const auto aware = planner.plan(q);
    q.use_cost = false;
    const auto blind = planner.plan(q);
    ASSERT_EQ(aware.status, msg::PlanStatus::Ok) << aware.reason;
    ASSERT_EQ(blind.status, msg::PlanStatus::Ok) << blind.reason;
    cost_aware_clearance += min_human_clearance(planner, aware.path) / n;
    cost_free_clearance += min_human_clearance(planner, blind.path) / n;
    cost_aware_cost += max_cost(planner, aware.path) / n;
    cost_free_cost += max_cost(planner, blind.path) / n;
  }
  std::printf("mean over %d seeds: human clearance %.3f m (cost space) vs %.3f m (cost-free); "
              "largest configuration cost on the path %.3f vs %.3f\n", n, cost_aware_clearance, cost_free_clearance,
              cost_aware_cost, cost_free_cost);
  EXPECT_LT(cost_aware_cost, cost_free_cost);
  EXPECT_GT(cost_aware_clearance, cost_free_clearance);
}

TEST_F(PathPlannerTest, SmoothingKeepsMostOfTheRawPathsHumanClearanceAndShortensIt) {
  double raw_clearance = 0, smooth_clearance = 0, raw_length = 0, smooth_length = 0;
  const int n = seeds();
  auto length = [](const std::vector<JointVector>& path) {
    double total = 0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) total += (path[i + 1] - path[i]).norm();
    return total;
  };
  for (int s = 0; s < n; ++s) {
    auto planner = make(static_cast<unsigned>(s + 1));
    planner.set_scene(default_scene(true, true));
    PathQuery q;
    q.start = side_posture(kin, 1.2);
    q.goals = {side_posture(kin, -1.2)};
    const auto r = planner.plan(q);
    ASSERT_EQ(r.status, msg::PlanStatus::Ok) << r.reason;
    raw_clearance += min_human_clearance(planner, r.raw_path) / n;
    smooth_clearance += min_human_clearance(planner, r.path) / n;
    raw_length += length(r.raw_path) / n;
    smooth_length += length(r.path) / n;
  }
  std::printf("mean over %d seeds: human clearance raw %.3f m, smoothed %.3f m; length raw %.2f, smoothed %.2f rad\n",
              n, raw_clearance, smooth_clearance, raw_length, smooth_length);
  EXPECT_GE(smooth_clearance, 0.9 * raw_clearance);
  EXPECT_LT(smooth_length, raw_length);
}

TEST_F(PathPlannerTest, APoseGoalIsSolvedByIk) {
  auto planner = make();
  planner.set_scene(default_scene(false, false));
  const JointVector goal = side_posture(kin, -0.6);
  PathQuery q;
  q.start = side_posture(kin, 0.6);
  q.goal_pose = kin.tcp_pose(goal);
  const auto r = planner.plan(q);
  ASSERT_EQ(r.status, msg::PlanStatus::Ok) << r.reason;
  EXPECT_LT((kin.tcp_pose(r.path.back()).translation() - q.goal_pose->translation()).norm(), 1e-3);
}

TEST_F(PathPlannerTest, AnyGoalOfAGoalSetIsAccepted) {
  auto planner = make();
  planner.set_scene(default_scene(false, true));
  PathQuery q;
  q.start = side_posture(kin, 1.2);
  q.goals = {side_posture(kin, -1.2), side_posture(kin, 0.9)};
  const auto r = planner.plan(q);
  ASSERT_EQ(r.status, msg::PlanStatus::Ok) << r.reason;
  EXPECT_EQ(r.goal_index, 1);  // the reachable one on the same side of the wall
  EXPECT_EQ(r.planner, "straight");
}

TEST_F(PathPlannerTest, UnsolvableRequestsFailWithTheirReason) {
  auto planner = make();
  auto scene = default_scene(false, true);
  planner.set_scene(scene);
  PathQuery q;
  q.start = side_posture(kin, 1.2);
  q.goals = {side_posture(kin, -1.2)};

  PathQuery in_table = q;
  in_table.start[1] = 2.0;  // A2 far forward: the arm dives into the table
  auto r = planner.plan(in_table);
  EXPECT_EQ(r.status, msg::PlanStatus::StartInCollision) << r.reason;

  PathQuery goal_in_table = q;
  goal_in_table.goals[0][1] = 2.0;
  r = planner.plan(goal_in_table);
  EXPECT_EQ(r.status, msg::PlanStatus::GoalInCollision) << r.reason;

  PathQuery unreachable = q;
  unreachable.goals.clear();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(3.0, 0.0, 0.5);
  unreachable.goal_pose = far;
  r = planner.plan(unreachable);
  EXPECT_EQ(r.status, msg::PlanStatus::NoIk) << r.reason;

  PathQuery no_time = q;
  no_time.timeout_s = 0.0;
  r = planner.plan(no_time);
  EXPECT_EQ(r.status, msg::PlanStatus::Timeout) << r.reason;

  PathQuery no_goal = q;
  no_goal.goals.clear();
  r = planner.plan(no_goal);
  EXPECT_EQ(r.status, msg::PlanStatus::InvalidRequest) << r.reason;
}

TEST_F(PathPlannerTest, AGoalInsideACageFailsWithinItsBudget) {
  auto planner = make();
  auto scene = default_scene(false, false);
  // A cage around the goal's tool: the goal itself is free but cannot be entered.
  const JointVector goal = side_posture(kin, -1.2);
  const Eigen::Vector3d tool = kin.tcp_pose(goal).translation();
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      Eigen::Vector3d centre = tool;
      centre[axis] += sign * 0.22;
      Eigen::Vector3d size = Eigen::Vector3d::Constant(0.46);
      size[axis] = 0.02;
      if (!(axis == 2 && sign > 0)) scene.fixtures.push_back(box("cage", centre, size));
    }
  planner.set_scene(scene);
  PathQuery q;
  q.start = side_posture(kin, 1.2);
  q.goals = {goal};
  q.timeout_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = planner.plan(q);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.status, msg::PlanStatus::Ok) << to_string(r.status) << ": " << r.reason;
  std::printf("caged goal: %s (%s) after %.3f s\n", to_string(r.status), r.reason.c_str(), elapsed);
  EXPECT_LT(elapsed, 1.0);
}

TEST_F(PathPlannerTest, ARaisedCancelFlagStopsPlanning) {
  auto planner = make();
  planner.set_scene(default_scene(true, true));
  PathQuery q;
  q.start = side_posture(kin, 1.2);
  q.goals = {side_posture(kin, -1.2)};
  std::atomic<bool> cancel{true};
  const auto r = planner.plan(q, &cancel);
  EXPECT_EQ(r.status, msg::PlanStatus::Cancelled) << r.reason;
}

}  // namespace
}  // namespace heed::planner

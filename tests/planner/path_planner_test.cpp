// Path planning: collision-free results when densely re-checked, cost-space planning
// near a human keeps more clearance and lower cost than the cost-free planner, pose
// goals by IK, and each unsolvable request fails with its reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

#include "heed/planner/path_planner.hpp"
#include "planner_scene.hpp"
#include "../lib/test_seed.hpp"

namespace heed::planner {
namespace {

using model::JointVector;
using namespace testing;

// HEED_TEST_COUNT counts cases as the other randomised tests do: 20 cases a planning seed.
int seeds() { return std::max(1, heed::test::count(200) / 20); }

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

  // Visibility of the tcp to `human` along the path: 1 − the mean θ/π between the
  // human's gaze and the direction to the tcp, sampled every 0.02 rad.
  double visibility(const HumanModel& human, const std::vector<JointVector>& path) const {
    double sum = 0;
    int count = 0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const int k_max = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).cwiseAbs().maxCoeff() / 0.02)));
      for (int k = 0; k < k_max; ++k) {
        const Eigen::Vector3d tcp = kin.tcp_pose(JointVector(path[i] + (path[i + 1] - path[i]) * (double(k) / k_max))).translation();
        const Eigen::Vector3d d = (tcp - human.head).normalized();
        sum += std::acos(std::clamp(d.dot(human.gaze.normalized()), -1.0, 1.0)) / M_PI;
        ++count;
      }
    }
    return 1.0 - sum / std::max(1, count);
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

TEST_F(PathPlannerTest, CostSpacePlanningKeepsMoreClearanceMoreVisibilityAndLowerPeakCostThanTheCostFreePlanner) {
  double cost_aware_clearance = 0, cost_free_clearance = 0, cost_aware_cost = 0, cost_free_cost = 0;
  double cost_aware_visible = 0, cost_free_visible = 0;
  const int n = seeds();
  const auto scene = default_scene(true, true);
  for (int s = 0; s < n; ++s) {
    auto planner = make(static_cast<unsigned>(s + 1));
    planner.set_scene(scene);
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
    cost_aware_visible += visibility(scene.humans.front(), aware.path) / n;
    cost_free_visible += visibility(scene.humans.front(), blind.path) / n;
  }
  std::printf("mean over %d seeds: human clearance %.3f m (cost space) vs %.3f m (cost-free); "
              "largest configuration cost on the path %.3f vs %.3f; tcp visibility %.3f vs %.3f\n", n,
              cost_aware_clearance, cost_free_clearance, cost_aware_cost, cost_free_cost, cost_aware_visible,
              cost_free_visible);
  EXPECT_LT(cost_aware_cost, cost_free_cost);
  EXPECT_GT(cost_aware_clearance, cost_free_clearance);
  EXPECT_GT(cost_aware_visible, cost_free_visible);
}

// The smoothing goal: the smoothed path keeps at least 90 % of the raw
// path's minimum human clearance and of its visibility (1 − the mean visibility cost
// θ/π of the tcp along the path), and is at most 1.5 × as long as RRTConnect's path
// shortened by OMPL (simplifyMax) on the same query. Means over the seeds.
TEST_F(PathPlannerTest, SmoothingKeepsTheRawPathsClearanceAndVisibilityAndIsNotMuchLongerThanRrtConnects) {
  double raw_clearance = 0, smooth_clearance = 0, raw_length = 0, smooth_length = 0, rrt_length = 0;
  double raw_visible = 0, smooth_visible = 0;
  const int n = seeds();
  auto length = [](const std::vector<JointVector>& path) {
    double total = 0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) total += (path[i + 1] - path[i]).norm();
    return total;
  };
  const auto scene = default_scene(true, true);
  const HumanModel& human = scene.humans.front();
  auto visible = [&](const std::vector<JointVector>& path) { return visibility(human, path); };
  for (int s = 0; s < n; ++s) {
    auto planner = make(static_cast<unsigned>(s + 1));
    planner.set_scene(scene);
    PathQuery q;
    q.start = side_posture(kin, 1.2);
    q.goals = {side_posture(kin, -1.2)};
    const auto r = planner.plan(q);
    ASSERT_EQ(r.status, msg::PlanStatus::Ok) << "seed " << s + 1 << ": " << r.reason;
    raw_clearance += min_human_clearance(planner, r.raw_path) / n;
    smooth_clearance += min_human_clearance(planner, r.path) / n;
    raw_visible += visible(r.raw_path) / n;
    smooth_visible += visible(r.path) / n;
    raw_length += length(r.raw_path) / n;
    smooth_length += length(r.path) / n;
    PathPlannerOptions reference;
    reference.seed = static_cast<unsigned>(s + 1);
    reference.ompl_defaults = true;
    reference.smoother = Smoother::Ompl;
    PathPlanner rrt(model, kin, reference);
    rrt.set_scene(scene);
    q.use_cost = false;
    const auto shortened = rrt.plan(q);
    ASSERT_EQ(shortened.status, msg::PlanStatus::Ok) << shortened.reason;
    rrt_length += length(shortened.path) / n;
  }
  std::printf("mean over %d seeds: human clearance raw %.3f m, smoothed %.3f m; visibility raw %.3f, smoothed %.3f; "
              "length raw %.2f, smoothed %.2f, RRTConnect + simplifyMax %.2f rad\n",
              n, raw_clearance, smooth_clearance, raw_visible, smooth_visible, raw_length, smooth_length, rrt_length);
  EXPECT_GE(smooth_clearance, 0.9 * raw_clearance);
  EXPECT_GE(smooth_visible, 0.9 * raw_visible);
  EXPECT_LE(smooth_length, 1.5 * rrt_length);
  EXPECT_LT(smooth_length, raw_length);
}

TEST_F(PathPlannerTest, ATinyBudgetTimesOutWithItsReason) {
  auto planner = make();
  planner.set_scene(default_scene(true, true));
  PathQuery q;
  q.start = side_posture(kin, 1.2);
  q.goals = {side_posture(kin, -1.2)};
  q.timeout_s = 1e-4;
  const auto r = planner.plan(q);
  EXPECT_EQ(r.status, msg::PlanStatus::Timeout) << r.reason;
  EXPECT_FALSE(r.reason.empty());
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

// A start in collision is left along the way out of contact, never by a jump: every
// step of the way out at most planner.escape.step_rad (max-norm) and each reducing the
// penetration, the last point free, the rest of the path collision-free.
TEST_F(PathPlannerTest, StartInCollisionIsLeftAlongTheWayOutOfContact) {
  PathPlannerOptions options;
  auto planner = PathPlanner(model, kin, options);
  const auto scene = default_scene(false, false);
  planner.set_scene(scene);
  // Above the table, tool down; then A2 and A4 pushed until the hand is a few
  // centimetres into the table top.
  PathQuery q;
  q.start = kin.rest_posture();
  CollisionChecker& checker = planner.collision();
  int pushes = 0;
  while (checker.penetration(q.start) < 0.02 && pushes < 200) {
    q.start[1] += 0.01;
    q.start[3] -= 0.01;
    ++pushes;
  }
  ASSERT_GE(checker.penetration(q.start), 0.02) << "the start must be in the table";
  ASSERT_LT(checker.penetration(q.start), 0.2);
  q.goals = {side_posture(kin, 0.6)};
  const auto r = planner.plan(q);
  ASSERT_EQ(r.status, msg::PlanStatus::Ok) << r.reason;
  ASSERT_GT(r.escape, 0);
  EXPECT_GT(r.start_penetration, 0.02);
  double previous = checker.penetration(r.path[0]);
  for (int i = 1; i <= r.escape; ++i) {
    const double jump = (r.path[static_cast<std::size_t>(i)] - r.path[static_cast<std::size_t>(i - 1)]).cwiseAbs().maxCoeff();
    EXPECT_LE(jump, 0.02 + 1e-9) << "step " << i << " of the way out is a jump of " << jump << " rad";
    const double depth = checker.penetration(r.path[static_cast<std::size_t>(i)]);
    EXPECT_LT(depth, previous) << "step " << i << " does not reduce the penetration";
    previous = depth;
  }
  EXPECT_TRUE(checker.valid(r.path[static_cast<std::size_t>(r.escape)])) << "the way out ends free";
  const std::vector<JointVector> rest(r.path.begin() + r.escape, r.path.end());
  EXPECT_TRUE(densely_valid(scene, rest));
  // Fewer steps than the way out needs: the start counts as stuck.
  PathPlannerOptions short_of = options;
  short_of.escape_max_steps = r.escape - 1;
  PathPlanner stuck(model, kin, short_of);
  stuck.set_scene(scene);
  const auto s = stuck.plan(q);
  EXPECT_EQ(s.status, msg::PlanStatus::StartInCollision) << s.reason;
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
  {
    // Too deep to leave within one step of the way out (planner.escape.max_steps).
    PathPlannerOptions options;
    options.escape_max_steps = 1;
    PathPlanner stuck(model, kin, options);
    stuck.set_scene(scene);
    const auto r = stuck.plan(in_table);
    EXPECT_EQ(r.status, msg::PlanStatus::StartInCollision) << r.reason;
  }
  PathResult r;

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
  // A cage around the goal's tool. (Its wall toward the base passes within 6 mm of
  // link 4, inside the margin: the goal is refused as colliding; before the checker
  // measured exact distances it was taken as free and planning ran into the budget.
  // ATinyBudgetTimesOutWithItsReason covers the Timeout.)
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

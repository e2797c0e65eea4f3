// Reachability (SPEC §2.3): the comfort terms, the human GIK-based and robot IK-based
// costs, the grids built from them and their files (stale or corrupt: rebuilt or
// refused, with a message).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include <gtest/gtest.h>

#include "heed/core/config.hpp"
#include "heed/core/human_model.hpp"
#include "heed/perception/comfort.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/human_view.hpp"

namespace hp = heed::perception;
using Eigen::Vector3d;

namespace {

// A coarse, quick configuration with its own cache directory.
heed::config::Config test_config(const std::string& cache) {
  auto c = heed::config::Config::load_default();
  EXPECT_TRUE(c.set("costmap.grid.resolution_m=0.1").ok());
  EXPECT_TRUE(c.set("costmap.grid.cache_dir=" + cache).ok());
  return c;
}

std::string temp_dir(const char* name) {
  const auto dir = std::filesystem::temp_directory_path() / ("heed_reach_test_" + std::to_string(::getpid()) + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

// One load of the costmaps shared by the tests that only read them.
const hp::Costmaps& shared_maps() {
  static std::unique_ptr<hp::Costmaps> maps = [] {
    hp::LoadOptions o;
    o.write_files = false;
    auto loaded = hp::Costmaps::load(test_config(temp_dir("shared")), o);
    EXPECT_TRUE(loaded.costmaps) << loaded.message;
    return std::move(loaded.costmaps);
  }();
  return *maps;
}

}  // namespace

TEST(JointLimitPenalty, ZeroAtMidRangeOneAtALimit) {
  const double lower[] = {-1.0}, upper[] = {3.0};
  const double mid[] = {1.0}, at_lower[] = {-1.0}, at_upper[] = {3.0}, quarter[] = {0.0};
  EXPECT_DOUBLE_EQ(hp::joint_limit_penalty(mid, lower, upper), 0.0);
  EXPECT_DOUBLE_EQ(hp::joint_limit_penalty(at_lower, lower, upper), 1.0);
  EXPECT_DOUBLE_EQ(hp::joint_limit_penalty(at_upper, lower, upper), 1.0);
  // Half way from mid-range to the limit: d/h = 0.5, (1 − 0.5)² = 0.25.
  EXPECT_DOUBLE_EQ(hp::joint_limit_penalty(quarter, lower, upper), 0.25);
  const double gamma[] = {3.0};
  EXPECT_DOUBLE_EQ(hp::joint_limit_penalty(at_upper, lower, upper, gamma), 3.0);
}

TEST(DisplacementAndPotential, MatchHandComputedValues) {
  const double q[] = {0.5, -1.0}, rest[] = {0.0, 0.0}, w[] = {2.0, 1.0};
  EXPECT_DOUBLE_EQ(hp::displacement_cost(q, rest, w), 2 * 0.25 + 1.0);
  const double m[] = {2.0}, dz[] = {0.1};
  EXPECT_NEAR(hp::potential_cost(m, dz), std::pow(2.0 * 9.81 * 0.1, 2), 1e-12);
}

TEST(HumanReach, LowAtTheRestHandAndInFrontOfTheShoulderOneFarAway) {
  const hp::Costmaps& maps = shared_maps();
  const heed::model::HumanModel human;
  const auto frames = human.compute(human.rest_posture());
  const hp::ShoulderFrame right{frames[heed::model::HumanJoint::RightShoulder], 0.0};
  const Vector3d rest_hand = frames[heed::model::HumanJoint::RightHand];
  const double at_rest = maps.human_reach_cost(right, 1, rest_hand);
  const double in_front = maps.human_reach_cost(right, 1, right.shoulder + Vector3d(0.4, 0.0, -0.2));
  const double far_away = maps.human_reach_cost(right, 1, right.shoulder + Vector3d(2.0, 0.0, 0.0));
  const double beyond_the_arm = maps.human_reach_cost(right, 1, right.shoulder + Vector3d(0.0, -0.95, 0.6));
  std::printf("rest hand %.3f, in front %.3f, far %.3f, beyond %.3f\n", at_rest, in_front, far_away, beyond_the_arm);
  EXPECT_LT(at_rest, 0.1);
  EXPECT_LT(in_front, 0.3);
  EXPECT_GT(in_front, at_rest);
  EXPECT_DOUBLE_EQ(far_away, 1.0);
  EXPECT_DOUBLE_EQ(beyond_the_arm, 1.0);
}

TEST(HumanReach, LeftArmIsTheMirrorOfTheRight) {
  const hp::Costmaps& maps = shared_maps();
  // A body at the origin with heading 0.3 rad; shoulders 0.19 m either side.
  const double yaw = 0.3, c = std::cos(yaw), s = std::sin(yaw);
  auto world = [&](const Vector3d& body) {
    return Vector3d(c * body.x() - s * body.y(), s * body.x() + c * body.y(), body.z());
  };
  const hp::ShoulderFrame right{world({0, -0.19, 1.4}), yaw}, left{world({0, 0.19, 1.4}), yaw};
  // A point and its mirror image through the body's sagittal plane.
  const Vector3d p = world({0.45, -0.1, 1.2}), mirrored = world({0.45, 0.1, 1.2});
  EXPECT_NEAR(maps.human_reach_cost(right, 1, p), maps.human_reach_cost(left, 0, mirrored), 1e-9);
}

TEST(RobotReach, LowInFrontOfTheRobotOneFarAway) {
  const hp::Costmaps& maps = shared_maps();
  const Vector3d rest_tcp = maps.kinematics().tcp_pose(maps.kinematics().rest_posture()).translation();
  const double at_rest = maps.robot_reach_cost(rest_tcp);
  const double table = maps.robot_reach_cost({0.5, 0.1, 0.2});
  const double far_away = maps.robot_reach_cost({1.5, 0.0, 0.3});
  std::printf("rest tcp %.3f, table %.3f, far %.3f\n", at_rest, table, far_away);
  EXPECT_LT(at_rest, 0.15);
  EXPECT_LT(table, 0.5);
  EXPECT_DOUBLE_EQ(far_away, 1.0);
}

TEST(ReachGrid, LookupEqualsTheDirectComputationAtGridPoints) {
  const hp::Costmaps& maps = shared_maps();
  const unsigned seed = 5;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  for (const auto* pair : {&maps.robot_reach(), &maps.human_reach()}) {
    const hp::ReachGrid& grid = *pair;
    const hp::ReachSampler& sampler = pair == &maps.robot_reach() ? maps.robot_reach_sampler() : maps.human_reach_sampler();
    const auto& s = grid.grid.spec();
    std::uniform_int_distribution<int> ui(0, s.size[0] - 1), uj(0, s.size[1] - 1), uk(0, s.size[2] - 1);
    int checked = 0;
    for (int n = 0; n < 4000 && checked < 150; ++n) {
      const int i = ui(random), j = uj(random), k = uk(random);
      const Vector3d p = s.node(i, j, k);
      if (p.norm() > sampler.reach_bound()) continue;
      ++checked;
      ASSERT_NEAR(grid.lookup(p), grid.normalise(sampler.sample(p)), 1e-6) << "seed " << seed << " at " << p.transpose();
    }
    EXPECT_GT(checked, 100);
  }
}

TEST(ReachGrid, InterpolatesBetweenGridPoints) {
  const hp::ReachGrid& grid = shared_maps().robot_reach();
  const auto& s = grid.grid.spec();
  // Half way between two reachable neighbours the lookup is their mean.
  for (int i = s.size[0] / 2; i + 1 < s.size[0]; ++i) {
    const float a = grid.grid.at(i, s.size[1] / 2, s.size[2] / 2 + 2), b = grid.grid.at(i + 1, s.size[1] / 2, s.size[2] / 2 + 2);
    if (a >= 1.0f || b >= 1.0f) continue;
    const Vector3d mid = 0.5 * (s.node(i, s.size[1] / 2, s.size[2] / 2 + 2) + s.node(i + 1, s.size[1] / 2, s.size[2] / 2 + 2));
    EXPECT_NEAR(grid.lookup(mid), 0.5 * (a + b), 1e-6);
    return;
  }
  FAIL() << "no two reachable neighbours found";
}

TEST(HumanReach, GikPosturesStayWithinTheJointLimits) {
  const heed::model::HumanModel human;
  const unsigned seed = 9;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int n = 0; n < 300; ++n) {
    const auto r = human.reach(heed::model::Side::Right, Vector3d(u(random), u(random) - 0.2, u(random) + 0.45));
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(r.arm[i], human.arm_lower()[i] - 1e-9) << "seed " << seed;
      ASSERT_LE(r.arm[i], human.arm_upper()[i] + 1e-9) << "seed " << seed;
    }
    for (int i = 0; i < 3; ++i) {
      ASSERT_GE(r.torso[i], human.torso_lower()[i] - 1e-9);
      ASSERT_LE(r.torso[i], human.torso_upper()[i] + 1e-9);
    }
  }
}

TEST(CostmapFiles, AreBuiltWhenMissingThenLoaded) {
  const auto dir = temp_dir("files");
  auto cfg = test_config(dir);
  ASSERT_TRUE(cfg.set("costmap.grid.resolution_m=0.2").ok());
  auto first = hp::Costmaps::load(cfg, {});
  ASSERT_TRUE(first.costmaps) << first.message;
  EXPECT_NE(first.message.find("no such costmap file"), std::string::npos) << first.message;
  EXPECT_NE(first.message.find("built robot_reach"), std::string::npos) << first.message;
  auto second = hp::Costmaps::load(cfg, {});
  ASSERT_TRUE(second.costmaps) << second.message;
  EXPECT_NE(second.message.find("loaded"), std::string::npos);
  EXPECT_EQ(second.message.find("built"), std::string::npos) << second.message;
  std::filesystem::remove_all(dir);
}

TEST(CostmapFiles, StaleFileIsRebuiltWithAMessageOrRefused) {
  const auto dir = temp_dir("stale");
  auto cfg = test_config(dir);
  ASSERT_TRUE(cfg.set("costmap.grid.resolution_m=0.2").ok());
  ASSERT_TRUE(hp::Costmaps::load(cfg, {}).costmaps);
  ASSERT_TRUE(cfg.set("costmap.reach.w_limits=2.0").ok());
  hp::LoadOptions refuse;
  refuse.policy = hp::LoadPolicy::Refuse;
  auto refused = hp::Costmaps::load(cfg, refuse);
  EXPECT_FALSE(refused.costmaps);
  EXPECT_NE(refused.message.find("stale"), std::string::npos) << refused.message;
  EXPECT_NE(refused.message.find("w_limits=1"), std::string::npos) << refused.message;
  EXPECT_NE(refused.message.find("refusing"), std::string::npos) << refused.message;
  auto rebuilt = hp::Costmaps::load(cfg, {});
  ASSERT_TRUE(rebuilt.costmaps) << rebuilt.message;
  EXPECT_NE(rebuilt.message.find("stale"), std::string::npos) << rebuilt.message;
  EXPECT_NE(rebuilt.message.find("rebuilding"), std::string::npos) << rebuilt.message;
  std::filesystem::remove_all(dir);
}

TEST(CostmapFiles, CorruptFileIsRebuiltWithAMessageOrRefused) {
  const auto dir = temp_dir("corrupt");
  auto cfg = test_config(dir);
  ASSERT_TRUE(cfg.set("costmap.grid.resolution_m=0.2").ok());
  ASSERT_TRUE(hp::Costmaps::load(cfg, {}).costmaps);
  const auto file = std::filesystem::path(dir) / "human_reach.grid";
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-100, std::ios::end);
    f.put('\x55');
  }
  hp::LoadOptions refuse;
  refuse.policy = hp::LoadPolicy::Refuse;
  auto refused = hp::Costmaps::load(cfg, refuse);
  EXPECT_FALSE(refused.costmaps);
  EXPECT_NE(refused.message.find("corrupt"), std::string::npos) << refused.message;
  auto rebuilt = hp::Costmaps::load(cfg, {});
  ASSERT_TRUE(rebuilt.costmaps) << rebuilt.message;
  EXPECT_NE(rebuilt.message.find("corrupt"), std::string::npos) << rebuilt.message;
  EXPECT_NE(rebuilt.message.find("built human_reach"), std::string::npos) << rebuilt.message;
  std::filesystem::remove_all(dir);
}

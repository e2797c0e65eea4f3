// The configuration cost of SPEC §2.4 (Eq. 19).
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "heed/core/config.hpp"
#include "heed/core/human_model.hpp"
#include "heed/perception/configuration_cost.hpp"

namespace hp = heed::perception;
using Eigen::Vector3d;

namespace {

const hp::Costmaps& maps() {
  static std::unique_ptr<hp::Costmaps> m = [] {
    auto c = heed::config::Config::load_default();
    EXPECT_TRUE(c.set("costmap.grid.resolution_m=0.2").ok());
    EXPECT_TRUE(c.set("costmap.grid.cache_dir=" + (std::filesystem::temp_directory_path() / "heed_cost_test").string()).ok());
    hp::LoadOptions o;
    o.write_files = false;
    auto loaded = hp::Costmaps::load(c, o);
    EXPECT_TRUE(loaded.costmaps) << loaded.message;
    return std::move(loaded.costmaps);
  }();
  return *m;
}

hp::HumanView human_at(double x, double y, double yaw) {
  static const heed::model::HumanModel model;
  const auto frames = model.compute(model.rest_posture({x, y, 0}, yaw));
  heed::msg::HumanSkeleton s;
  s.id = "h";
  s.tracked = true;
  s.joints = heed::model::HumanModel::joints_message(frames);
  s.gaze = heed::geometry::to_msg(frames.gaze);
  hp::HumanView v;
  hp::view_from_skeleton(s, v);
  return v;
}

}  // namespace

TEST(ConfigurationCost, IsZeroWithoutHumans) {
  const hp::ConfigurationCost cost(maps(), {});
  EXPECT_EQ(cost.cost(maps().kinematics().rest_posture(), {}), 0.0);
}

TEST(ConfigurationCost, PointCostsMatchTheirCostmaps) {
  const hp::ConfigurationCost cost(maps(), {});
  const hp::HumanView h = human_at(1.0, 0.0, M_PI);  // facing the robot
  // On the human: closeness 1. Straight ahead of the eyes: visibility 0.
  EXPECT_DOUBLE_EQ(cost.point_costs(h, h.pelvis).distance, 1.0);
  EXPECT_NEAR(cost.point_costs(h, h.eyes + h.gaze).visibility, 0.0, 1e-9);
  EXPECT_NEAR(cost.point_costs(h, h.eyes - h.gaze).visibility, 1.0, 1e-9);
  // 3 m away: closeness 0, out of reach.
  const auto far = cost.point_costs(h, h.pelvis + Vector3d(0, 3, 0));
  EXPECT_DOUBLE_EQ(far.distance, 0.0);
  EXPECT_DOUBLE_EQ(far.reach, 1.0);
}

TEST(ConfigurationCost, IsTheWeightedSumOverInterestPoints) {
  hp::ConfigurationCostWeights w;
  w.distance = 2.0;
  w.visibility = 0.5;
  w.reach = 0.25;
  const hp::ConfigurationCost cost(maps(), w);
  const hp::HumanView h = human_at(0.9, 0.3, M_PI);
  const auto q = maps().kinematics().rest_posture();
  double expected = 0.0;
  for (const auto& p : cost.interest_points(q)) {
    const auto c = cost.point_costs(h, p);
    expected += 2.0 * c.distance + 0.5 * c.visibility + 0.25 * c.reach;
  }
  EXPECT_NEAR(cost.cost(q, std::span<const hp::HumanView>(&h, 1)), expected, 1e-12);
  // The tcp is the last interest point.
  EXPECT_NEAR((cost.interest_points(q).back() - maps().kinematics().tcp_pose(q).translation()).norm(), 0.0, 1e-12);
}

TEST(ConfigurationCost, IsHigherWhenTheHumanIsCloseAndLookingAway) {
  const hp::ConfigurationCost cost(maps(), {});
  const auto q = maps().kinematics().rest_posture();
  const hp::HumanView near_facing = human_at(0.9, 0.0, M_PI);
  const hp::HumanView near_away = human_at(0.9, 0.0, 0.0);
  const hp::HumanView far_facing = human_at(2.5, 0.0, M_PI);
  auto c = [&](const hp::HumanView& h) { return cost.cost(q, std::span<const hp::HumanView>(&h, 1)); };
  EXPECT_GT(c(near_facing), c(far_facing));
  EXPECT_GT(c(near_away), c(near_facing));
}

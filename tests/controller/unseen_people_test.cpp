// The people the cameras do not see (unseen_people.hpp): a lost person's region grows
// at the unseen speed from their last pelvis, less what the cameras and the scanner
// see free; scanner returns that are neither a fixture nor a tracked person's legs are
// someone; each is a column of the unseen reach, its exact distance to the arm.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "heed/controller/unseen_people.hpp"
#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"

namespace heed::controller {
namespace {

class UnseenPeopleTest : public ::testing::Test {
 protected:
  model::RobotModel robot = model::RobotModel::load_default();
  model::ArmKinematics kinematics{robot};
  UnseenParameters params = UnseenParameters::from_config(config::Config::load_default());
  model::JointVector q = kinematics.rest_posture();
  Eigen::Vector3d tcp = kinematics.tcp_pose(q).translation();

  std::vector<UnseenSource> update(UnseenPeople& u, double now_s, const msg::SpatialFacts& facts) {
    std::vector<UnseenSource> out;
    u.update(now_s, facts, q, nullptr, Eigen::Vector3d::Zero(), tcp, out);
    return out;
  }

  // One person, lost at t = 1 s at (x, y).
  static msg::SpatialFacts lost_at(double x, double y) {
    msg::SpatialFacts f;
    msg::HumanFacts h;
    h.id = "carol";
    h.tracked = false;
    h.last_seen_ns = 1'000'000'000;
    h.pelvis = {x, y, 0.2};
    f.humans.push_back(h);
    return f;
  }

  // A scan from the origin of the scan plane with nothing in range but `returns`
  // (bearing rad, range m).
  msg::SafetyScan scan_with(double stamp_s, std::vector<std::pair<double, double>> returns) const {
    msg::SafetyScan s;
    s.stamp_ns = static_cast<std::int64_t>(stamp_s * 1e9);
    s.origin = {0.0, 0.0, params.floor_z + 0.3};
    const int n = 720;
    s.angle_min = -M_PI;
    s.angle_increment = 2 * M_PI / n;
    s.range_max = 8.0;
    s.ranges.assign(n, s.range_max);
    for (const auto& [bearing, range] : returns) {
      int i = static_cast<int>(std::lround((bearing - s.angle_min) / s.angle_increment)) % n;
      if (i < 0) i += n;
      for (int k = -2; k <= 2; ++k) s.ranges[static_cast<std::size_t>((i + k + n) % n)] = range;
    }
    return s;
  }

  // The exact separation of a column of `radius` at (x, y) from the arm at q.
  double column_separation(double x, double y, double radius) {
    perception::BodyDistance body(robot, kinematics);
    const geometry::Capsule c{Eigen::Vector3d(x, y, params.floor_z), Eigen::Vector3d(x, y, params.floor_z + params.body_height_m),
                              radius};
    return body.distance(q, std::span(&c, 1)).distance;
  }
};

TEST_F(UnseenPeopleTest, ALostPersonsRegionGrowsAtTheUnseenSpeedFromTheLastPelvis) {
  UnseenPeople unseen(robot, kinematics, params);
  // Lost 3 m behind the robot (outside the cameras' cone), no scanner.
  const auto facts = lost_at(-3.0, 0.0);
  const auto at_loss = update(unseen, 1.0, facts);
  ASSERT_EQ(at_loss.size(), 1u);
  EXPECT_EQ(at_loss[0].kind, UnseenSource::Kind::Lost);
  EXPECT_EQ(at_loss[0].id, "carol");
  EXPECT_NEAR(at_loss[0].separation_m, column_separation(-3.0, 0.0, params.reach_m + params.sample_step_m), 1e-9);
  const auto later = update(unseen, 1.5, facts);
  ASSERT_EQ(later.size(), 1u);
  const double shrink = at_loss[0].separation_m - later[0].separation_m;
  std::printf("separation %.3f m at the loss, %.3f m 0.5 s later (shrunk %.3f m)\n", at_loss[0].separation_m,
              later[0].separation_m, shrink);
  // 0.5 s at 1.6 m/s, within the ring spacing.
  EXPECT_NEAR(shrink, 0.5 * params.speed_mps, 0.1);
  // Long enough and the region reaches the arm.
  EXPECT_DOUBLE_EQ(update(unseen, 5.0, facts).at(0).separation_m, 0.0);
  // A tracked person is no unseen one; nor is a person with no measurement.
  auto tracked = facts;
  tracked.humans[0].tracked = true;
  EXPECT_TRUE(update(unseen, 1.5, tracked).empty());
  auto never = facts;
  never.humans[0].last_seen_ns = 0;
  EXPECT_TRUE(update(unseen, 1.5, never).empty());
}

TEST_F(UnseenPeopleTest, WhatTheCameraOrTheScannerSeesFreeIsOutOfTheRegion) {
  UnseenPeople unseen(robot, kinematics, params);
  // Lost 2.5 m in front, inside the camera's cone: wherever they walked from there,
  // the tracker would have seen them; nothing unseen, however long ago.
  const auto facts = lost_at(2.5, 0.0);
  EXPECT_TRUE(update(unseen, 2.0, facts).empty());
  EXPECT_TRUE(update(unseen, 6.0, facts).empty());
  // Lost just outside the cone, beside the robot: they may be anywhere outside it that
  // they could have walked to; inside it they would be seen.
  const auto beside = lost_at(0.0, 1.3);
  const auto out = update(unseen, 2.0, beside);
  ASSERT_EQ(out.size(), 1u);
  const Eigen::Vector3d where = out[0].body.a;
  std::printf("lost beside the robot 1 s ago: stands for them at (%.2f, %.2f), separation %.3f m\n", where.x(),
              where.y(), out[0].separation_m);
  EXPECT_FALSE(perception::in_field_of_view(params.camera, params.camera_fov_deg, params.camera_range_m, where));
  EXPECT_LE((where.head<2>() - Eigen::Vector2d(0.0, 1.3)).norm(), params.speed_mps * 1.0 * 1.09 + 0.2);
  // Lost behind the robot, but the scanner sees free space all around: nobody there.
  const auto behind = lost_at(-2.0, 0.0);
  unseen.on_scan(scan_with(1.45, {}));
  EXPECT_TRUE(update(unseen, 1.5, behind).empty());
  // Their legs return two beams either side of the one through their pelvis, which
  // passes between the legs: still not free there.
  unseen.on_scan(scan_with(1.45, {{M_PI - 0.045, 1.94}, {M_PI + 0.045, 1.94}}));
  const auto between_legs = update(unseen, 1.5, behind);
  ASSERT_EQ(between_legs.size(), 3u);  // the lost region, and each leg's returns as someone
  EXPECT_EQ(between_legs[0].kind, UnseenSource::Kind::Lost);
  EXPECT_NEAR(between_legs[0].body.a.x(), -2.0, 0.8 + 0.1);
  // A stale scan sees nothing.
  EXPECT_FALSE(update(unseen, 1.45 + params.scan_timeout_s + 0.01, behind).empty());
}

TEST_F(UnseenPeopleTest, AScannerReturnNobodyAccountsForIsSomeone) {
  UnseenPeople unseen(robot, kinematics, params);
  msg::SpatialFacts facts;
  // A return 1.5 m behind the robot (bearing π).
  unseen.on_scan(scan_with(0.0, {{M_PI, 1.5}}));
  const auto out = update(unseen, 0.05, facts);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, UnseenSource::Kind::Scan);
  const double sep = column_separation(-1.5, 0.0, params.reach_m);
  std::printf("a return 1.5 m behind: separation %.3f m (a column of the reach there: %.3f m)\n", out[0].separation_m,
              sep);
  // Five beams at 0.5° on a 1.5 m arc: the cluster's own radius is under 3 cm.
  EXPECT_NEAR(out[0].separation_m, sep, 0.03);
  EXPECT_LE(out[0].separation_m, sep);
  // The same return at a tracked person's pelvis is that person's legs.
  msg::HumanFacts tracked;
  tracked.id = "dan";
  tracked.tracked = true;
  tracked.pelvis = {-1.5 + 0.9 * params.association_m, 0.0, 0.2};
  facts.humans.push_back(tracked);
  EXPECT_TRUE(update(unseen, 0.05, facts).empty());
  facts.humans[0].pelvis = {-1.5 + 1.1 * params.association_m, 0.0, 0.2};
  EXPECT_EQ(update(unseen, 0.05, facts).size(), 1u);
  // On a fixture of the cell map it is the fixture.
  facts.humans.clear();
  msg::FixtureFacts cabinet;
  cabinet.id = "cabinet";
  cabinet.kind = "wall";
  cabinet.pose.position = {-1.7, 0.0, params.floor_z + 0.5};
  cabinet.size = {0.4, 0.6, 1.0};
  facts.fixtures.push_back(cabinet);
  EXPECT_TRUE(update(unseen, 0.05, facts).empty());
  // Two returns far apart are two people.
  facts.fixtures.clear();
  unseen.on_scan(scan_with(0.0, {{M_PI, 1.5}, {M_PI / 2, 2.0}}));
  EXPECT_EQ(update(unseen, 0.05, facts).size(), 2u);
  // Switched off, nobody unseen.
  params.enabled = false;
  UnseenPeople off(robot, kinematics, params);
  off.on_scan(scan_with(0.0, {{M_PI, 1.5}}));
  EXPECT_TRUE(update(off, 0.05, lost_at(-3.0, 0.0)).empty());
}

}  // namespace
}  // namespace heed::controller

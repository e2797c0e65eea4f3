// c_dist(h, r) with FCL: against the analytic capsule–capsule distance, against a
// brute-force bound from sampled surface points, and culling against all pairs.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "heed/core/human_model.hpp"
#include "heed/perception/body_distance.hpp"

namespace hp = heed::perception;
using Eigen::Vector3d;

TEST(BodyDistance, CapsuleCapsuleMatchesTheAnalyticDistance) {
  // Parallel capsules 1 m apart, radii 0.1 and 0.2: 0.7 m between surfaces.
  EXPECT_NEAR(hp::capsule_capsule_distance_fcl({{0, 0, 0}, {0, 0, 1}, 0.1}, {{1, 0, 0}, {1, 0, 1}, 0.2}), 0.7, 1e-6);
  // Crossed capsules: segments 0.5 m apart at their closest points.
  EXPECT_NEAR(hp::capsule_capsule_distance_fcl({{-1, 0, 0}, {1, 0, 0}, 0.05}, {{0, -1, 0.5}, {0, 1, 0.5}, 0.05}), 0.4, 1e-6);
  // End to end along one line.
  EXPECT_NEAR(hp::capsule_capsule_distance_fcl({{0, 0, 0}, {0, 0, 1}, 0.1}, {{0, 0, 2}, {0, 0, 3}, 0.1}), 0.8, 1e-6);
  // Random pairs against segment–segment distance minus the radii.
  const unsigned seed = 31;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-1, 1), r(0.02, 0.2);
  for (int n = 0; n < 500; ++n) {
    const hp::Capsule a{{u(random), u(random), u(random)}, {u(random), u(random), u(random)}, r(random)};
    const hp::Capsule b{{u(random) + 2, u(random), u(random)}, {u(random) + 2, u(random), u(random)}, r(random)};
    const double exact = std::max(0.0, heed::geometry::closest_points_between_segments(a.a, a.b, b.a, b.b).distance - a.radius - b.radius);
    ASSERT_NEAR(hp::capsule_capsule_distance_fcl(a, b), exact, 1e-4) << "seed " << seed << " pair " << n;
  }
}

namespace {

struct Fixture {
  heed::model::RobotModel model = heed::model::RobotModel::load_default();
  heed::model::ArmKinematics kin{model};
  heed::model::HumanModel human;
  std::vector<hp::Capsule> body(const Vector3d& ground, double yaw) const {
    const auto f = human.compute(human.rest_posture(ground, yaw));
    return {f.capsules.begin(), f.capsules.end()};
  }
};

// An upper bound of the true distance from points sampled on the robot's primitive
// surfaces: the distance of each sample to the nearest capsule, minus nothing (samples
// lie on the surface, so min over samples >= the exact distance, and close to it).
double sampled_upper_bound(const Fixture& f, const heed::model::JointVector& q, const std::vector<hp::Capsule>& body) {
  heed::model::ArmFrames frames;
  f.kin.frames(q, frames);
  double best = 1e9;
  std::mt19937 random(3);
  std::normal_distribution<double> n(0, 1);
  for (int l = 0; l < static_cast<int>(f.model.links().size()); ++l) {
    const Eigen::Isometry3d link = f.kin.link_pose(frames, l);
    for (const auto& c : f.model.link(l).collisions) {
      const Eigen::Isometry3d pose = link * c.pose;
      for (int s = 0; s < 4000; ++s) {
        Vector3d local;
        if (c.type == heed::model::ShapeType::Sphere) {
          local = Vector3d(n(random), n(random), n(random)).normalized() * c.size.x();
        } else if (c.type == heed::model::ShapeType::Cylinder) {
          const double t = std::uniform_real_distribution<double>(0, 2 * M_PI)(random);
          const double z = std::uniform_real_distribution<double>(-0.5, 0.5)(random) * c.size.z();
          local = Vector3d(c.size.x() * std::cos(t), c.size.x() * std::sin(t), z);
        } else {
          local = Vector3d(std::uniform_real_distribution<double>(-0.5, 0.5)(random) * c.size.x(),
                           std::uniform_real_distribution<double>(-0.5, 0.5)(random) * c.size.y(),
                           std::uniform_real_distribution<double>(-0.5, 0.5)(random) * c.size.z());
          const int face = s % 3;
          local[face] = (s % 2 ? 0.5 : -0.5) * c.size[face];
        }
        const Vector3d p = pose * local;
        for (const auto& cap : body) best = std::min(best, std::max(0.0, heed::geometry::signed_distance(cap, p)));
      }
    }
  }
  return best;
}

}  // namespace

TEST(BodyDistance, AgreesWithABruteForcePointSamplingBound) {
  Fixture f;
  hp::BodyDistance distance(f.model, f.kin);
  ASSERT_GT(distance.robot_shape_count(), 10);
  const unsigned seed = 17;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> x(0.5, 1.2), y(-0.6, 0.6), yaw(-3.14, 3.14), dq(-0.8, 0.8);
  for (int n = 0; n < 8; ++n) {
    heed::model::JointVector q = f.kin.rest_posture();
    for (int i = 0; i < 7; ++i) q[i] += dq(random);
    q = f.kin.clamp(q);
    const auto body = f.body({x(random), y(random), 0}, yaw(random));
    const auto r = distance.distance(q, body);
    const double bound = sampled_upper_bound(f, q, body);
    std::printf("case %d: fcl %.4f m, sampled %.4f m, %d narrow-phase queries\n", n, r.distance, bound, r.narrow_phase_queries);
    // The samples are on the surface: the exact distance is at most theirs, and close.
    ASSERT_LE(r.distance, bound + 1e-4) << "seed " << seed;
    if (bound > 0.0) {
      ASSERT_GT(r.distance, bound - 0.03) << "seed " << seed;
    }
  }
}

TEST(BodyDistance, CullingGivesTheSameDistanceAsAllPairs) {
  Fixture f;
  hp::BodyDistance distance(f.model, f.kin);
  const unsigned seed = 23;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> x(0.3, 2.0), y(-1.0, 1.0), yaw(-3.14, 3.14);
  for (int n = 0; n < 100; ++n) {
    const auto body = f.body({x(random), y(random), 0}, yaw(random));
    const auto culled = distance.distance(f.kin.rest_posture(), body);
    const auto all = distance.distance_all_pairs(f.kin.rest_posture(), body);
    ASSERT_NEAR(culled.distance, all.distance, 1e-9) << "seed " << seed;
    ASSERT_LE(culled.narrow_phase_queries, all.narrow_phase_queries);
  }
}

TEST(BodyDistance, HeldObjectCountsAsRobotGeometry) {
  Fixture f;
  hp::BodyDistance distance(f.model, f.kin);
  const auto q = f.kin.rest_posture();
  const Vector3d tcp = f.kin.tcp_pose(q).translation();
  // A hand capsule 0.3 m in front of the tcp; a 0.4 m long box held at the tcp
  // reaching toward it closes the gap.
  const std::vector<hp::Capsule> hand{{tcp + Vector3d(0.3, 0, -0.05), tcp + Vector3d(0.3, 0, 0.05), 0.03}};
  const double without = distance.distance(q, hand).distance;
  hp::HeldObject box;
  box.shape = heed::msg::ObjectShape::Box;
  box.size = {0.4, 0.05, 0.05};
  box.pose.translation() = tcp;
  const double with = distance.distance(q, hand, &box).distance;
  EXPECT_NEAR(with, 0.3 - 0.2 - 0.03, 1e-4);
  EXPECT_GT(without, with);
}

TEST(BodyDistance, OverlapIsZero) {
  Fixture f;
  hp::BodyDistance distance(f.model, f.kin);
  const auto q = f.kin.rest_posture();
  const Vector3d tcp = f.kin.tcp_pose(q).translation();
  const std::vector<hp::Capsule> hand{{tcp, tcp + Vector3d(0, 0, 0.1), 0.05}};
  EXPECT_EQ(distance.distance(q, hand).distance, 0.0);
}

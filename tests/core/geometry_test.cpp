// Geometry helpers: SPEC §2.1 point–segment distance, segment–segment distance,
// capsules and the message <-> Eigen conversions.
#include "heed/core/geometry.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>

#include <gtest/gtest.h>
#include "../lib/test_seed.hpp"

namespace {

using namespace heed::geometry;
using V = Eigen::Vector3d;

TEST(Geometry, PointSegmentDistanceInsideAndBeyondTheEnds) {
  const V p1(0, 0, 1.7), p2(0, 0, 0);  // head and feet
  EXPECT_NEAR(point_segment_distance(V(2, 0, 1.0), p1, p2), 2.0, 1e-12);  // beside: perpendicular distance
  EXPECT_NEAR(point_segment_distance(V(0, 3, 2.1), p1, p2), std::hypot(3.0, 0.4), 1e-12);  // above the head
  EXPECT_NEAR(point_segment_distance(V(1, 0, -1), p1, p2), std::sqrt(2.0), 1e-12);  // below the feet
  EXPECT_NEAR(point_segment_distance(V(0, 0, 0.5), p1, p2), 0.0, 1e-12);
  const auto c = closest_point_on_segment(V(5, 5, 0.85), p1, p2);
  EXPECT_NEAR(c.t, 0.5, 1e-12);
  EXPECT_NEAR((c.point - V(0, 0, 0.85)).norm(), 0.0, 1e-12);
}

TEST(Geometry, PointSegmentDistanceIsNotThePapersUnnormalisedCrossProduct) {
  // Eq. 2 as printed, |(p − p1) × (p2 − p1)|, scales with the segment length: a 2 m
  // segment gives 2× the distance. The corrected form does not.
  const V p(1, 0, 0.5);
  EXPECT_NEAR(point_segment_distance(p, V(0, 0, 0), V(0, 0, 2)), 1.0, 1e-12);
  EXPECT_NEAR(((p - V(0, 0, 0)).cross(V(0, 0, 2))).norm(), 2.0, 1e-12);
}

TEST(Geometry, DegenerateSegmentIsAPoint) {
  EXPECT_NEAR(point_segment_distance(V(1, 2, 2), V::Zero(), V::Zero()), 3.0, 1e-12);
  EXPECT_NEAR(closest_points_between_segments(V::Zero(), V::Zero(), V(0, 0, 1), V(0, 0, 1)).distance, 1.0, 1e-12);
}

TEST(Geometry, SegmentSegmentDistanceCases) {
  // Crossing skew lines 1 m apart.
  EXPECT_NEAR(closest_points_between_segments(V(-1, 0, 0), V(1, 0, 0), V(0, -1, 1), V(0, 1, 1)).distance, 1.0, 1e-12);
  // Parallel, overlapping.
  EXPECT_NEAR(closest_points_between_segments(V(0, 0, 0), V(1, 0, 0), V(0.5, 0.3, 0), V(2, 0.3, 0)).distance, 0.3, 1e-12);
  // Collinear, apart.
  EXPECT_NEAR(closest_points_between_segments(V(0, 0, 0), V(1, 0, 0), V(1.5, 0, 0), V(3, 0, 0)).distance, 0.5, 1e-12);
  // Endpoint to interior.
  const auto r = closest_points_between_segments(V(0, 0, 0), V(0, 0, 1), V(1, -1, 2), V(1, 1, 2));
  EXPECT_NEAR(r.distance, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR((r.on_first - V(0, 0, 1)).norm(), 0.0, 1e-12);
}

TEST(Geometry, SegmentSegmentDistanceMatchesSampling) {
  const auto seed = static_cast<std::uint32_t>(heed::test::seed(7, "Geometry.SegmentSegmentDistanceMatchesSampling"));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rv = [&] { return V(u(rng), u(rng), u(rng)); };
  for (int n = 0; n < 200; ++n) {
    const V a0 = rv(), a1 = rv(), b0 = rv(), b1 = rv();
    const double d = closest_points_between_segments(a0, a1, b0, b1).distance;
    double sampled = 1e9;
    for (int i = 0; i <= 200; ++i) {
      const V p = a0 + (a1 - a0) * (i / 200.0);
      sampled = std::min(sampled, point_segment_distance(p, b0, b1));
    }
    EXPECT_LE(d, sampled + 1e-12) << "case " << n << " seed " << seed;
    EXPECT_GE(d, sampled - 0.02) << "case " << n << " seed " << seed;
  }
}

TEST(Geometry, CapsuleSignedDistances) {
  const Capsule arm{V(0, 0, 0), V(0, 0, 0.3), 0.05};
  EXPECT_NEAR(signed_distance(arm, V(0.5, 0, 0.1)), 0.45, 1e-12);
  EXPECT_NEAR(signed_distance(arm, V(0.0, 0, 0.1)), -0.05, 1e-12);
  const Capsule other{V(0.2, -1, 0.1), V(0.2, 1, 0.1), 0.1};
  EXPECT_NEAR(signed_distance(arm, other), 0.05, 1e-12);
  EXPECT_NEAR(arm.length(), 0.3, 1e-12);
}

TEST(Geometry, PoseConversionRoundTrips) {
  heed::msg::Pose p;
  p.position = {1, 2, 3};
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, V(1, 2, 3).normalized()));
  p.orientation = to_msg(q);
  const Eigen::Isometry3d t = to_eigen(p);
  EXPECT_NEAR((t.translation() - V(1, 2, 3)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(t.linear().isApprox(q.toRotationMatrix(), 1e-12));
  const heed::msg::Pose back = to_msg(t);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(back.orientation[static_cast<std::size_t>(i)], p.orientation[static_cast<std::size_t>(i)], 1e-12);
  EXPECT_EQ(to_msg(V(4, 5, 6)), (heed::msg::Vec3{4, 5, 6}));
  heed::msg::Pose zero;
  zero.orientation = {0, 0, 0, 0};
  EXPECT_TRUE(to_eigen(zero).linear().isApprox(Eigen::Matrix3d::Identity()));
}

TEST(Geometry, ArmVectorAndYawConversions) {
  const heed::msg::ArmVector a{1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(to_msg(to_eigen(a)), a);
  EXPECT_NEAR(to_eigen(a)[6], 7.0, 0.0);
  EXPECT_NEAR(yaw_of(from_yaw(2.5)), 2.5, 1e-12);
  EXPECT_NEAR(yaw_of(from_yaw(-3.0)), -3.0, 1e-12);
}

}  // namespace

// Distance (Eq. 1–2) and visibility (Eq. 3) costs of SPEC §2.1–2.2: hand-computed
// points and seeded random properties.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "heed/perception/distance.hpp"
#include "heed/perception/visibility.hpp"

namespace hp = heed::perception;
using Eigen::Vector3d;

namespace {
hp::HumanSegment standing() {
  hp::HumanSegment h;
  h.head = {2.0, 0.0, 1.7};
  h.feet = {2.0, 0.0, 0.0};
  h.head_radius = 0.3;
  return h;
}
}  // namespace

TEST(PointSegmentDistance, OnTheSegmentIsZero) {
  EXPECT_DOUBLE_EQ(hp::point_segment_distance({0, 0, 0.5}, {0, 0, 0}, {0, 0, 1}), 0.0);
}

TEST(PointSegmentDistance, BesideTheSegmentIsThePerpendicularDistance) {
  // The printed Eq. 2 forgets to divide the cross product by |p2 − p1|: with a 2 m
  // segment it would give 1.0 here instead of 0.5.
  EXPECT_DOUBLE_EQ(hp::point_segment_distance({0.5, 0, 1.0}, {0, 0, 0}, {0, 0, 2}), 0.5);
}

TEST(PointSegmentDistance, BeyondEitherEndIsTheDistanceToThatEnd) {
  EXPECT_DOUBLE_EQ(hp::point_segment_distance({0, 3, 4}, {0, 0, 0}, {0, 0, -1}), 5.0);
  EXPECT_DOUBLE_EQ(hp::point_segment_distance({3, 0, -5}, {0, 0, 0}, {0, 0, -1}), 5.0);
}

TEST(HumanDistance, AtHandComputedPoints) {
  const auto h = standing();
  // Beside the body at knee height: perpendicular distance to the segment.
  EXPECT_NEAR(hp::human_distance(h, {2.0, 1.0, 0.5}), 1.0, 1e-12);
  // Higher up the head sphere wins: sqrt(1 + 0.49) − 0.3 < 1.
  EXPECT_NEAR(hp::human_distance(h, {2.0, 1.0, 1.0}), std::sqrt(1.49) - 0.3, 1e-12);
  // Above the head: the sphere is closer than the segment's end (1.0 − 0.3).
  EXPECT_NEAR(hp::human_distance(h, {2.0, 0.0, 2.7}), 0.7, 1e-12);
  // Below the feet: the segment end.
  EXPECT_NEAR(hp::human_distance(h, {2.0, 0.0, -0.5}), 0.5, 1e-12);
  // Inside the head sphere (and off the segment): 0.
  EXPECT_DOUBLE_EQ(hp::human_distance(h, {2.2, 0.0, 1.8}), 0.0);
  // Beside the head: sphere 0.6 − 0.3 = 0.3 beats the segment's 0.6.
  EXPECT_NEAR(hp::human_distance(h, {2.6, 0.0, 1.7}), 0.3, 1e-12);
}

TEST(ClosenessCost, OneOnTheHumanZeroBeyondTheRange) {
  EXPECT_DOUBLE_EQ(hp::closeness_cost(0.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(hp::closeness_cost(0.25, 1.0), 0.75);
  EXPECT_DOUBLE_EQ(hp::closeness_cost(1.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(hp::closeness_cost(4.0, 1.0), 0.0);
}

TEST(PelvisDistance, IsHorizontal) {
  EXPECT_DOUBLE_EQ(hp::pelvis_distance({0, 0, 0}, {3, 4, 1.0}), 5.0);
}

TEST(HumanDistance, IsNonNegativeAndOneLipschitzOverRandomPoints) {
  const unsigned seed = 20261212;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const auto h = standing();
  for (int n = 0; n < 20000; ++n) {
    const Vector3d a(u(random), u(random), u(random));
    const Vector3d b = a + 0.1 * Vector3d(u(random), u(random), u(random));
    const double da = hp::human_distance(h, a), db = hp::human_distance(h, b);
    ASSERT_GE(da, 0.0) << "seed " << seed << " point " << a.transpose();
    ASSERT_LE(std::abs(da - db), (a - b).norm() + 1e-12) << "seed " << seed;
  }
}

TEST(Visibility, ZeroAheadHalfAtNinetyDegreesOneBehind) {
  const Vector3d eyes(0, 0, 1.6), gaze(1, 0, 0);
  EXPECT_NEAR(hp::visibility_cost(eyes, gaze, {2, 0, 1.6}), 0.0, 1e-12);
  EXPECT_NEAR(hp::visibility_cost(eyes, gaze, {0, 2, 1.6}), 0.5, 1e-12);
  EXPECT_NEAR(hp::visibility_cost(eyes, gaze, {0, 0, 3.0}), 0.5, 1e-12);
  EXPECT_NEAR(hp::visibility_cost(eyes, gaze, {-2, 0, 1.6}), 1.0, 1e-12);
  EXPECT_NEAR(hp::visibility_cost(eyes, gaze, {1, 1, 1.6}), 0.25, 1e-12);
}

TEST(Visibility, DoesNotDependOnTheGazeLength) {
  const Vector3d eyes(0, 0, 1.6);
  EXPECT_NEAR(hp::visibility_cost(eyes, {5, 0, 0}, {1, 1, 1.6}), 0.25, 1e-12);
}

TEST(Visibility, InUnitRangeAndSymmetricAboutTheGazeOverRandomPoints) {
  const unsigned seed = 4242;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const Vector3d eyes(0.3, -0.2, 1.5);
  for (int n = 0; n < 20000; ++n) {
    const Vector3d gaze = Vector3d(u(random), u(random), u(random)).normalized();
    const Vector3d p = eyes + Vector3d(u(random), u(random), u(random));
    const double c = hp::visibility_cost(eyes, gaze, p);
    ASSERT_GE(c, 0.0);
    ASSERT_LE(c, 1.0);
    // Reflect the point through the gaze axis: same angle, same cost.
    const Vector3d d = p - eyes;
    const Vector3d mirrored = eyes + 2.0 * d.dot(gaze) * gaze - d;
    ASSERT_NEAR(hp::visibility_cost(eyes, gaze, mirrored), c, 1e-9) << "seed " << seed;
  }
}

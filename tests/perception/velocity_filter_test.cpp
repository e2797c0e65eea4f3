// Velocity estimation from a noisy, latent, dropping stream (not from the truth).
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "heed/perception/sensors.hpp"
#include "heed/perception/velocity_filter.hpp"
#include "walking_person.hpp"

namespace hp = heed::perception;
namespace msg = heed::msg;
using Eigen::Vector3d;

TEST(TrackFilter, EstimatesTheVelocityOfANoisyMovingHuman) {
  // A human walks at 1.2 m/s along y past a 30 Hz tracker with 1 cm noise, 2 %
  // dropouts and outliers; the filter sees only the tracker's output.
  const std::uint64_t seed = 2026;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  hp::SkeletonTracker tracker(heed::perception::testing::noisy_tracker(0.01), seed);
  hp::TrackFilter filter;
  const Vector3d velocity(0.0, 1.2, 0.0);
  double sum2 = 0.0;
  int n = 0;
  const auto walker = [&](double s) {
    msg::HumanTruth h;
    h.id = "bob";
    h.pelvis.position = {2.5, -2.4 + velocity.y() * s, 1.0};
    return h;
  };
  heed::perception::testing::walk_past(tracker, 4'000'000'000LL, walker, [&](msg::HumanSkeleton& m) {
    EXPECT_TRUE(m.tracked);
    const auto& p = m.joints.front().position;
    (void)filter.update({p[0], p[1], p[2]}, m.stamp_ns * 1e-9);
    if (m.stamp_ns > 1'000'000'000) {  // after a second of settling
      sum2 += (filter.velocity() - velocity).squaredNorm();
      ++n;
    }
  });
  const double rms = std::sqrt(sum2 / n);
  std::printf("velocity rms error %.4f m/s over %d updates\n", rms, n);
  EXPECT_LT(rms, 0.12);
}

TEST(TrackFilter, RejectsASingleOutlierAndRestartsAfterARealJump) {
  hp::TrackFilter filter;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(filter.update({0, 0.1 * i, 0}, 0.1 * i));
  EXPECT_NEAR(filter.velocity().y(), 1.0, 1e-9);
  EXPECT_FALSE(filter.update({2.0, 1.0, 0}, 1.0));  // 2 m off the prediction
  EXPECT_NEAR(filter.position().y(), 0.9, 1e-9);
  EXPECT_TRUE(filter.update({0, 1.1, 0}, 1.1));  // back on track
  // The point really is elsewhere now: after max_rejections (3) the filter restarts there.
  EXPECT_FALSE(filter.update({5.0, 0, 0}, 1.2));
  EXPECT_FALSE(filter.update({5.0, 0, 0}, 1.3));
  EXPECT_FALSE(filter.update({5.0, 0, 0}, 1.4));
  EXPECT_TRUE(filter.update({5.0, 0, 0}, 1.5));
  EXPECT_NEAR(filter.position().x(), 5.0, 1e-12);
}

TEST(TrackFilter, PredictsAcrossTheLatency) {
  hp::TrackFilter filter;
  for (int i = 0; i < 10; ++i) (void)filter.update({0.5 * i * 0.1, 0, 0}, 0.1 * i);
  EXPECT_NEAR(filter.predict(1.0).x(), 0.5, 1e-9);
}

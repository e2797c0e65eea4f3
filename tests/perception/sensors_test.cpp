// Sensor models: rate, latency, noise, dropouts, outliers and field of view match
// their configuration; seeded, so reproducible. Seeds are printed.
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "heed/perception/sensors.hpp"

namespace hp = heed::perception;
namespace msg = heed::msg;

namespace {

constexpr std::int64_t kMs = 1'000'000;

msg::WorldTruth world_with_human(double x, double y, std::int64_t stamp_ns) {
  msg::WorldTruth w;
  w.stamp_ns = stamp_ns;
  msg::HumanTruth h;
  h.id = "alice";
  h.pelvis.position = {x, y, 1.0};
  h.head = {x, y, 1.7};
  h.hands = {msg::Vec3{x, y + 0.3, 1.0}, msg::Vec3{x, y - 0.3, 1.0}};
  h.gaze = {-1, 0, 0};
  h.joints = {{"neck", {x, y, 1.5}}, {"knee_left", {x, y + 0.1, 0.5}}};
  w.humans.push_back(h);
  msg::ObjectTruth o;
  o.id = "cup";
  o.pose.position = {0.5, 0.2, 0.8};
  w.objects.push_back(o);
  return w;
}

// Runs a sensor for `seconds` at 1 kHz against a still world.
template <class Sensor, class Out>
std::vector<std::pair<std::int64_t, Out>> run(Sensor& sensor, double seconds, double x = 2.0, double y = 0.0) {
  std::vector<std::pair<std::int64_t, Out>> received;  // (release time, sample)
  std::vector<Out> out;
  for (std::int64_t t = 0; t <= static_cast<std::int64_t>(seconds * 1000) * kMs; t += kMs) {
    const auto truth = world_with_human(x, y, t);
    out.clear();
    sensor.step(&truth, t, out);
    for (auto& s : out) received.emplace_back(t, s);
  }
  return received;
}

}  // namespace

TEST(SkeletonTracker, RateLatencyAndNoiseMatchTheConfiguration) {
  const std::uint64_t seed = 11;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  hp::SkeletonTrackerOptions o;
  o.rate_hz = 30;
  o.latency_s = 0.05;
  o.noise_m = 0.01;
  o.dropout_probability = 0.0;
  o.outlier_probability = 0.0;
  hp::SkeletonTracker tracker(o, seed);
  const auto received = run<hp::SkeletonTracker, msg::HumanSkeleton>(tracker, 20.0);
  // 20 s at 30 Hz: 600 frames (±1 for the ends).
  EXPECT_NEAR(static_cast<double>(received.size()), 600.0, 2.0);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const auto& [release, s] : received) {
    ASSERT_TRUE(s.tracked);
    // Released latency after the measurement, to the millisecond step.
    ASSERT_GE(release - s.stamp_ns, 50 * kMs);
    ASSERT_LT(release - s.stamp_ns, 51 * kMs);
    ASSERT_EQ(s.joints.front().name, "pelvis");
    ASSERT_EQ(s.joints.size(), 6u);  // 4 key points + 2 skeleton joints
    const double e = s.joints.front().position[0] - 2.0;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  const double mean = sum / n, std_dev = std::sqrt(sum2 / n - mean * mean);
  std::printf("pelvis x error: mean %.5f std %.5f m over %d frames\n", mean, std_dev, n);
  EXPECT_NEAR(mean, 0.0, 0.0015);
  EXPECT_NEAR(std_dev, 0.01, 0.001);
}

TEST(SkeletonTracker, DropoutAndOutlierRatesMatchTheConfiguration) {
  const std::uint64_t seed = 12;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  hp::SkeletonTrackerOptions o;
  o.dropout_probability = 0.1;
  o.outlier_probability = 0.05;
  o.outlier_m = 0.5;
  o.noise_m = 0.001;
  hp::SkeletonTracker tracker(o, seed);
  const auto received = run<hp::SkeletonTracker, msg::HumanSkeleton>(tracker, 60.0);
  const auto& st = tracker.statistics();
  const double dropout_rate = static_cast<double>(st.dropped) / static_cast<double>(st.frames);
  int big_errors = 0, joints = 0;
  for (const auto& [release, s] : received) {
    (void)release;
    for (const auto& j : s.joints) {
      ++joints;
      if (j.name == "pelvis" && std::abs(j.position[0] - 2.0) + std::abs(j.position[1]) +
                                        std::abs(j.position[2] - 1.0) > 0.1)
        ++big_errors;
    }
  }
  const double outlier_rate = static_cast<double>(st.outliers) / joints;
  std::printf("frames %lld dropped %.4f outliers %.4f\n", static_cast<long long>(st.frames), dropout_rate, outlier_rate);
  EXPECT_NEAR(dropout_rate, 0.1, 0.015);
  EXPECT_NEAR(outlier_rate, 0.05, 0.01);
  EXPECT_GT(big_errors, 0);
}

TEST(SkeletonTracker, HumanOutsideTheFieldOfViewOrRangeIsNotTracked) {
  hp::SkeletonTrackerOptions o;
  o.fov_deg = 90;
  o.range_m = 4;
  o.pose.position = {0, 0, 1.5};
  o.pose.yaw_rad = 0;
  hp::SkeletonTracker tracker(o, 1);
  EXPECT_TRUE(tracker.in_view({2, 1.9, 1}));     // 43.5° off axis
  EXPECT_FALSE(tracker.in_view({2, 2.1, 1}));    // 46.4°
  EXPECT_FALSE(tracker.in_view({-1, 0, 1}));     // behind
  EXPECT_FALSE(tracker.in_view({4.1, 0, 1}));    // beyond range
  const auto received = run<hp::SkeletonTracker, msg::HumanSkeleton>(tracker, 1.0, -1.0, 0.0);
  ASSERT_FALSE(received.empty());
  for (const auto& [release, s] : received) {
    (void)release;
    EXPECT_FALSE(s.tracked);
    EXPECT_TRUE(s.joints.empty());
  }
}

TEST(SkeletonTracker, SameSeedSameMeasurements) {
  hp::SkeletonTrackerOptions o;
  hp::SkeletonTracker a(o, 99), b(o, 99), c(o, 100);
  const auto ra = run<hp::SkeletonTracker, msg::HumanSkeleton>(a, 2.0);
  const auto rb = run<hp::SkeletonTracker, msg::HumanSkeleton>(b, 2.0);
  const auto rc = run<hp::SkeletonTracker, msg::HumanSkeleton>(c, 2.0);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    ASSERT_EQ(ra[i].second.stamp_ns, rb[i].second.stamp_ns);
    ASSERT_EQ(ra[i].second.joints.front().position, rb[i].second.joints.front().position);
  }
  EXPECT_NE(ra.front().second.joints.front().position, rc.front().second.joints.front().position);
}

TEST(ObjectLocaliser, RateLatencyNoiseAndDropoutsMatchTheConfiguration) {
  const std::uint64_t seed = 13;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  hp::ObjectLocaliserOptions o;
  o.rate_hz = 15;
  o.latency_s = 0.03;
  o.noise_m = 0.003;
  o.dropout_probability = 0.05;
  hp::ObjectLocaliser localiser(o, seed);
  const auto received = run<hp::ObjectLocaliser, hp::ObjectMeasurement>(localiser, 60.0);
  const auto& st = localiser.statistics();
  EXPECT_NEAR(static_cast<double>(st.frames), 900.0, 2.0);
  EXPECT_NEAR(static_cast<double>(st.dropped) / st.frames, 0.05, 0.02);
  double sum2 = 0;
  for (const auto& [release, m] : received) {
    ASSERT_GE(release - m.pose.stamp_ns, 30 * kMs);
    ASSERT_LT(release - m.pose.stamp_ns, 31 * kMs);
    const double e = m.pose.pose.position[2] - 0.8;
    sum2 += e * e;
  }
  const double std_dev = std::sqrt(sum2 / static_cast<double>(received.size()));
  std::printf("object z error std %.5f m over %zu reports\n", std_dev, received.size());
  EXPECT_NEAR(std_dev, 0.003, 0.0004);
}

TEST(SensorPose, RobotCameraVisibilityIsTheAngleOffItsAxis) {
  hp::SensorPose camera;
  camera.position = {0, 0, 1.5};
  camera.yaw_rad = M_PI / 2;  // looking along +y
  EXPECT_NEAR(camera.visibility({0, 2, 1.5}), 0.0, 1e-12);
  EXPECT_NEAR(camera.visibility({2, 0, 1.5}), 0.5, 1e-12);
  EXPECT_NEAR(camera.visibility({0, -2, 1.5}), 1.0, 1e-12);
}

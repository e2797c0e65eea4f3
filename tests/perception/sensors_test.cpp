// Sensor models: rate, latency, noise, dropouts, outliers and field of view match
// their configuration; seeded, so reproducible. Seeds are printed.
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "heed/core/geometry.hpp"
#include "heed/core/human_model.hpp"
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

// --- safety scanner -------------------------------------------------------------------

namespace {

// A person of the human model standing at (x, y) on a floor at floor_z.
msg::HumanTruth standing_person(double x, double y, double floor_z) {
  static const heed::model::HumanModel model;
  const auto frames = model.compute(model.rest_posture(Eigen::Vector3d(x, y, floor_z), 0.0));
  msg::HumanTruth h;
  h.id = "bob";
  h.pelvis.position = heed::geometry::to_msg(frames[heed::model::HumanJoint::Pelvis]);
  h.joints = heed::model::HumanModel::joints_message(frames);
  return h;
}

hp::SafetyScannerOptions noise_free_scanner() {
  hp::SafetyScannerOptions o;
  o.noise_m = 0.0;
  o.position = {0.0, 0.0, -0.42};  // 0.3 m above a floor at -0.72
  return o;
}

// The beam of `scan` nearest to bearing `angle` (rad).
double range_at(const msg::SafetyScan& scan, double angle) {
  const int n = static_cast<int>(scan.ranges.size());
  int i = static_cast<int>(std::lround((angle - scan.angle_min) / scan.angle_increment)) % n;
  if (i < 0) i += n;
  return scan.ranges[static_cast<std::size_t>(i)];
}

}  // namespace

TEST(SafetyScanner, SeesTheShinsOfAPersonBehindTheRobotAndNothingWhereNobodyIs) {
  const auto options = noise_free_scanner();
  msg::WorldTruth w;
  w.humans.push_back(standing_person(-2.0, 0.0, -0.72));
  const msg::SafetyScan scan = hp::cast_scan(options, w, 0, nullptr);
  ASSERT_EQ(static_cast<int>(scan.ranges.size()), 720);  // 360° / 0.5°
  EXPECT_DOUBLE_EQ(scan.range_max, 8.0);
  EXPECT_NEAR(scan.angle_increment, 2 * M_PI / 720, 1e-12);
  // The shins are about the pelvis's x (the model stands straight): the nearest return
  // toward the person is one leg radius short of a shin's centre.
  double nearest = scan.range_max;
  for (double a = M_PI - 0.2; a <= M_PI + 0.2; a += scan.angle_increment) nearest = std::min(nearest, range_at(scan, a));
  std::printf("nearest return toward the person: %.3f m\n", nearest);
  EXPECT_NEAR(nearest, 2.0 - options.leg_radius_m, 0.03);
  // Ahead and to the sides nothing: range_max.
  EXPECT_DOUBLE_EQ(range_at(scan, 0.0), scan.range_max);
  EXPECT_DOUBLE_EQ(range_at(scan, M_PI / 2), scan.range_max);
  EXPECT_DOUBLE_EQ(range_at(scan, -M_PI / 2), scan.range_max);
}

TEST(SafetyScanner, AFixtureCrossingTheScanPlaneShadowsWhatIsBehindIt) {
  auto options = noise_free_scanner();
  msg::WorldTruth w;
  msg::FixtureTruth table;  // from the floor (-0.72) to its top at 0, x in [0.2, 0.9]
  table.id = "table";
  table.kind = "table";
  table.pose.position = {0.55, 0.0, -0.36};
  table.size = {0.7, 1.2, 0.72};
  w.fixtures.push_back(table);
  msg::FixtureTruth basket;  // on the table top: above the plane
  basket.id = "basket";
  basket.kind = "basket";
  basket.pose.position = {-1.0, 0.0, 0.05};
  basket.size = {0.3, 0.3, 0.1};
  w.fixtures.push_back(basket);
  w.humans.push_back(standing_person(2.0, 0.0, -0.72));  // behind the table
  const msg::SafetyScan scan = hp::cast_scan(options, w, 0, nullptr);
  EXPECT_NEAR(range_at(scan, 0.0), 0.2, 1e-9);                   // the table's near face
  EXPECT_NEAR(range_at(scan, std::atan2(0.5, 0.2)), std::hypot(0.5, 0.2), 0.01);
  EXPECT_DOUBLE_EQ(range_at(scan, M_PI), scan.range_max);        // the basket is above the plane
  // Beyond the range nothing is seen.
  options.range_m = 0.1;
  EXPECT_DOUBLE_EQ(range_at(hp::cast_scan(options, w, 0, nullptr), 0.0), 0.1);
}

TEST(SafetyScanner, ScansAtItsRateAfterItsLatencyWithSeededNoise) {
  const std::uint64_t seed = 11;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  hp::SafetyScannerOptions options;
  options.noise_m = 0.02;
  hp::SafetyScanner a(options, seed), b(options, seed);
  msg::WorldTruth w;
  w.humans.push_back(standing_person(-2.0, 0.0, -0.72));
  std::vector<msg::SafetyScan> out_a, out_b;
  std::int64_t first_release = -1;
  for (std::int64_t t = 0; t <= 2000 * kMs; t += kMs) {
    w.stamp_ns = t;
    const std::size_t before = out_a.size();
    a.step(&w, t, out_a);
    b.step(&w, t, out_b);
    if (first_release < 0 && out_a.size() > before) first_release = t;
  }
  // 25 Hz for 2 s, the last latency's worth not yet released.
  EXPECT_NEAR(static_cast<double>(out_a.size()), 2.0 * options.rate_hz - options.latency_s * options.rate_hz, 1.0);
  EXPECT_EQ(first_release, static_cast<std::int64_t>(std::llround(options.latency_s * 1e9)));
  ASSERT_EQ(out_a.size(), out_b.size());
  EXPECT_EQ(out_a.back().ranges, out_b.back().ranges);
  // The noise on the return of a shin: its spread is the configured one.
  const msg::SafetyScan clean = hp::cast_scan(noise_free_scanner(), w, 0, nullptr);
  const auto beam = static_cast<std::size_t>(
      std::min_element(clean.ranges.begin(), clean.ranges.end()) - clean.ranges.begin());
  ASSERT_LT(clean.ranges[beam], clean.range_max);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const auto& s : out_a) {
    const double r = s.ranges[beam];
    sum += r;
    sum2 += r * r;
    ++n;
  }
  const double sd = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  std::printf("range toward the person: sd %.4f m over %d scans\n", sd, n);
  EXPECT_NEAR(sd, options.noise_m, 0.006);
  hp::SafetyScannerOptions off = options;
  off.enabled = false;
  hp::SafetyScanner disabled(off, seed);
  std::vector<msg::SafetyScan> none;
  for (std::int64_t t = 0; t <= 500 * kMs; t += kMs) disabled.step(&w, t, none);
  EXPECT_TRUE(none.empty());
}

// The outlier gate on every joint of a tracked skeleton (skeleton_gate.hpp).
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "heed/core/geometry.hpp"
#include "heed/perception/sensors.hpp"
#include "heed/perception/skeleton_gate.hpp"
#include "walking_person.hpp"

namespace hp = heed::perception;
namespace msg = heed::msg;
using Eigen::Vector3d;

namespace {

constexpr std::int64_t kFrameNs = 33'333'333;  // 30 Hz

msg::HumanSkeleton frame(int k, const Vector3d& elbow, const Vector3d& hand) {
  msg::HumanSkeleton s;
  s.id = "ann";
  s.tracked = true;
  s.stamp_ns = k * kFrameNs;
  s.joints.push_back({"left_elbow", {elbow.x(), elbow.y(), elbow.z()}});
  s.joints.push_back({"left_hand", {hand.x(), hand.y(), hand.z()}});
  return s;
}

Vector3d joint(const msg::HumanSkeleton& s, const std::string& name) {
  for (const auto& j : s.joints)
    if (j.name == name) return heed::geometry::to_eigen(j.position);
  ADD_FAILURE() << "no joint " << name;
  return Vector3d::Zero();
}

hp::TrackFilterOptions options() {
  hp::TrackFilterOptions o;
  o.gate_m = 0.2;
  o.max_speed = 2.0;
  o.max_rejections = 3;
  return o;
}

}  // namespace

TEST(SkeletonGate, ReplacesAJointThatJumpsFurtherThanAPersonCanMove) {
  hp::SkeletonGate gate(options());
  const Vector3d elbow(1.0, 0.0, 0.5), hand(0.8, 0.0, 0.4);
  for (int k = 0; k < 5; ++k) {
    auto s = frame(k, elbow, hand);
    EXPECT_EQ(gate.apply(s), 0);
  }
  // One frame: the hand 0.3 m off (beyond 0.2 m + 2 m/s · 33 ms = 0.267 m).
  auto s = frame(5, elbow, hand + Vector3d(0, 0.3, 0));
  EXPECT_EQ(gate.apply(s), 1);
  EXPECT_NEAR((joint(s, "left_hand") - hand).norm(), 0.0, 1e-12);
  EXPECT_NEAR((joint(s, "left_elbow") - elbow).norm(), 0.0, 1e-12);
  // 0.19 m two frames after the last accepted report is within what a hand can do
  // (0.2 m + 2 m/s · 67 ms): kept.
  auto t = frame(6, elbow, hand + Vector3d(0, 0.19, 0));
  EXPECT_EQ(gate.apply(t), 0);
  EXPECT_EQ(gate.rejected(), 1);
}

TEST(SkeletonGate, AcceptsAJointThatStaysWhereItJumpedAfterMaxRejections) {
  hp::SkeletonGate gate(options());
  const Vector3d elbow(1.0, 0.0, 0.5), hand(0.8, 0.0, 0.4), moved = hand + Vector3d(0.0, 0.0, 0.8);
  auto s0 = frame(0, elbow, hand);
  gate.apply(s0);
  // The gate widens by v_max · dt with each rejected frame (from the last accepted
  // one): a 0.8 m jump is rejected for 3 frames at 30 Hz (0.2 + 2·0.1 = 0.4 m < 0.8 m),
  // then taken.
  for (int k = 1; k <= 3; ++k) {
    auto s = frame(k, elbow, moved);
    EXPECT_EQ(gate.apply(s), 1) << "frame " << k;
    EXPECT_NEAR((joint(s, "left_hand") - hand).norm(), 0.0, 1e-12);
  }
  auto s4 = frame(4, elbow, moved);
  EXPECT_EQ(gate.apply(s4), 0);
  EXPECT_NEAR((joint(s4, "left_hand") - moved).norm(), 0.0, 1e-12);
}

TEST(SkeletonGate, NeverRejectsAJointMovingAtTheMaximumSpeed) {
  hp::SkeletonGate gate(options());
  const Vector3d elbow(1.0, 0.0, 0.5);
  for (int k = 0; k < 60; ++k) {
    const Vector3d hand(0.8, 2.0 * k * kFrameNs * 1e-9, 0.4);  // 2 m/s = max_speed
    auto s = frame(k, elbow, hand);
    EXPECT_EQ(gate.apply(s), 0) << "frame " << k;
  }
}

TEST(SkeletonGate, ALostHumanAndAClockGoingBackStartAfresh) {
  hp::SkeletonGate gate(options());
  const Vector3d elbow(1.0, 0.0, 0.5), hand(0.8, 0.0, 0.4), far = hand + Vector3d(2, 0, 0);
  auto s0 = frame(10, elbow, hand);
  gate.apply(s0);
  msg::HumanSkeleton lost;
  lost.id = "ann";
  lost.tracked = false;
  lost.stamp_ns = 11 * kFrameNs;
  gate.apply(lost);
  auto s1 = frame(12, elbow, far);
  EXPECT_EQ(gate.apply(s1), 0);
  auto back = frame(0, elbow + Vector3d(0, 3, 0), far);  // a reset: time 0 again
  EXPECT_EQ(gate.apply(back), 0);
  EXPECT_NEAR((joint(back, "left_elbow") - (elbow + Vector3d(0, 3, 0))).norm(), 0.0, 1e-12);
}

TEST(SkeletonGate, BoundsTheErrorOfATrackerWithOutliers) {
  // A person walks at 1.2 m/s past the seeded tracker with 1 cm noise and 2 % outliers
  // of 0.3 m on each joint: the raw stream's worst joint error is the outlier, the
  // gated one's the noise and one frame of motion.
  const std::uint64_t seed = 4242;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  hp::SkeletonTrackerOptions o = heed::perception::testing::noisy_tracker(0.02);
  o.latency_s = 0.0;
  hp::SkeletonTracker tracker(o, seed);
  hp::SkeletonGate gate(options());
  double raw_worst = 0.0, gated_worst = 0.0;
  int frames = 0;
  const auto walker = [](double s) {
    msg::HumanTruth h;
    h.id = "bob";
    h.pelvis.position = {2.5, -1.8 + 1.2 * s, 1.0};
    h.head = {2.5, -1.8 + 1.2 * s, 1.7};
    h.hands[0] = {2.3, -1.6 + 1.2 * s, 1.0};
    h.hands[1] = {2.3, -2.0 + 1.2 * s, 1.0};
    return h;
  };
  heed::perception::testing::walk_past(tracker, 3'000'000'000LL, walker, [&](msg::HumanSkeleton& k) {
    if (!k.tracked) return;
    const double ks = k.stamp_ns * 1e-9;
    const Vector3d truth_hand(2.3, -1.6 + 1.2 * ks, 1.0);
    raw_worst = std::max(raw_worst, (joint(k, "left_hand") - truth_hand).norm());
    gate.apply(k);
    gated_worst = std::max(gated_worst, (joint(k, "left_hand") - truth_hand).norm());
    ++frames;
  });
  std::printf("%d frames: worst left-hand error raw %.3f m, gated %.3f m, %lld joints replaced\n", frames, raw_worst,
              gated_worst, static_cast<long long>(gate.rejected()));
  ASSERT_GT(frames, 80);
  EXPECT_GT(raw_worst, 0.25);   // the stream has outliers...
  EXPECT_LT(gated_worst, 0.15); // ... the gated one: noise and a few frames' lag at 1.2 m/s
  EXPECT_GT(gate.rejected(), 0);
}

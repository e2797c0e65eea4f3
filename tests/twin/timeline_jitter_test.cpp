// jitter_timeline: the seeded variation of a human's timeline used by randomised runs
// (twin.human.timing_jitter_s, twin.human.speed_jitter) stays within its amplitudes,
// keeps the actions in order, repeats for a seed and differs between seeds.
#include <gtest/gtest.h>

#include <cmath>

#include "heed/twin/human_motion.hpp"

namespace heed::twin {
namespace {

HumanSpec spec() {
  HumanSpec h;
  h.id = "alice";
  const double times[] = {0.0, 1.0, 1.0, 3.0, 6.0};
  for (const double t : times) {
    HumanAction a;
    a.t = t;
    a.kind = t == 6.0 ? ActionKind::Leave : ActionKind::WalkTo;
    a.speed = 1.0;
    h.timeline.push_back(a);
  }
  return h;
}

TEST(TimelineJitter, ZeroAmplitudeIsTheIdentity) {
  const auto out = jitter_timeline(spec(), 7, {});
  for (std::size_t i = 0; i < out.timeline.size(); ++i) {
    EXPECT_EQ(out.timeline[i].t, spec().timeline[i].t);
    EXPECT_EQ(out.timeline[i].speed, 1.0);
  }
}

TEST(TimelineJitter, BoundedOrderedAndSeeded) {
  const TimelineJitter j{0.3, 0.2};
  int differing_seeds = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto a = jitter_timeline(spec(), seed, j);
    const auto again = jitter_timeline(spec(), seed, j);
    const auto other = jitter_timeline(spec(), seed + 100, j);
    double previous = 0.0;
    for (std::size_t i = 0; i < a.timeline.size(); ++i) {
      const auto& act = a.timeline[i];
      EXPECT_GE(act.t, previous);
      EXPECT_GE(act.t, 0.0);
      // Shifted by at most 0.3 s, or pushed later to keep the order (by at most 0.3 s
      // past an earlier action's own shift).
      EXPECT_LE(std::abs(act.t - spec().timeline[i].t), 0.3 + 1e-12);
      EXPECT_GE(act.speed, 0.8 - 1e-12);
      EXPECT_LE(act.speed, 1.2 + 1e-12);
      EXPECT_EQ(act.t, again.timeline[i].t);
      EXPECT_EQ(act.speed, again.timeline[i].speed);
      previous = act.t;
    }
    if (a.timeline[3].t != other.timeline[3].t) ++differing_seeds;
  }
  EXPECT_EQ(differing_seeds, 20);
}

}  // namespace
}  // namespace heed::twin

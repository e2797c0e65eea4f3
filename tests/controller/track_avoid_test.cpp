// TRACK and AVOID (SPEC §3, Eq. 11–13): the intent of their monitoring functions and
// of AVOID's speed.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "heed/controller/behaviours.hpp"
#include "scene.hpp"

using namespace heed;
using controller::Behaviour;

namespace {

using Factory = std::unique_ptr<Behaviour> (*)(const controller::AttentionParams&, const controller::BehaviourContext*);

msg::SpatialFacts one_human(double d, double visibility = 0.1) {
  msg::SpatialFacts f;
  f.humans.push_back(test::human("h", d, visibility));
  return f;
}

// The period a still human at `d` gives (first activation: no velocity).
int still_period(Factory make, double d) {
  auto b = make(test::project_params(), nullptr);
  b->tick(one_human(d), false);
  return b->state().period;
}

// A human moving radially at `speed` m/s from `start` m; for every activation after
// the first: (distance at that activation, period).
std::vector<std::pair<double, int>> moving(Factory make, double start, double speed, double stop_at) {
  auto b = make(test::project_params(), nullptr);
  std::vector<std::pair<double, int>> out;
  bool first = true;
  for (int t = 0; t < 2000; ++t) {
    const double d = start + speed * t * 0.01;
    if ((speed < 0 && d < stop_at) || (speed > 0 && d > stop_at)) break;
    if (b->tick(one_human(d), false)) {
      if (!first) out.emplace_back(d, b->state().period);
      first = false;
    }
  }
  return out;
}

void expect_approach_shortens_and_recede_relaxes(Factory make, double far_m, double near_m) {
  const auto approach = moving(make, far_m, -1.0, near_m);
  ASSERT_GE(approach.size(), 3u);
  int compared = 0;
  for (const auto& [d, p] : approach) {
    const int still = still_period(make, d);
    if (still > 1) {
      EXPECT_LT(p, still) << "approaching at 1 m/s, d = " << d;
      ++compared;
    }
  }
  EXPECT_GE(compared, 2);
  const auto recede = moving(make, near_m, +1.0, far_m);
  ASSERT_GE(recede.size(), 3u);
  compared = 0;
  for (const auto& [d, p] : recede) {
    const int still = still_period(make, d);
    if (still < 10) {
      EXPECT_GT(p, still) << "receding at 1 m/s, d = " << d;
      ++compared;
    }
  }
  EXPECT_GE(compared, 2);
}

}  // namespace

TEST(Track, StillFarHumanGivesLongPeriodNearOneShort) {
  EXPECT_EQ(still_period(controller::make_track, 5.0), 10);
  EXPECT_EQ(still_period(controller::make_track, 0.2), 1);
  int previous = 0;
  for (int i = 2; i <= 50; ++i) {
    const double d = i / 10.0;
    const int p = still_period(controller::make_track, d);
    EXPECT_GE(p, previous) << "d = " << d;
    previous = p;
  }
}

TEST(Track, SpansTheWholeRangeOverItsBand) {
  std::set<int> seen;
  for (int i = 0; i <= 500; ++i) seen.insert(still_period(controller::make_track, i / 100.0));
  EXPECT_EQ(seen.size(), 10u);
}

TEST(Track, ApproachingHumanShortensAndRecedingRelaxesAgainstStillAtSameDistance) {
  expect_approach_shortens_and_recede_relaxes(controller::make_track, 5.0, 0.5);
}

TEST(Track, IsDisabledBeyondItsRange) {
  auto b = controller::make_track(test::project_params());
  b->tick(one_human(5.5), false);
  EXPECT_FALSE(b->state().enabled);
  EXPECT_FALSE(b->state().released);
  EXPECT_EQ(b->state().period, 10);
}

TEST(Track, AttendsTheNearestTrackedHuman) {
  auto b = controller::make_track(test::project_params());
  msg::SpatialFacts f;
  f.humans = {test::human("far", 4.0), test::human("near", 2.0), test::human("ghost", 0.5)};
  f.humans[2].tracked = false;
  b->tick(f, false);
  EXPECT_EQ(b->state().target_human, "near");
}

TEST(Avoid, StillFarHumanGivesLongPeriodNearOneShort) {
  EXPECT_GE(still_period(controller::make_avoid, 3.0), 9);
  EXPECT_EQ(still_period(controller::make_avoid, 0.3), 1);
  std::set<int> seen;
  for (int i = 11; i <= 300; ++i) seen.insert(still_period(controller::make_avoid, i / 100.0));
  EXPECT_GE(seen.size(), 9u) << "spans (almost) the whole range over (0.1, 3] m";
}

TEST(Avoid, ApproachingHumanShortensAndRecedingRelaxesAgainstStillAtSameDistance) {
  expect_approach_shortens_and_recede_relaxes(controller::make_avoid, 3.0, 0.3);
}

TEST(Avoid, AlphaIsPeriodOverPMaxEq13) {
  auto b = controller::make_avoid(test::project_params());
  b->tick(one_human(2.0), false);
  EXPECT_TRUE(b->state().released);
  EXPECT_DOUBLE_EQ(b->state().alpha, b->state().period / 10.0);
}

TEST(Avoid, StopsAtContactDistance) {
  auto b = controller::make_avoid(test::project_params());
  b->tick(one_human(0.1), false);
  EXPECT_TRUE(b->state().released);
  EXPECT_DOUBLE_EQ(b->state().alpha, 0.0);
  b->reset();
  b->tick(one_human(0.05), false);
  EXPECT_DOUBLE_EQ(b->state().alpha, 0.0);
  EXPECT_EQ(b->state().period, 1) << "maximum attention in contact";
  b->reset();
  b->tick(one_human(0.11), false);
  EXPECT_GT(b->state().alpha, 0.0);
}

TEST(Avoid, StopsWhenTheRobotIsNotVisible) {
  auto b = controller::make_avoid(test::project_params());
  b->tick(one_human(2.0, 0.5), false);  // exactly K_visibility: not visible
  EXPECT_DOUBLE_EQ(b->state().alpha, 0.0);
  b->reset();
  b->tick(one_human(2.0, 0.9), false);
  EXPECT_DOUBLE_EQ(b->state().alpha, 0.0);
  b->reset();
  b->tick(one_human(2.0, 0.49), false);
  EXPECT_GT(b->state().alpha, 0.0);
}

TEST(Avoid, AnyHumanInTheBandWhoDoesNotSeeTheRobotStopsIt) {
  auto b = controller::make_avoid(test::project_params());
  msg::SpatialFacts f;
  f.humans = {test::human("watching", 1.0, 0.1), test::human("looking-away", 2.5, 0.9)};
  b->tick(f, false);
  EXPECT_EQ(b->state().target_human, "watching");
  EXPECT_DOUBLE_EQ(b->state().alpha, 0.0);
}

TEST(Avoid, OutsideTheInteractionSpaceAllowsFullSpeed) {
  auto b = controller::make_avoid(test::project_params());
  b->tick(one_human(3.2, 0.9), false);
  EXPECT_FALSE(b->state().released);
  EXPECT_DOUBLE_EQ(b->state().alpha, 1.0);
  EXPECT_EQ(b->state().period, 10);
}

TEST(Search, HasConstantPeriodAndIsAlwaysReleased) {
  auto b = controller::make_search(test::project_params());
  const auto activations = test::run(*b, 100, [](std::int64_t t) { return one_human(5.0 - 0.04 * t); });
  ASSERT_EQ(activations.size(), 10u);
  for (const auto& a : activations) {
    EXPECT_EQ(a.period, 10);
    EXPECT_TRUE(a.released);
  }
  b->reset();
  b->tick(msg::SpatialFacts{}, false);
  EXPECT_TRUE(b->state().released) << "SEARCH runs with nobody around";
}

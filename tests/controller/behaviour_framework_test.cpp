// The behaviour framework's equations at their boundaries: φ (Eq. 8), ρ (Eq. 9), the
// clock update (Eq. 10), relaxing when disabled, and the velocity helper.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "heed/controller/behaviour.hpp"
#include "scene.hpp"

using namespace heed;
using controller::PeriodRange;

namespace {

// A scriptable behaviour: its monitoring function returns `next`, and it counts how
// often each hook ran and remembers the last rate it saw.
class ScriptedBehaviour final : public controller::Behaviour {
 public:
  explicit ScriptedBehaviour(PeriodRange range = {1, 10}) : Behaviour(msg::BehaviourId::Track, range, 0.01) {}
  double next = 5.0;
  bool enabled = true;
  mutable int senses = 0, monitors = 0, releases = 0, motors = 0;
  mutable double last_rate = 0.0;
  mutable int last_elapsed = -1;
  mutable int last_previous_period = -1;
  mutable bool had_history = false;

 protected:
  controller::Sensing sense(const msg::SpatialFacts& facts, bool) const override {
    ++senses;
    controller::Sensing s;
    s.enabled = enabled;
    s.sigma[0] = facts.humans.empty() ? 0.0 : facts.humans.front().distance_robot_pelvis;
    if (!facts.humans.empty()) s.human = facts.humans.front().id;
    return s;
  }
  double monitor(const controller::Sensing&, const controller::History& h) const override {
    ++monitors;
    last_rate = h.rate(0);
    last_elapsed = h.elapsed_ticks;
    last_previous_period = h.previous_period;
    had_history = h.has_last;
    return next;
  }
  bool release(const controller::Sensing&, bool) const override {
    ++releases;
    return true;
  }
  double motor(const controller::Sensing&, int period) const override {
    ++motors;
    return period / 10.0;
  }
};

msg::SpatialFacts at(double d, const char* id = "h") {
  msg::SpatialFacts f;
  f.humans.push_back(test::human(id, d));
  return f;
}

}  // namespace

TEST(NormalisationEq8, InsideTheRangeTakesTheFloor) {
  const PeriodRange r{1, 10};
  EXPECT_EQ(controller::normalise_period(5.99, r), 5);
  EXPECT_EQ(controller::normalise_period(5.0, r), 5);
  EXPECT_EQ(controller::normalise_period(1.5, r), 1);
  EXPECT_EQ(controller::normalise_period(9.999, r), 9);
}

TEST(NormalisationEq8, AtTheBoundsGivesTheBounds) {
  const PeriodRange r{2, 8};
  EXPECT_EQ(controller::normalise_period(2.0, r), 2);
  EXPECT_EQ(controller::normalise_period(8.0, r), 8);
}

TEST(NormalisationEq8, BelowTheRangeClampsToPMin) {
  const PeriodRange r{2, 8};
  EXPECT_EQ(controller::normalise_period(1.999, r), 2);
  EXPECT_EQ(controller::normalise_period(-50.0, r), 2);
  EXPECT_EQ(controller::normalise_period(-std::numeric_limits<double>::infinity(), r), 2);
}

TEST(NormalisationEq8, AboveTheRangeClampsToPMax) {
  const PeriodRange r{2, 8};
  EXPECT_EQ(controller::normalise_period(8.001, r), 8);
  EXPECT_EQ(controller::normalise_period(1e9, r), 8);
  EXPECT_EQ(controller::normalise_period(std::numeric_limits<double>::infinity(), r), 8);
}

TEST(NormalisationEq8, NanAsksForMaximumAttention) {
  EXPECT_EQ(controller::normalise_period(std::nan(""), PeriodRange{3, 9}), 3);
}

TEST(TriggerEq9, FiresWhenElapsedTicksReachThePeriod) {
  EXPECT_FALSE(controller::trigger(3, 4));
  EXPECT_TRUE(controller::trigger(4, 4));
  EXPECT_TRUE(controller::trigger(5, 4));  // a period lowered from outside fires at once
}

TEST(BehaviourClock, FirstTickActivatesThenEveryPeriodTicksExactly) {
  for (int p = 1; p <= 10; ++p) {
    ScriptedBehaviour b;
    b.next = p;
    const auto activations = test::run(b, 100, [](std::int64_t) { return at(2.0); });
    ASSERT_FALSE(activations.empty());
    EXPECT_EQ(activations.front().tick, 1) << "p = " << p;
    for (std::size_t i = 1; i < activations.size(); ++i)
      EXPECT_EQ(activations[i].tick - activations[i - 1].tick, p) << "p = " << p << ", activation " << i;
    EXPECT_EQ(static_cast<int>(activations.size()), 1 + 99 / p) << "p = " << p;
    EXPECT_EQ(b.senses, static_cast<int>(activations.size()));
  }
}

TEST(BehaviourClock, PeriodAndOutputsUnchangedBetweenActivationsEq10) {
  ScriptedBehaviour b;
  b.next = 7;
  ASSERT_TRUE(b.tick(at(2.0), false));
  EXPECT_EQ(b.state().period, 7);
  EXPECT_DOUBLE_EQ(b.state().alpha, 0.7);
  b.next = 2;  // what f would now say; it must not be asked before the trigger
  for (int t = 2; t <= 7; ++t) {
    EXPECT_FALSE(b.tick(at(0.5), false)) << "tick " << t;
    EXPECT_EQ(b.state().period, 7) << "tick " << t;
    EXPECT_DOUBLE_EQ(b.state().alpha, 0.7);
    EXPECT_FALSE(b.state().activated);
    EXPECT_EQ(b.state().counter, t - 1);
  }
  EXPECT_EQ(b.monitors, 1);
  EXPECT_TRUE(b.tick(at(0.5), false));  // tick 8 = 1 + 7
  EXPECT_TRUE(b.state().activated);
  EXPECT_EQ(b.state().period, 2);
  EXPECT_EQ(b.state().counter, 0);
}

TEST(BehaviourClock, NewPeriodIsNormalisedByEq8) {
  ScriptedBehaviour b;
  b.next = 42.0;
  b.tick(at(1.0), false);
  EXPECT_EQ(b.state().period, 10);
  b.reset();
  b.next = -3.0;
  b.tick(at(1.0), false);
  EXPECT_EQ(b.state().period, 1);
  b.reset();
  b.next = 4.7;
  b.tick(at(1.0), false);
  EXPECT_EQ(b.state().period, 4);
}

TEST(BehaviourClock, DisabledBehaviourRelaxesToPMaxAndIsNotReleased) {
  ScriptedBehaviour b;
  b.next = 1;
  b.tick(at(1.0), false);
  ASSERT_EQ(b.state().period, 1);
  ASSERT_TRUE(b.state().released);
  b.enabled = false;
  ASSERT_TRUE(b.tick(at(1.0), false));
  EXPECT_EQ(b.state().period, 10);
  EXPECT_FALSE(b.state().released);
  EXPECT_FALSE(b.state().enabled);
  EXPECT_DOUBLE_EQ(b.state().alpha, 1.0);
  EXPECT_EQ(b.monitors, 1) << "f_b is not asked while disabled";
}

TEST(BehaviourClock, RateIsDeltaSigmaOverElapsedTicksTimesTick) {
  ScriptedBehaviour b;
  b.next = 5;
  b.tick(at(3.0), false);
  EXPECT_FALSE(b.had_history);
  EXPECT_DOUBLE_EQ(b.last_rate, 0.0);
  for (int t = 2; t <= 6; ++t) b.tick(at(2.9), false);  // activation at tick 6
  EXPECT_TRUE(b.had_history);
  EXPECT_EQ(b.last_elapsed, 5);
  EXPECT_EQ(b.last_previous_period, 5);
  EXPECT_NEAR(b.last_rate, -0.1 / (5 * 0.01), 1e-9);  // −2 m/s
}

TEST(BehaviourClock, RateUsesTheFactsStampsWhenTheyAdvance) {
  ScriptedBehaviour b;
  b.next = 5;
  auto f = at(3.0);
  f.stamp_ns = 1'000'000'000;
  b.tick(f, false);
  f = at(2.9);
  f.stamp_ns = 1'100'000'000;  // perception's sample is 0.1 s newer (the tick count says 0.05 s)
  for (int t = 2; t <= 6; ++t) b.tick(f, false);
  EXPECT_EQ(b.last_elapsed, 5);
  EXPECT_NEAR(b.last_rate, -1.0, 1e-9);
}

TEST(BehaviourClock, RateIsKeptWhenTheFactsSampleDidNotChange) {
  ScriptedBehaviour b;
  b.next = 1;
  auto f = at(3.0);
  f.stamp_ns = 1'000'000'000;
  b.tick(f, false);
  f = at(2.98);
  f.stamp_ns = 1'010'000'000;
  b.tick(f, false);
  EXPECT_NEAR(b.last_rate, -2.0, 1e-9);
  b.tick(f, false);  // the same sample again: no new information, keep −2 m/s
  EXPECT_NEAR(b.last_rate, -2.0, 1e-9);
}

TEST(BehaviourClock, RateIsZeroWhenTheTargetChanges) {
  ScriptedBehaviour b;
  b.next = 1;
  b.tick(at(3.0, "alice"), false);
  b.tick(at(1.0, "bob"), false);
  EXPECT_FALSE(b.had_history);
  EXPECT_DOUBLE_EQ(b.last_rate, 0.0);
}

TEST(BehaviourClock, FixedRateSensesEveryTickWhateverThePeriod) {
  ScriptedBehaviour b;
  b.next = 8;
  const auto activations = test::run(b, 50, [](std::int64_t) { return at(2.0); }, /*fixed_rate=*/true);
  EXPECT_EQ(activations.size(), 50u);
  EXPECT_EQ(b.state().period, 8) << "p_b is still computed (it sets α and the executive's comparisons)";
  EXPECT_EQ(b.last_elapsed, 1);
}

TEST(BehaviourClock, ResetReturnsToStartUp) {
  ScriptedBehaviour b;
  b.next = 3;
  b.tick(at(2.0), false);
  b.reset();
  EXPECT_EQ(b.state().period, 10);
  EXPECT_FALSE(b.state().released);
  EXPECT_TRUE(b.tick(at(2.0), false)) << "first tick after reset activates";
  EXPECT_FALSE(b.had_history);
}

TEST(Parameters, StructDefaultsEqualTheProjectFile) {
  const auto file = test::project_params();
  const controller::AttentionParams defaults;
  EXPECT_TRUE(file.validate().ok()) << file.validate().message();
  EXPECT_EQ(file.periods.min, defaults.periods.min);
  EXPECT_EQ(file.periods.max, defaults.periods.max);
  EXPECT_DOUBLE_EQ(file.track.beta, defaults.track.beta);
  EXPECT_DOUBLE_EQ(file.track.gamma, defaults.track.gamma);
  EXPECT_DOUBLE_EQ(file.track.delta, defaults.track.delta);
  EXPECT_DOUBLE_EQ(file.avoid.beta, defaults.avoid.beta);
  EXPECT_DOUBLE_EQ(file.avoid.gamma, defaults.avoid.gamma);
  EXPECT_DOUBLE_EQ(file.avoid.delta, defaults.avoid.delta);
  EXPECT_DOUBLE_EQ(file.avoid.lambda, defaults.avoid.lambda);
  EXPECT_DOUBLE_EQ(file.give.beta, defaults.give.beta);
  EXPECT_DOUBLE_EQ(file.give.gamma, defaults.give.gamma);
  EXPECT_DOUBLE_EQ(file.give.dmax_m, defaults.give.dmax_m);
  EXPECT_DOUBLE_EQ(file.receive.beta, defaults.receive.beta);
  EXPECT_DOUBLE_EQ(file.pick.dmax_m, defaults.pick.dmax_m);
  EXPECT_DOUBLE_EQ(file.tick_s, defaults.tick_s);
}

TEST(Parameters, ValidationNamesTheKeyAndTheRule) {
  controller::AttentionParams p;
  p.periods = {5, 3};
  const auto error = p.validate();
  ASSERT_FALSE(error.ok());
  EXPECT_NE(error.message().find("attention.period_max = 3"), std::string::npos) << error.message();
  controller::ExecutiveParams e;
  e.n_confirm = 0;
  ASSERT_FALSE(e.validate().ok());
  EXPECT_NE(e.validate().message().find("executive.n_confirm = 0"), std::string::npos);
}

// PICK and PLACE (SPEC §3, Eq. 14–15): linear periods up to dmax, speed p/p_max,
// enabling conditions and target choice.
#include <gtest/gtest.h>

#include <cmath>

#include "heed/controller/behaviours.hpp"
#include "scene.hpp"

using namespace heed;

namespace {

msg::SpatialFacts with_object(double d_go, double reach = 0.2) {
  msg::SpatialFacts f;
  f.objects.push_back(test::object("cup", d_go, reach));
  return f;
}

msg::SpatialFacts with_target(double d_gt, double reach = 0.2) {
  msg::SpatialFacts f;
  f.targets.push_back(test::target("basket", d_gt, reach));
  return test::holding(std::move(f), "cup");
}

template <class Facts>
void expect_linear_up_to_dmax(controller::Behaviour& b, Facts facts_at, double dmax) {
  for (int i = 0; i <= 70; ++i) {
    const double d = dmax * i / 70.0;
    b.reset();
    b.tick(facts_at(d), false);
    const int expected = std::min(10, static_cast<int>(std::floor(9.0 * d / dmax + 1.0 + 1e-12)));
    EXPECT_EQ(b.state().period, expected) << "d = " << d;
    EXPECT_DOUBLE_EQ(b.state().alpha, b.state().period / 10.0) << "Eq. 15";
  }
  for (double d : {dmax, dmax + 0.01, 2 * dmax, 2.9}) {
    b.reset();
    b.tick(facts_at(d), false);
    EXPECT_EQ(b.state().period, 10) << "beyond dmax: p_max, d = " << d;
  }
  b.reset();
  b.tick(facts_at(0.0), false);
  EXPECT_EQ(b.state().period, 1) << "at the object: p_min";
}

}  // namespace

TEST(Pick, PeriodIsLinearInDistanceUpToDmaxEq14) {
  auto b = controller::make_pick(test::project_params());
  expect_linear_up_to_dmax(*b, [](double d) { return with_object(d); }, 0.7);
}

TEST(Place, PeriodIsLinearInDistanceUpToDmax) {
  auto b = controller::make_place(test::project_params());
  expect_linear_up_to_dmax(*b, [](double d) { return with_target(d); }, 0.7);
}

TEST(Pick, IsEnabledOnlyForAFreeReachableObjectWithinRangeAndAnEmptyGripper) {
  auto b = controller::make_pick(test::project_params());
  b->tick(with_object(0.5), false);
  EXPECT_TRUE(b->state().released);
  EXPECT_EQ(b->state().target_object, "cup");

  const auto disabled = [&](msg::SpatialFacts f, const char* why) {
    b->reset();
    b->tick(f, false);
    EXPECT_FALSE(b->state().released) << why;
    EXPECT_EQ(b->state().period, 10) << why;
  };
  disabled(test::holding(with_object(0.5), "other"), "gripper holding");
  disabled(with_object(3.01), "beyond 3 m");
  disabled(with_object(0.5, 0.5), "reach cost at K_reachability");
  auto held = with_object(0.5);
  held.objects[0].holder = "alice/left";
  disabled(held, "held by a human");
  auto hidden = with_object(0.5);
  hidden.objects[0].visible = false;
  disabled(hidden, "not visible");
}

TEST(Pick, TargetsTheMostReachableObject) {
  auto b = controller::make_pick(test::project_params());
  msg::SpatialFacts f;
  f.objects = {test::object("near-awkward", 0.2, 0.45), test::object("far-easy", 0.6, 0.1),
               test::object("unreachable", 0.1, 0.9)};
  b->tick(f, false);
  EXPECT_EQ(b->state().target_object, "far-easy");
  EXPECT_EQ(b->state().period, static_cast<int>(std::floor(9 * 0.6 / 0.7 + 1)));
}

TEST(Place, IsEnabledOnlyWhileHoldingAndTargetsTheMostReachable) {
  auto b = controller::make_place(test::project_params());
  msg::SpatialFacts f;
  f.targets = {test::target("shelf", 0.3, 0.6), test::target("basket", 0.5, 0.2)};
  b->tick(f, false);
  EXPECT_FALSE(b->state().released) << "not holding";
  b->reset();
  b->tick(test::holding(f, "cup"), false);
  EXPECT_TRUE(b->state().released);
  EXPECT_EQ(b->state().target_object, "basket");
  b->reset();
  b->tick(test::holding(msg::SpatialFacts{}, "cup"), false);
  EXPECT_FALSE(b->state().released) << "no place target";
}

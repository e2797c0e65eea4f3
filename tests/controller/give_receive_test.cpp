// GIVE and RECEIVE (SPEC §3, Eq. 16–18): releasers, back-off, target hand, speed term.
#include <gtest/gtest.h>

#include "heed/controller/behaviours.hpp"
#include "scene.hpp"

using namespace heed;

namespace {

// One human at `pelvis` m whose right hand is `hand_m` from the end effector.
msg::SpatialFacts handover_scene(double pelvis, double hand_m, double visibility = 0.1, double reach = 0.2,
                                 std::string in_hand = "") {
  msg::SpatialFacts f;
  auto h = test::human("alice", pelvis, visibility);
  h.hands[1] = test::hand(reach, hand_m, in_hand);
  f.humans.push_back(h);
  f.objects.push_back(test::object("cup", 0.01, 0.1, "robot"));
  if (!in_hand.empty()) f.objects.push_back(test::object(in_hand, hand_m, 0.2, "alice/right"));
  return f;
}

msg::SpatialFacts give_scene(double pelvis, double hand_m, double visibility = 0.1, double reach = 0.2) {
  return test::holding(handover_scene(pelvis, hand_m, visibility, reach), "cup");
}

}  // namespace

TEST(Give, IsReleasedForAReachableHandOfAVisibleHumanWithin3mWhileHolding) {
  auto b = controller::make_give(test::project_params());
  b->tick(give_scene(2.0, 1.0), false);
  EXPECT_TRUE(b->state().released);
  EXPECT_EQ(b->state().target_human, "alice");
  EXPECT_EQ(b->state().target_hand, 1);
  EXPECT_EQ(b->state().target_object, "cup");
}

TEST(Give, IsReleasedInTheProximitySpaceToo) {
  auto b = controller::make_give(test::project_params());
  b->tick(give_scene(0.6, 0.3), false);
  EXPECT_TRUE(b->state().released) << "SPEC §3: within 3 m, not only (1, 3] m";
}

TEST(Give, IsNotReleasedBeyond3mOrForAnUnreachableHandOrWithAnEmptyGripper) {
  auto b = controller::make_give(test::project_params());
  const auto not_released = [&](const msg::SpatialFacts& f, const char* why) {
    b->reset();
    b->tick(f, false);
    EXPECT_FALSE(b->state().released) << why;
    EXPECT_EQ(b->state().period, 10) << why;
  };
  not_released(give_scene(3.1, 1.0), "beyond 3 m");
  not_released(give_scene(2.0, 1.0, 0.1, 0.5), "hand reach cost at K_reachability");
  not_released(handover_scene(2.0, 1.0), "gripper empty");
}

TEST(Give, NeedsTheHumanToSeeTheRobotToStart) {
  auto b = controller::make_give(test::project_params());
  for (int t = 0; t < 30; ++t) b->tick(give_scene(2.0, 1.0, 0.8), false);
  EXPECT_FALSE(b->state().released);
  EXPECT_DOUBLE_EQ(b->state().alpha, -1.0) << "Eq. 18 while not visible";
}

TEST(Give, BacksOffWhenHumanLooksAwayEq18) {
  auto b = controller::make_give(test::project_params());
  b->tick(give_scene(2.0, 0.5), false);
  ASSERT_TRUE(b->state().released);
  EXPECT_DOUBLE_EQ(b->state().alpha, b->state().period / 10.0);
  // The human looks away: GIVE stays released and asks to move back along the path.
  int t = 0;
  while (!b->tick(give_scene(2.0, 0.5, 0.7), false)) ++t;
  EXPECT_TRUE(b->state().released);
  EXPECT_DOUBLE_EQ(b->state().alpha, -1.0);
  // Looks back: forward again.
  while (!b->tick(give_scene(2.0, 0.5, 0.2), false)) ++t;
  EXPECT_GT(b->state().alpha, 0.0);
  EXPECT_LT(t, 30);
}

TEST(Give, TargetsTheLowestReachCostHandOfAnyHuman) {
  auto b = controller::make_give(test::project_params());
  msg::SpatialFacts f;
  auto alice = test::human("alice", 1.5);
  alice.hands = {test::hand(0.3, 0.8), test::hand(0.4, 0.6)};
  auto bob = test::human("bob", 2.5);
  bob.hands = {test::hand(0.45, 0.9), test::hand(0.1, 1.2)};
  auto carol = test::human("carol", 3.5);  // beyond range
  carol.hands = {test::hand(0.01, 1.0), test::hand(0.01, 1.0)};
  auto dave = test::human("dave", 1.0);    // holds something: not a receiver
  dave.hands = {test::hand(0.05, 0.5, "box"), test::hand(0.9, 0.5)};
  f.humans = {alice, bob, carol, dave};
  b->tick(test::holding(f, "cup"), false);
  EXPECT_EQ(b->state().target_human, "bob");
  EXPECT_EQ(b->state().target_hand, 1);
}

// Target commitment (behaviours/handover.hpp): two hands of about equal cost under
// noise do not flip the target at every sensing; a clearly better hand (by more than
// attention.give.hand_margin, on executive.n_confirm sensings) does take over, of this
// human or another.
TEST(Give, KeepsItsTargetHandUnlessAnotherIsClearlyMoreReachable) {
  const auto params = test::project_params();
  ASSERT_GT(params.give.hand_margin, 0.02);
  auto b = controller::make_give(params);
  const auto scene = [](double left, double right, double bob_right = 0.9) {
    msg::SpatialFacts f;
    auto erin = test::human("erin", 1.5);
    erin.hands = {test::hand(left, 0.8), test::hand(right, 0.8)};
    auto bob = test::human("bob", 1.8);
    bob.hands = {test::hand(0.9, 1.0), test::hand(bob_right, 1.0)};
    f.humans = {erin, bob};
    return test::holding(f, "cup");
  };
  const auto sense = [&](const msg::SpatialFacts& f) {
    while (!b->tick(f, false)) {
    }
  };
  sense(scene(0.20, 0.22));
  EXPECT_EQ(b->state().target_hand, 0);  // the lower one first
  const double near = params.give.hand_margin * 0.8;
  for (int i = 0; i < 10; ++i) {  // noise: the right hand now slightly lower, by less than the margin
    sense(scene(0.20 + (i % 2 ? near : 0.01), 0.20));
    EXPECT_EQ(b->state().target_human, "erin") << "sensing " << i;
    EXPECT_EQ(b->state().target_hand, 0) << "sensing " << i;
    EXPECT_TRUE(b->state().released) << "sensing " << i;
  }
  // Clearly better: a switch, on N_confirm sensings in a row (target commitment).
  for (int i = 0; i < params.target_confirm; ++i) sense(scene(0.20 + params.give.hand_margin + 0.05, 0.20));
  EXPECT_EQ(b->state().target_hand, 1);
  for (int i = 0; i < 10; ++i) sense(scene(0.50, 0.20, 0.20 - near));  // another human's hand, not clearly better
  EXPECT_EQ(b->state().target_human, "erin");
  for (int i = 0; i < params.target_confirm; ++i) sense(scene(0.50, 0.20, 0.20 - params.give.hand_margin - 0.05));
  EXPECT_EQ(b->state().target_human, "bob");
  EXPECT_EQ(b->state().target_hand, 1);
}

TEST(Receive, KeepsItsTargetHandUnderNoiseToo) {
  const auto params = test::project_params();
  auto b = controller::make_receive(params);
  const auto scene = [](double left, double right) {
    msg::SpatialFacts f;
    auto erin = test::human("erin", 1.5);
    erin.hands = {test::hand(left, 0.6, "book"), test::hand(right, 0.6, "pen")};
    f.humans = {erin};
    f.objects = {test::object("book", 0.6, 0.2, "erin/left"), test::object("pen", 0.6, 0.2, "erin/right")};
    return f;
  };
  while (!b->tick(scene(0.20, 0.25), false)) {
  }
  EXPECT_EQ(b->state().target_hand, 0);
  while (!b->tick(scene(0.25, 0.20), false)) {
  }
  EXPECT_EQ(b->state().target_hand, 0);
  EXPECT_EQ(b->state().target_object, "book");
}

TEST(Give, StillHandPeriodIsLinearInHandDistanceAndMovingHandShortensIt) {
  const auto params = test::project_params();
  // Still hand: β f¹ + (1 − β) p_max.
  for (double d : {0.0, 0.5, 1.0, 1.5}) {
    auto b = controller::make_give(params);
    b->tick(give_scene(2.0, d), false);
    const double f1 = 9.0 * d / params.give.dmax_m + 1.0;
    const double f = params.give.beta * f1 + (1 - params.give.beta) * 10.0;
    EXPECT_EQ(b->state().period, controller::normalise_period(f, params.periods)) << "d = " << d;
  }
  // Same distance at the activation, hand moving fast (v > 1 after γ): f² = p_min.
  auto still = controller::make_give(params);
  auto moving = controller::make_give(params);
  still->tick(give_scene(2.0, 0.8), false);
  moving->tick(give_scene(2.0, 0.8), false);
  const int p = moving->state().period;
  for (int t = 1; t < p; ++t) {
    still->tick(give_scene(2.0, 0.8), false);
    moving->tick(give_scene(2.0, 0.8 + (t % 2 ? 0.2 : -0.2)), false);  // jitter in between
  }
  // The activation: the hand has jumped 0.3 m in p ticks; still one has not.
  still->tick(give_scene(2.0, 0.8), false);
  moving->tick(give_scene(2.0, 0.5), false);
  ASSERT_TRUE(moving->state().activated);
  auto reference = controller::make_give(params);
  reference->tick(give_scene(2.0, 0.5), false);  // a still hand at 0.5 m
  EXPECT_LT(moving->state().period, reference->state().period);
}

TEST(Receive, IsReleasedForAnOfferingHandWhenTheGripperIsEmpty) {
  auto b = controller::make_receive(test::project_params());
  b->tick(handover_scene(1.5, 0.6, 0.1, 0.2, "book"), false);
  EXPECT_TRUE(b->state().released);
  EXPECT_EQ(b->state().target_object, "book");
  EXPECT_EQ(b->state().target_hand, 1);
}

TEST(Receive, AnOfferWhileHoldingIsEnabledButNotReleased) {
  auto b = controller::make_receive(test::project_params());
  b->tick(test::holding(handover_scene(1.5, 0.6, 0.1, 0.2, "book"), "cup"), false);
  EXPECT_TRUE(b->state().enabled) << "the executive reads this as an offer: place first";
  EXPECT_FALSE(b->state().released);
}

TEST(Receive, IsNotEnabledWithoutAnOfferedObject) {
  auto b = controller::make_receive(test::project_params());
  b->tick(handover_scene(1.5, 0.6), false);
  EXPECT_FALSE(b->state().enabled);
  EXPECT_EQ(b->state().period, 10);
}

TEST(Receive, BacksOffWhenHumanLooksAway) {
  auto b = controller::make_receive(test::project_params());
  b->tick(handover_scene(1.5, 0.6, 0.1, 0.2, "book"), false);
  ASSERT_TRUE(b->state().released);
  while (!b->tick(handover_scene(1.5, 0.6, 0.9, 0.2, "book"), false)) {
  }
  EXPECT_TRUE(b->state().released);
  EXPECT_DOUBLE_EQ(b->state().alpha, -1.0);
}

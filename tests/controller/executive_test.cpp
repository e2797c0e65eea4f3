// The executive (SPEC §4) on hand-made behaviour states: selection, ties, commitment
// and the switch rule, place-first, abort, completion, targets and α.
#include <gtest/gtest.h>

#include <string>

#include "heed/controller/executive.hpp"

using namespace heed;
using controller::Command;
using controller::Executive;
using msg::BehaviourId;
using msg::ExecutiveState;

namespace {

struct States {
  controller::BehaviourStates b{};
  States() {
    for (auto& s : b) {
      s.period = 10;
      s.released = false;
      s.enabled = false;
      s.activated = true;
      s.alpha = 1.0;
    }
  }
  msg::BehaviourState& operator[](BehaviourId id) { return b[static_cast<std::size_t>(id)]; }
  States& release(BehaviourId id, int period, double alpha = -2, std::string human = "", std::string object = "",
                  int hand = -1) {
    auto& s = (*this)[id];
    s.released = s.enabled = true;
    s.period = period;
    s.alpha = alpha == -2 ? period / 10.0 : alpha;
    s.target_human = std::move(human);
    s.target_object = std::move(object);
    s.target_hand = hand;
    return *this;
  }
  States& unrelease(BehaviourId id) {
    auto& s = (*this)[id];
    s.released = s.enabled = false;
    s.period = 10;
    s.alpha = 1.0;
    return *this;
  }
  States& activated(bool a) {
    for (auto& s : b) s.activated = a;
    return *this;
  }
};

std::string reason(const controller::ExecutiveOutput& out) { return std::string(out.reason_text()); }

}  // namespace

TEST(Executive, FromIdleStartsTheReleasedTaskWithTheShortestPeriod) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Pick, 4, -2, "", "cup").release(BehaviourId::Receive, 6, -2, "alice", "book", 1);
  const auto& out = e.step(s.b, false);
  EXPECT_EQ(out.state, ExecutiveState::Pick);
  EXPECT_EQ(out.command, Command::StartTask);
  EXPECT_EQ(out.object, "cup");
  EXPECT_NE(reason(out).find("start PICK"), std::string::npos) << reason(out);
}

TEST(Executive, TiesGoToTheHumanDirectedTask) {
  {
    Executive e({3, 3});
    States s;
    s.release(BehaviourId::Pick, 5).release(BehaviourId::Receive, 5, -2, "alice", "book", 0);
    EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Receive);
  }
  {
    Executive e({3, 3});
    States s;
    s.release(BehaviourId::Place, 5).release(BehaviourId::Give, 5, -2, "alice", "cup", 1);
    EXPECT_EQ(e.step(s.b, true).state, ExecutiveState::Give);
  }
}

TEST(Executive, CandidatesMustBeConsistentWithTheGripper) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Pick, 1).release(BehaviourId::Place, 9);
  EXPECT_EQ(e.step(s.b, true).state, ExecutiveState::Place) << "holding: PICK is no candidate";
  Executive f({3, 3});
  States t;
  t.release(BehaviourId::Give, 1).release(BehaviourId::Pick, 9);
  EXPECT_EQ(f.step(t.b, false).state, ExecutiveState::Pick) << "empty: GIVE is no candidate";
}

TEST(Executive, StaysIdleWithoutCandidates) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Search, 10).release(BehaviourId::Track, 3).release(BehaviourId::Avoid, 5);
  const auto& out = e.step(s.b, false);
  EXPECT_EQ(out.state, ExecutiveState::Idle);
  EXPECT_EQ(out.command, Command::None);
  EXPECT_DOUBLE_EQ(out.alpha, 0.5) << "α_AVOID still applies";
}

TEST(Executive, NoSwitchBelowOrAtTheThreshold) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Place, 8, -2, "", "basket");
  ASSERT_EQ(e.step(s.b, true).state, ExecutiveState::Place);
  s.release(BehaviourId::Give, 5, -2, "alice", "cup", 1);  // p_old − p_new = 3 = K: not enough
  for (int t = 0; t < 50; ++t) {
    const auto& out = e.step(s.b, true);
    EXPECT_EQ(out.state, ExecutiveState::Place) << "tick " << t;
    EXPECT_EQ(out.command, Command::None);
    EXPECT_EQ(out.pending_confirmations, 0);
  }
}

TEST(Executive, SwitchesAfterNConfirmationsAboveTheThreshold) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Place, 8, -2, "", "basket");
  ASSERT_EQ(e.step(s.b, true).state, ExecutiveState::Place);
  s.release(BehaviourId::Give, 4, -2, "alice", "cup", 1);  // 8 − 4 = 4 > 3
  for (int evaluation = 1; evaluation <= 2; ++evaluation) {
    const auto& out = e.step(s.b, true);
    EXPECT_EQ(out.state, ExecutiveState::Place) << "evaluation " << evaluation;
    EXPECT_EQ(out.pending_confirmations, evaluation);
  }
  const auto& out = e.step(s.b, true);
  EXPECT_EQ(out.state, ExecutiveState::Give);
  EXPECT_EQ(out.command, Command::Replan);
  EXPECT_EQ(out.ended, controller::TaskOutcome::Switched);
  EXPECT_EQ(out.human, "alice");
  EXPECT_EQ(out.hand, 1);
  EXPECT_EQ(out.task_switches, 1);
  EXPECT_NE(reason(out).find("switch PLACE -> GIVE"), std::string::npos) << reason(out);
}

TEST(Executive, SwitchRuleWorksBothWaysForReceiveAndPick) {
  Executive e({3, 2});
  States s;
  s.release(BehaviourId::Receive, 9, -2, "alice", "book", 0);
  ASSERT_EQ(e.step(s.b, false).state, ExecutiveState::Receive);
  s.release(BehaviourId::Pick, 2, -2, "", "cup");
  e.step(s.b, false);
  EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Pick);
  s.release(BehaviourId::Pick, 9, -2, "", "cup").release(BehaviourId::Receive, 1, -2, "alice", "book", 0);
  e.step(s.b, false);
  EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Receive);
}

TEST(Executive, SingleTickOutlierCausesNoSwitch) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Place, 8, -2, "", "basket");
  e.step(s.b, true);
  s.release(BehaviourId::Give, 6, -2, "alice", "cup", 1);
  for (int t = 0; t < 5; ++t) e.step(s.b, true);
  // One outlying sensing of GIVE: p drops to 1 for one tick, then back.
  s[BehaviourId::Give].period = 1;
  EXPECT_EQ(e.step(s.b, true).pending_confirmations, 1);
  s[BehaviourId::Give].period = 6;
  for (int t = 0; t < 50; ++t) {
    const auto& out = e.step(s.b, true);
    EXPECT_EQ(out.state, ExecutiveState::Place);
    EXPECT_EQ(out.pending_confirmations, 0);
  }
}

TEST(Executive, AnOutlierThatLastsALongPeriodCountsAsOneEvaluation) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Place, 5, -2, "", "basket");
  e.step(s.b, true);
  s.release(BehaviourId::Give, 4, -2, "alice", "cup", 1);
  e.step(s.b, true);
  // PLACE senses an outlier (period 10) and is not re-sensed for 10 ticks, while GIVE
  // is re-sensed every tick: only one evaluation has fresh data from both.
  s[BehaviourId::Place].period = 10;
  e.step(s.b, true);
  s[BehaviourId::Place].activated = false;
  for (int t = 0; t < 9; ++t) {
    const auto& out = e.step(s.b, true);
    EXPECT_EQ(out.state, ExecutiveState::Place) << "tick " << t;
    EXPECT_LE(out.pending_confirmations, 1);
  }
  s[BehaviourId::Place].activated = true;
  s[BehaviourId::Place].period = 5;
  EXPECT_EQ(e.step(s.b, true).pending_confirmations, 0);
}

TEST(Executive, PlacesFirstWhenHoldingAndAHumanOffers) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Place, 8, -2, "", "basket").release(BehaviourId::Give, 2, -2, "alice", "cup", 1);
  s[BehaviourId::Receive].enabled = true;  // bob offers a book; the gripper is full
  s[BehaviourId::Receive].target_human = "bob";
  const auto& out = e.step(s.b, true);
  EXPECT_EQ(out.state, ExecutiveState::Place);
  EXPECT_NE(reason(out).find("place first"), std::string::npos) << reason(out);
  // While the offer stands GIVE does not take over, however short its period.
  for (int t = 0; t < 10; ++t) EXPECT_EQ(e.step(s.b, true).state, ExecutiveState::Place);
  // Placed: the gripper is empty, RECEIVE is released: receive, in the same tick.
  s.unrelease(BehaviourId::Place).unrelease(BehaviourId::Give).release(BehaviourId::Receive, 5, -2, "bob", "book", 0);
  const auto& next = e.step(s.b, false);
  EXPECT_EQ(next.ended, controller::TaskOutcome::Done);
  EXPECT_EQ(next.state, ExecutiveState::Receive);
  EXPECT_EQ(next.command, Command::StartTask);
  EXPECT_EQ(next.human, "bob");
}

TEST(Executive, AbortsWhenTheHumanLeavesAndPlacesTheHeldObject) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Give, 3, -2, "alice", "cup", 1).release(BehaviourId::Place, 9, -2, "", "basket");
  ASSERT_EQ(e.step(s.b, true).state, ExecutiveState::Give);
  s.unrelease(BehaviourId::Give);  // alice walked away
  const auto& out = e.step(s.b, true);
  EXPECT_EQ(out.ended, controller::TaskOutcome::Aborted);
  EXPECT_EQ(out.state, ExecutiveState::Place);
  EXPECT_EQ(out.command, Command::Replan);
  EXPECT_NE(reason(out).find("GIVE aborted"), std::string::npos) << reason(out);
  EXPECT_NE(reason(out).find("start PLACE"), std::string::npos) << reason(out);
}

TEST(Executive, AbortWithNothingElseToDoHoldsOrStops) {
  {
    Executive e({3, 3});
    States s;
    s.release(BehaviourId::Give, 3, -2, "alice", "cup", 1);
    e.step(s.b, true);
    s.unrelease(BehaviourId::Give);
    const auto& out = e.step(s.b, true);
    EXPECT_EQ(out.state, ExecutiveState::Idle);
    EXPECT_EQ(out.command, Command::Hold) << "no place target: keep the object";
  }
  {
    Executive e({3, 3});
    States s;
    s.release(BehaviourId::Receive, 3, -2, "alice", "book", 1);
    e.step(s.b, false);
    s.unrelease(BehaviourId::Receive);
    const auto& out = e.step(s.b, false);
    EXPECT_EQ(out.state, ExecutiveState::Idle);
    EXPECT_EQ(out.command, Command::Abort);
  }
}

TEST(Executive, TaskEndsWhenTheGripperSaysSo) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Pick, 3, -2, "", "cup");
  ASSERT_EQ(e.step(s.b, false).state, ExecutiveState::Pick);
  // Grasped: PICK is no longer released (holding) but that is success, not abort.
  s.unrelease(BehaviourId::Pick).release(BehaviourId::Give, 6, -2, "alice", "cup", 1);
  const auto& out = e.step(s.b, true);
  EXPECT_EQ(out.ended, controller::TaskOutcome::Done);
  EXPECT_EQ(out.state, ExecutiveState::Give);
  EXPECT_EQ(out.command, Command::StartTask);
  EXPECT_NE(reason(out).find("PICK done"), std::string::npos) << reason(out);
  s.unrelease(BehaviourId::Give);
  const auto& given = e.step(s.b, false);
  EXPECT_EQ(given.ended, controller::TaskOutcome::Done);
  EXPECT_EQ(given.state, ExecutiveState::Idle);
  EXPECT_EQ(given.command, Command::None);
}

TEST(Executive, FollowsTheDominantBehavioursTarget) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Give, 3, -2, "alice", "cup", 1);
  e.step(s.b, true);
  EXPECT_EQ(e.step(s.b, true).command, Command::None);
  s.release(BehaviourId::Give, 3, -2, "bob", "cup", 0);
  const auto& out = e.step(s.b, true);
  EXPECT_EQ(out.command, Command::Replan);
  EXPECT_EQ(out.human, "bob");
  EXPECT_EQ(out.hand, 0);
  EXPECT_EQ(out.state, ExecutiveState::Give);
}

TEST(Executive, AlphaIsTheMinimumOfAvoidAndTheTask) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Pick, 3, -2, "", "cup").release(BehaviourId::Avoid, 6);
  EXPECT_DOUBLE_EQ(e.step(s.b, false).alpha, 0.3);
  s.release(BehaviourId::Avoid, 2);
  EXPECT_DOUBLE_EQ(e.step(s.b, false).alpha, 0.2);
  s.unrelease(BehaviourId::Avoid);
  EXPECT_DOUBLE_EQ(e.step(s.b, false).alpha, 0.3);
}

TEST(Executive, AvoidStopOverridesABackOff) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Give, 3, -1.0, "alice", "cup", 1).release(BehaviourId::Avoid, 5);
  const auto& back = e.step(s.b, true);
  EXPECT_DOUBLE_EQ(back.alpha, -1.0) << "GIVE backs off (Eq. 18)";
  EXPECT_FALSE(back.stop);
  s.release(BehaviourId::Avoid, 1, 0.0);
  const auto& out = e.step(s.b, true);
  EXPECT_TRUE(out.stop);
  EXPECT_DOUBLE_EQ(out.alpha, 0.0);
  EXPECT_EQ(out.state, ExecutiveState::Give) << "the stop does not change the task";
}

// Eq. 18 against Eq. 13: the task's human looks away, which also trips AVOID's
// visibility stop; α = min(0, −1) = −1 backs off unless a human is at contact.
TEST(Executive, GiveBacksOffWhenHumanLooksAwayDespiteAvoidsVisibilityStop) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Give, 3, 0.3, "alice", "cup", 1).release(BehaviourId::Avoid, 5);
  ASSERT_EQ(e.step(s.b, true, false).state, ExecutiveState::Give);
  s.release(BehaviourId::Give, 3, -1.0, "alice", "cup", 1).release(BehaviourId::Avoid, 5, 0.0);
  EXPECT_TRUE(Executive::backing_off(ExecutiveState::Give, s.b, false));
  const auto& back = e.step(s.b, true, false);
  EXPECT_FALSE(back.stop);
  EXPECT_DOUBLE_EQ(back.alpha, -1.0);
  const auto& contact = e.step(s.b, true, true);
  EXPECT_TRUE(contact.stop) << "a human at contact stops a back-off too";
  EXPECT_DOUBLE_EQ(contact.alpha, 0.0);
  EXPECT_FALSE(Executive::backing_off(ExecutiveState::Give, s.b, true));
  EXPECT_FALSE(Executive::backing_off(ExecutiveState::Place, s.b, false)) << "only the handover tasks back off";
}

TEST(Executive, DoesNotTakeBackWhatItJustGave) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Give, 3, -2, "alice", "cup", 1);
  ASSERT_EQ(e.step(s.b, true).state, ExecutiveState::Give);
  // Alice took the cup. RECEIVE's first sensing after it comes before perception has
  // put the cup in her hand: no offer (seen in heed eval paper p4-give-t4, where the
  // memory was then forgotten and the robot took the box straight back).
  s.unrelease(BehaviourId::Give);
  EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Idle);
  s.unrelease(BehaviourId::Receive);
  s[BehaviourId::Receive].target_object.clear();
  EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Idle);
  // Then RECEIVE sees her holding it, reachable: not taken back.
  s.release(BehaviourId::Receive, 2, -2, "alice", "cup", 1);
  for (int t = 0; t < 2 * Executive::kForgetGivenSteps; ++t)
    ASSERT_EQ(e.step(s.b, false).state, ExecutiveState::Idle) << "tick " << t;
  // She lowers the hand (RECEIVE no longer sees an offer) for 1 s, then offers the cup
  // again.
  s.unrelease(BehaviourId::Receive);
  s[BehaviourId::Receive].target_object.clear();
  for (int t = 0; t < Executive::kForgetGivenSteps; ++t) EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Idle);
  s.release(BehaviourId::Receive, 2, -2, "alice", "cup", 1);
  EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Receive) << "a new offer";
}

TEST(Executive, ForgetsWhatItGaveWhenAnotherObjectIsOffered) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Give, 3, -2, "alice", "cup", 1);
  ASSERT_EQ(e.step(s.b, true).state, ExecutiveState::Give);
  s.unrelease(BehaviourId::Give).release(BehaviourId::Receive, 2, -2, "alice", "cup", 1);
  EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Idle);
  s.release(BehaviourId::Receive, 2, -2, "bob", "book", 0);
  EXPECT_EQ(e.step(s.b, false).state, ExecutiveState::Receive) << "bob's book is not what it gave";
}

TEST(Executive, PlacesWhatItReceivedInsteadOfGivingItBack) {
  Executive e({3, 3});
  States s;
  s.release(BehaviourId::Receive, 3, -2, "alice", "book", 0);
  ASSERT_EQ(e.step(s.b, false).state, ExecutiveState::Receive);
  // Holding the book; alice's hand is now empty and near: GIVE would win on period.
  s.unrelease(BehaviourId::Receive)
      .release(BehaviourId::Give, 1, -2, "alice", "book", 0)
      .release(BehaviourId::Place, 8, -2, "", "basket");
  const auto& out = e.step(s.b, true);
  EXPECT_EQ(out.ended, controller::TaskOutcome::Done);
  EXPECT_EQ(out.state, ExecutiveState::Place);
  for (int t = 0; t < 20; ++t) EXPECT_EQ(e.step(s.b, true).state, ExecutiveState::Place) << "no switch to GIVE";
}

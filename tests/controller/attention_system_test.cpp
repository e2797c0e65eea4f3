// The whole attention tick (behaviours + executive) on scripted spatial facts: the
// pick-and-give sequence, AVOID's same-tick stop, the fixed-rate baseline, the
// published state and the per-phase activation log.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "heed/controller/attention_system.hpp"
#include "pick_and_give_script.hpp"
#include "scene.hpp"

using namespace heed;
using controller::AttentionSystem;
using msg::BehaviourId;
using msg::ExecutiveState;

namespace {

AttentionSystem make_system(bool fixed_rate = false) {
  auto params = test::project_params();
  params.fixed_rate = fixed_rate;
  return AttentionSystem(params, controller::ExecutiveParams::from_config(test::project_config()));
}

std::vector<ExecutiveState> distinct_states(AttentionSystem& system) {
  std::vector<ExecutiveState> states;
  for (int t = 0; t < test::kPickAndGiveTicks; ++t) {
    const auto& s = system.tick(test::pick_and_give_facts(t), t * 10'000'000LL);
    if (states.empty() || states.back() != s.state) states.push_back(s.state);
  }
  return states;
}

const msg::BehaviourState& of(const msg::AttentionState& s, BehaviourId id) {
  return s.behaviours[static_cast<std::size_t>(id)];
}

// Records what AVOID's bypass delivered and what the system had published by then.
struct RecordingListener final : controller::StopListener {
  const AttentionSystem* system = nullptr;
  bool stop = false;
  double alpha = 1.0;
  std::int64_t published_tick_when_called = -1;
  int calls = 0;
  void on_avoid(bool s, double a) override {
    stop = s;
    alpha = a;
    published_tick_when_called = system->state().tick;
    ++calls;
  }
};

}  // namespace

TEST(AttentionSystem, PickAndGiveSequenceRunsPickThenGiveThenIdle) {
  auto system = make_system();
  const auto states = distinct_states(system);
  EXPECT_EQ(states, (std::vector<ExecutiveState>{ExecutiveState::Pick, ExecutiveState::Give, ExecutiveState::Idle}));
  EXPECT_EQ(system.executive().task_switches, 0);
}

TEST(AttentionSystem, FixedRateBaselineMakesTheSameDecisions) {
  auto adaptive = make_system(false);
  auto fixed = make_system(true);
  EXPECT_EQ(distinct_states(adaptive), distinct_states(fixed));
}

TEST(AttentionSystem, FixedRateActivatesEveryBehaviourEveryTick) {
  auto system = make_system(true);
  for (int t = 0; t < 300; ++t) {
    const auto& s = system.tick(test::pick_and_give_facts(t), t);
    EXPECT_TRUE(s.fixed_rate);
    for (const auto& b : s.behaviours) EXPECT_TRUE(b.activated) << "tick " << t;
  }
  for (int b = 0; b < msg::kBehaviourCount; ++b)
    EXPECT_EQ(system.log().activations(static_cast<BehaviourId>(b)), 300);
  EXPECT_EQ(system.log().ticks(), 300);
}

TEST(AttentionSystem, AdaptiveModeActivatesLessThanTheBaseline) {
  auto adaptive = make_system(false);
  auto fixed = make_system(true);
  for (int t = 0; t < test::kPickAndGiveTicks; ++t) {
    adaptive.tick(test::pick_and_give_facts(t), t);
    fixed.tick(test::pick_and_give_facts(t), t);
  }
  EXPECT_LT(adaptive.log().total_activations(), fixed.log().total_activations() / 2);
  EXPECT_EQ(adaptive.log().activations(BehaviourId::Search), test::kPickAndGiveTicks / 10);
}

TEST(AttentionSystem, AvoidStopOverridesAnyTaskWithinTheSameTick) {
  auto system = make_system();
  RecordingListener listener;
  listener.system = &system;
  system.set_stop_listener(&listener);
  int t = 0;
  for (; t < 600; ++t) system.tick(test::pick_and_give_facts(t), t);
  ASSERT_EQ(system.state().state, ExecutiveState::Give);
  // Alice lunges into contact; find the first tick on which AVOID says stop.
  for (;; ++t) {
    auto facts = test::pick_and_give_facts(t);
    facts.humans[0].distance_robot_pelvis = 0.05;
    facts.humans[0].distance_human_robot = 0.0;
    const auto& s = system.tick(facts, t);
    if (!of(s, BehaviourId::Avoid).activated) {
      EXPECT_FALSE(listener.stop) << "AVOID has not sensed it yet";
      continue;
    }
    EXPECT_TRUE(listener.stop);
    EXPECT_DOUBLE_EQ(listener.alpha, 0.0);
    EXPECT_EQ(listener.published_tick_when_called, s.tick - 1) << "delivered before the executive decided";
    EXPECT_DOUBLE_EQ(s.alpha, 0.0);
    EXPECT_TRUE(system.executive().stop);
    EXPECT_EQ(s.state, ExecutiveState::Give) << "the stop needs no task decision";
    break;
  }
  EXPECT_EQ(listener.calls, static_cast<int>(system.state().tick));
}

// The human GIVE serves looks away: AVOID's visibility case (Eq. 13) says 0, GIVE says
// −1 (Eq. 18); α = min(0, −1) backs off along the path, and the listener is not told
// to stop (executive.hpp). Before GIVE (PICK) the same look stops the arm.
TEST(AttentionSystem, GiveBacksOffButOtherTasksStopWhenTheRobotIsNotVisible) {
  auto system = make_system();
  RecordingListener listener;
  listener.system = &system;
  system.set_stop_listener(&listener);
  int t = 0;
  for (; t < 600; ++t) system.tick(test::pick_and_give_facts(t), t);
  ASSERT_EQ(system.state().state, ExecutiveState::Give);
  for (int k = 0; k < 12; ++k, ++t) {
    auto facts = test::pick_and_give_facts(t);
    facts.humans[0].visibility_of_robot = 0.95;  // looks away
    system.tick(facts, t);
  }
  EXPECT_DOUBLE_EQ(system.state().alpha, -1.0);
  EXPECT_FALSE(system.executive().stop);
  EXPECT_FALSE(listener.stop);

  // Before GIVE (PICK, alice at about 2.3 m, not the task's human): she stops the arm
  // when its remaining path passes within her reach (SPEC §3, behaviours/avoid.cpp),
  // and only slows it when the path stays away from her.
  for (const bool path_near_her : {true, false}) {
    auto picking = make_system();
    int u = 0;
    for (; u < 240; ++u) picking.tick(test::pick_and_give_facts(u), u);  // alice within 3 m, the cup not yet held
    ASSERT_EQ(picking.state().state, ExecutiveState::Pick);
    for (int k = 0; k < 12; ++k, ++u) {
      auto facts = test::pick_and_give_facts(u);
      facts.humans[0].visibility_of_robot = 0.95;
      const std::vector<msg::Vec3> path = {{0.5, 0.0, 0.1}, {path_near_her ? facts.humans[0].pelvis[0] - 0.5 : 0.6, 0.0, 0.3}};
      picking.set_arm_path(path);
      picking.tick(facts, u);
    }
    if (path_near_her) {
      EXPECT_DOUBLE_EQ(picking.state().alpha, 0.0);
      EXPECT_TRUE(picking.executive().stop);
    } else {
      EXPECT_GT(picking.state().alpha, 0.0) << "a bystander who looks away slows the arm, never holds it";
      EXPECT_FALSE(picking.executive().stop);
    }
  }
}

TEST(AttentionSystem, PublishesTheTaskTripleReasonAndBehaviourStates) {
  auto system = make_system();
  for (int t = 0; t < 500; ++t) system.tick(test::pick_and_give_facts(t), 1000 + t);
  const auto& s = system.state();
  EXPECT_EQ(s.tick, 500);
  EXPECT_EQ(s.stamp_ns, 1499);
  EXPECT_EQ(s.state, ExecutiveState::Give);
  EXPECT_EQ(s.task_human, "alice");
  EXPECT_EQ(s.task_object, "cup");
  EXPECT_NE(s.switch_reason.find("PICK done"), std::string::npos) << s.switch_reason;
  EXPECT_TRUE(of(s, BehaviourId::Give).released);
  EXPECT_EQ(of(s, BehaviourId::Give).target_hand, 1);
  EXPECT_FALSE(of(s, BehaviourId::Pick).released);
  EXPECT_LE(s.alpha, of(s, BehaviourId::Give).alpha);
  EXPECT_LE(s.alpha, of(s, BehaviourId::Avoid).alpha);
}

TEST(AttentionSystem, ActivationLogCountsPerPhase) {
  auto system = make_system();
  for (int t = 0; t < test::kPickAndGiveTicks; ++t) system.tick(test::pick_and_give_facts(t), t);
  const auto& log = system.log();
  const auto phases = log.phases();
  ASSERT_EQ(phases.size(), 3u);
  EXPECT_EQ(phases[0].task, ExecutiveState::Pick);
  EXPECT_EQ(phases[0].object, "cup");
  EXPECT_EQ(phases[0].outcome, controller::TaskOutcome::Done);
  EXPECT_EQ(phases[1].task, ExecutiveState::Give);
  EXPECT_EQ(phases[1].human, "alice");
  EXPECT_EQ(phases[1].outcome, controller::TaskOutcome::Done);
  EXPECT_EQ(phases[2].task, ExecutiveState::Idle);
  EXPECT_EQ(phases[2].outcome, controller::TaskOutcome::Running);
  std::int64_t ticks = 0;
  std::array<std::int64_t, msg::kBehaviourCount> sums{};
  for (const auto& p : phases) {
    ticks += p.ticks;
    for (std::size_t b = 0; b < sums.size(); ++b) sums[b] += p.activations[b];
    EXPECT_GE(p.velocity_attenuation(), 0.0);
    EXPECT_LE(p.dominant_activation_rate(), 1.0);
  }
  EXPECT_EQ(ticks, log.ticks());
  EXPECT_EQ(sums, log.totals());
  EXPECT_EQ(phases[0].ticks + phases[0].start_tick - 1, 300) << "PICK ends when the gripper holds";
  EXPECT_GT(phases[1].dominant_activation_rate(), 0.0);
  EXPECT_LT(phases[1].dominant_activation_rate(), 1.0);
}

TEST(AttentionSystem, ResetStartsOver) {
  auto system = make_system();
  for (int t = 0; t < 400; ++t) system.tick(test::pick_and_give_facts(t), t);
  system.reset();
  EXPECT_EQ(system.state().state, ExecutiveState::Idle);
  EXPECT_EQ(system.log().ticks(), 0);
  EXPECT_EQ(distinct_states(system),
            (std::vector<ExecutiveState>{ExecutiveState::Pick, ExecutiveState::Give, ExecutiveState::Idle}));
}

TEST(AttentionSystem, RejectsInconsistentParametersAtStartUp) {
  auto params = test::project_params();
  params.periods = {8, 2};
  EXPECT_THROW(AttentionSystem(params, controller::ExecutiveParams{}), config::ConfigError);
}

TEST(AttentionSystem, AbortsTheHandoverWhenTheHumanLeavesAndPlacesTheCup) {
  auto system = make_system();
  int t = 0;
  for (; t < 450; ++t) system.tick(test::pick_and_give_facts(t), t);
  ASSERT_EQ(system.state().state, ExecutiveState::Give);
  // Alice walks off at 2 m/s while the robot still holds the cup.
  bool aborted = false;
  for (int k = 0; k < 200 && !aborted; ++k, ++t) {
    auto facts = test::pick_and_give_facts(t);
    auto& alice = facts.humans[0];
    alice.distance_robot_pelvis = 1.5 + 0.02 * k;
    alice.distance_human_robot = alice.distance_robot_pelvis - 0.6;
    alice.hands[1].distance_to_ee = 0.6 + 0.02 * k;
    system.tick(facts, t);
    const auto& e = system.executive();
    if (e.ended == controller::TaskOutcome::Aborted) {
      aborted = true;
      EXPECT_GT(alice.distance_robot_pelvis, 3.0) << "released within 3 m";
      EXPECT_EQ(e.state, ExecutiveState::Place) << "holding: place it";
      EXPECT_EQ(e.command, controller::Command::Replan);
      EXPECT_EQ(e.object, "basket");
      EXPECT_NE(system.state().switch_reason.find("GIVE aborted"), std::string::npos);
    }
  }
  EXPECT_TRUE(aborted);
}

TEST(AttentionSystem, PlacesFirstWhenAHumanOffersWhileHoldingThenReceives) {
  auto system = make_system();
  const auto scene = [](bool holding) {
    msg::SpatialFacts f;
    auto bob = test::human("bob", 1.4);
    bob.hands[0] = test::hand(0.2, 0.7, "book");
    bob.hands[1] = test::hand(0.3, 0.8);  // an empty hand too: GIVE would be possible
    f.humans.push_back(bob);
    f.objects.push_back(test::object("book", 0.7, 0.3, "bob/left"));
    f.objects.push_back(test::object("cup", holding ? 0.01 : 0.4, 0.2, holding ? "robot" : "basket"));
    f.targets.push_back(test::target("basket", 0.6, 0.3));
    return holding ? test::holding(f, "cup") : f;
  };
  for (int t = 0; t < 30; ++t) system.tick(scene(true), t);
  EXPECT_EQ(system.state().state, ExecutiveState::Place);
  EXPECT_NE(system.state().switch_reason.find("place first"), std::string::npos) << system.state().switch_reason;
  for (int t = 30; t < 60; ++t) system.tick(scene(false), t);  // placed
  EXPECT_EQ(system.state().state, ExecutiveState::Receive);
  EXPECT_EQ(system.state().task_human, "bob");
  EXPECT_EQ(system.state().task_object, "book");
}

TEST(AttentionSystem, DoesNotTakeTheCupBackFromTheHumanWhoJustTookIt) {
  auto system = make_system();
  for (int t = 0; t < 900; ++t) {
    auto facts = test::pick_and_give_facts(t);
    if (t >= 700) facts.humans[0].hands[1].reach_cost = 0.2;  // keeps the hand up, cup in it
    const auto& s = system.tick(facts, t);
    if (t >= 700) {
      EXPECT_NE(s.state, ExecutiveState::Receive) << "tick " << t;
    }
  }
  EXPECT_TRUE(system.state().behaviours[static_cast<std::size_t>(BehaviourId::Receive)].released)
      << "RECEIVE does see an offer; the executive knows better";
}

// Seeded randomised properties of the attention tick on random (but smoothly
// evolving, with occasional jumps) scenes: periods always in range, α_b and α in
// [−1, 1], α ≤ α_AVOID, AVOID's stop gives α = 0, the executive's state agrees with the
// gripper and its dominant behaviour is released.
//   HEED_TEST_SEED=<n>   reproduce a run (the seed is printed)
//   HEED_TEST_COUNT=<n>  number of random scenes (default 40, 400 ticks each)
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <random>

#include "heed/controller/attention_system.hpp"
#include "scene.hpp"
#include "../lib/test_seed.hpp"

using namespace heed;

namespace {


struct RandomScene {
  std::mt19937_64 rng;
  msg::SpatialFacts facts;

  explicit RandomScene(std::uint64_t seed) : rng(seed) {
    std::uniform_int_distribution<int> humans(0, 4), objects(0, 20), targets(0, 2);
    const int nh = humans(rng), no = objects(rng), nt = targets(rng);
    for (int i = 0; i < nh; ++i) {
      auto h = test::human("h" + std::to_string(i), u(0.0, 6.0), u(0, 1));
      h.tracked = u(0, 1) < 0.9;
      for (auto& hand : h.hands) hand = test::hand(u(0, 1), u(0, 3), u(0, 1) < 0.2 ? "obj" + std::to_string(i) : "");
      facts.humans.push_back(h);
    }
    for (int i = 0; i < no; ++i) facts.objects.push_back(test::object("o" + std::to_string(i), u(0, 3.5), u(0, 1)));
    for (int i = 0; i < nt; ++i) facts.targets.push_back(test::target("t" + std::to_string(i), u(0, 1.5), u(0, 1)));
  }

  double u(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  double walk(double x, double step, double lo, double hi) {
    x += u(-step, step);
    if (u(0, 1) < 0.01) x = u(lo, hi);  // a jump (sensor outlier, a new track)
    return std::clamp(x, lo, hi);
  }

  const msg::SpatialFacts& next() {
    for (auto& h : facts.humans) {
      h.distance_robot_pelvis = walk(h.distance_robot_pelvis, 0.03, 0.0, 6.0);
      h.distance_human_robot = std::max(0.0, h.distance_robot_pelvis - 0.4);
      h.visibility_of_robot = walk(h.visibility_of_robot, 0.05, 0.0, 1.0);
      for (auto& hand : h.hands) {
        hand.reach_cost = walk(hand.reach_cost, 0.05, 0.0, 1.0);
        hand.distance_to_ee = walk(hand.distance_to_ee, 0.03, 0.0, 3.0);
      }
    }
    for (auto& o : facts.objects) o.distance_to_gripper = walk(o.distance_to_gripper, 0.01, 0.0, 3.5);
    for (auto& t : facts.targets) t.distance_to_gripper = walk(t.distance_to_gripper, 0.01, 0.0, 1.5);
    if (u(0, 1) < 0.01) {
      const bool hold = facts.gripper != msg::GripperState::Holding;
      facts.gripper = hold ? msg::GripperState::Holding : msg::GripperState::Open;
      facts.held_object = hold && !facts.objects.empty() ? facts.objects.front().id : "";
    }
    return facts;
  }
};

}  // namespace

TEST(AttentionProperties, PeriodsInRangeAlphaBoundedAndBelowAvoidOnRandomScenes) {
  const std::uint64_t seed = heed::test::seed(std::random_device{}(), "AttentionProperties");
  const int scenes = heed::test::count(40);
  std::cout << "scenes: " << scenes << std::endl;
  RecordProperty("seed", std::to_string(seed));
  const auto params = test::project_params();
  const auto exec = controller::ExecutiveParams::from_config(test::project_config());
  for (int scene = 0; scene < scenes; ++scene) {
    const std::uint64_t scene_seed = seed + static_cast<std::uint64_t>(scene);
    SCOPED_TRACE("HEED_TEST_SEED=" + std::to_string(seed) + ", scene " + std::to_string(scene));
    RandomScene random(scene_seed);
    auto p = params;
    p.fixed_rate = scene % 5 == 4;
    controller::AttentionSystem system(p, exec);
    for (int t = 0; t < 400; ++t) {
      const auto& facts = random.next();
      const auto& s = system.tick(facts, t);
      const auto& e = system.executive();
      for (int b = 0; b < msg::kBehaviourCount; ++b) {
        const auto& bs = s.behaviours[static_cast<std::size_t>(b)];
        ASSERT_GE(bs.period, p.periods.min) << "behaviour " << b << " tick " << t;
        ASSERT_LE(bs.period, p.periods.max) << "behaviour " << b << " tick " << t;
        ASSERT_GE(bs.alpha, -1.0);
        ASSERT_LE(bs.alpha, 1.0);
        if (!p.fixed_rate) {
          ASSERT_LT(bs.counter, bs.period) << "behaviour " << b << " tick " << t;
        }
      }
      ASSERT_GE(s.alpha, -1.0) << "tick " << t;
      ASSERT_LE(s.alpha, 1.0) << "tick " << t;
      ASSERT_LE(s.alpha, e.alpha_avoid) << "tick " << t;
      if (e.stop) {
        ASSERT_EQ(s.alpha, 0.0) << "tick " << t;
      }
      const bool holding = facts.gripper == msg::GripperState::Holding;
      switch (s.state) {
        case msg::ExecutiveState::Pick:
        case msg::ExecutiveState::Receive: ASSERT_FALSE(holding) << "tick " << t; break;
        case msg::ExecutiveState::Place:
        case msg::ExecutiveState::Give: ASSERT_TRUE(holding) << "tick " << t; break;
        case msg::ExecutiveState::Idle: break;
      }
      if (s.state != msg::ExecutiveState::Idle) {
        ASSERT_TRUE(s.behaviours[static_cast<std::size_t>(msg::dominant_of(s.state))].released)
            << "tick " << t;
      }
    }
  }
}

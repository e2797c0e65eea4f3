// A scripted pick-and-give sequence (open loop, no physics): the same spatial facts
// for the attentional system and the fixed-rate baseline.
//
// 10 ms ticks, 11 s. The robot approaches a cup (d_go 0.7 → 0 m, ticks 0–300) and
// holds it from tick 300. Alice walks in from 6 m at 1.5 m/s and stops at 1.5 m (tick
// 300), her right hand raised (reachable) from tick 250, 0.9 m from the end effector;
// from tick 300 the arm moves toward it (0.9 m → 5 cm by tick 600); she takes the cup
// at tick 700, lowers her hand, and walks away, back turned, from tick 800. A basket
// is always 0.6 m from the gripper. Expected executive: PICK, then GIVE, then IDLE. `extra_humans`
// watchers stand still at 3.5–4.5 m (hands down) and `extra_objects` unreachable
// objects lie on the table: the crowded scene of the benchmark.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include "heed/core/messages.hpp"

namespace heed::test {

inline constexpr int kPickAndGiveTicks = 1100;

struct PickAndGiveOptions {
  int extra_humans = 0;
  int extra_objects = 0;
};

inline double alice_pelvis(int t) {
  if (t < 800) return std::max(1.5, 6.0 - 1.5 * t / 100.0);
  return 1.5 + 1.0 * (t - 800) / 100.0;
}

inline double alice_hand_to_ee(int t) {
  if (t < 300) return alice_pelvis(t) - 0.6;
  if (t < 600) return 0.9 - 0.85 * (t - 300) / 300.0;
  if (t < 800) return 0.05;
  return 0.05 + 1.0 * (t - 800) / 100.0;
}

inline msg::SpatialFacts pick_and_give_facts(int t, const PickAndGiveOptions& options = {}) {
  msg::SpatialFacts f;
  f.stamp_ns = static_cast<std::int64_t>(t) * 10'000'000;
  const bool holding = t >= 300 && t < 700;
  const bool given = t >= 700;

  msg::HumanFacts alice;
  alice.id = "alice";
  alice.tracked = alice_pelvis(t) <= 6.0;
  alice.distance_robot_pelvis = alice_pelvis(t);
  alice.pelvis = {alice_pelvis(t), 0.0, 0.0};
  alice.distance_human_robot = std::max(0.0, alice_pelvis(t) - 0.6);
  alice.visibility_of_robot = t < 800 ? 0.1 : 0.9;  // turns her back to leave
  alice.hands[0].reach_cost = 0.8;
  alice.hands[0].distance_to_ee = alice_hand_to_ee(t) + 0.3;
  alice.hands[1].reach_cost = (t >= 250 && t < 700) ? 0.2 : 0.8;
  alice.hands[1].distance_to_ee = alice_hand_to_ee(t);
  if (given) alice.hands[1].holding = "cup";
  f.humans.push_back(alice);

  for (int i = 0; i < options.extra_humans; ++i) {
    msg::HumanFacts h;
    h.id = "watcher-" + std::to_string(i);
    h.tracked = true;
    h.distance_robot_pelvis = 3.5 + 0.5 * i;
    h.distance_human_robot = h.distance_robot_pelvis - 0.6;
    h.visibility_of_robot = 0.2;
    h.hands[0].reach_cost = h.hands[1].reach_cost = 0.9;
    h.hands[0].distance_to_ee = h.hands[1].distance_to_ee = h.distance_robot_pelvis;
    f.humans.push_back(h);
  }

  msg::ObjectFacts cup;
  cup.id = "cup";
  cup.visible = true;
  cup.distance_to_gripper = t < 300 ? 0.7 * (1.0 - t / 300.0) : (holding ? 0.01 : 0.5);
  cup.robot_reach_cost = 0.2;
  cup.pose.position = {0.5, -0.15, 0.05};  // on the table, away from the basket (PICK skips placed objects)
  cup.holder = holding ? "robot" : (given ? "alice/right" : "");
  f.objects.push_back(cup);
  for (int i = 0; i < options.extra_objects; ++i) {
    msg::ObjectFacts o;
    o.id = "clutter-" + std::to_string(i);
    o.visible = true;
    o.distance_to_gripper = 0.3 + 0.1 * i;
    o.robot_reach_cost = 0.6 + 0.01 * i;  // unreachable: K_reachability = 0.5
    f.objects.push_back(o);
  }

  msg::TargetFacts basket;
  basket.id = "basket";
  basket.distance_to_gripper = 0.6;
  basket.robot_reach_cost = 0.3;
  basket.pose.position = {0.35, 0.35, 0.05};
  f.targets.push_back(basket);

  f.gripper = holding ? msg::GripperState::Holding : msg::GripperState::Open;
  f.held_object = holding ? "cup" : "";
  return f;
}

}  // namespace heed::test

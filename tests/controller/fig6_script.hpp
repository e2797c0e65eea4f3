// A replica of the paper's Fig. 6 (execution of GIVE), as scripted spatial facts.
//
// The robot holds a cup at its carry pose. A human walks in from 5 m and stops at
// 1.8 m (tick 200); at tick 230 they raise a hand (reachable): GIVE is released and
// the arm moves toward the hand at 0.5 m/s (hand–EE distance 1.6 → 0.8 m). Ticks
// 390–450: abrupt hand movements (±5 cm at 5 Hz, up to 1.6 m/s). Ticks 450–600: the
// hand is still. Ticks 600–700: the final approach to 3 cm; 700–760: the human grasps
// (hand still at 3 cm); at tick 760 they take the cup (the gripper opens).
// Expected, as in the paper: p_max before the release; the period shortening during
// the approach; a high-frequency burst during the abrupt movements, attenuated when
// the hand is still; the final high frequency of the exchange.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "heed/controller/behaviours.hpp"
#include "heed/core/messages.hpp"

namespace heed::test {

inline constexpr int kFig6Ticks = 800;

inline double fig6_pelvis(int t) { return t < 200 ? 5.0 - 3.2 * t / 200.0 : 1.8; }

// Hand–end-effector distance c_dist(hand, ee) at tick t, m.
inline double fig6_hand_distance(int t) {
  if (t < 230) return fig6_pelvis(t) - 0.2;
  if (t < 390) return 1.6 - 0.8 * (t - 230) / 160.0;  // the arm approaches at 0.5 m/s
  if (t < 450) return 0.8 + 0.05 * std::sin(2 * std::numbers::pi * (t - 390) / 20.0);  // abrupt movements
  if (t < 600) return 0.8;                                                             // still
  if (t < 700) return 0.8 - 0.77 * (t - 600) / 100.0;                                  // final approach
  return 0.03;                                                                         // grasp
}

inline msg::SpatialFacts fig6_facts(int t) {
  msg::SpatialFacts f;
  f.stamp_ns = static_cast<std::int64_t>(t) * 10'000'000;
  msg::HumanFacts h;
  h.id = "alice";
  h.tracked = true;
  h.distance_robot_pelvis = fig6_pelvis(t);
  h.distance_human_robot = std::max(0.0, h.distance_robot_pelvis - 0.5);
  h.visibility_of_robot = 0.1;
  h.hands[0].reach_cost = 0.9;
  h.hands[0].distance_to_ee = fig6_hand_distance(t) + 0.3;
  h.hands[1].reach_cost = t < 230 ? 0.9 : 0.2;
  h.hands[1].distance_to_ee = fig6_hand_distance(t);
  f.humans.push_back(h);
  const bool taken = t >= 760;
  msg::ObjectFacts cup;
  cup.id = "cup";
  cup.visible = true;
  cup.distance_to_gripper = taken ? 0.2 : 0.01;
  cup.robot_reach_cost = 0.1;
  cup.holder = taken ? "alice/right" : "robot";
  f.objects.push_back(cup);
  f.gripper = taken ? msg::GripperState::Open : msg::GripperState::Holding;
  f.held_object = taken ? "" : "cup";
  return f;
}

struct Fig6Row {
  int tick = 0;
  bool activated = false;
  bool released = false;
  int period = 0;
  double hand_distance_m = 0.0;
  double hand_speed_mps = 0.0;  // |d(hand distance)/dt| of the script
};

inline std::vector<Fig6Row> run_fig6(const controller::AttentionParams& params) {
  auto give = controller::make_give(params);
  std::vector<Fig6Row> rows;
  rows.reserve(kFig6Ticks);
  for (int t = 0; t < kFig6Ticks; ++t) {
    give->tick(fig6_facts(t), false);
    const auto& s = give->state();
    const double speed = t == 0 ? 0.0 : std::abs(fig6_hand_distance(t) - fig6_hand_distance(t - 1)) / params.tick_s;
    rows.push_back({t, s.activated, s.released, s.period, fig6_hand_distance(t), speed});
  }
  return rows;
}

}  // namespace heed::test

// What GIVE and RECEIVE share: the hand they attend to, σ, Eq. 16–18 and the releaser.
//
//   σ = ⟨c_dist(r, p), c_visib(h, r), c_dist(hand, ee), c_reach(h, hand), d_go⟩ of the
//   hand (of any tracked human whose pelvis is within attention.give.range_m) with the
//   lowest reachability cost among the hands that qualify (GIVE: empty hands; RECEIVE:
//   hands holding an object). SPEC §3: released within 3 m, not only in (1, 3] m.
//
//   Target commitment (SPEC §7, behaviours/common.hpp): the behaviour keeps the
//   hand it attended to at its previous sensing while that hand still qualifies, and
//   moves to another hand (of the same or another human) only when that hand is
//   clearly more reachable, c_reach(other) < c_reach(current) − p.hand_margin, on
//   executive.n_confirm sensings in a row. The executive's commitment (K_new_old,
//   N_confirm) is about conflicting behaviours; a change of hand is not a change of
//   task, but without this two hands of about equal cost (a person standing squarely
//   in front of the robot, hands at their sides) would flip under sensor noise at
//   every sensing, and each flip restarts the hand's σ history (Eq. 17's speed) and
//   the handover motion. A hand that no longer qualifies (withdrawn, emptied, its
//   person gone) gives way at once. A (task, human, object) that failed
//   (task_recovery.hpp) ranks below every one that has not.
//
//   Releaser: the hand is reachable (σ4 < K_reachability), the gripper allows it, and
//   the human sees the robot (σ2 < K_visibility) — needed to *release* the motor
//   schema; once released, the human looking away does not unrelease it (that would
//   abort the handover and make Eq. 18's second case unreachable): α becomes −1 and
//   the arm backs off along its trajectory until the human looks again. The hand
//   leaving reach, the human leaving the range or the gripper changing unrelease it.
//
//   f = β·f¹(σ3) + (1 − β)·f²(σ3) (Eq. 16): f¹ linear in the hand distance (as Eq. 14,
//   with its own dmax); f² = (p_max − p_min)(1 − v) + p_min for v ≤ 1, p_min above
//   (Eq. 17), v = γ·|dσ3/dt| the normalised hand speed (γ in s/m, dσ3/dt in m/s).
//   α = p / p_max if σ2 < K_visibility, else −1 (Eq. 18).
#pragma once

#include <cmath>
#include <string_view>

#include "behaviours/common.hpp"
#include "heed/controller/attention_params.hpp"
#include "heed/controller/behaviour.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller::detail {

enum class HandWanted { Empty, Holding };

struct HandoverModel {
  HandoverParams p;
  PeriodRange range;
  double k_visibility;
  double k_reach;
  msg::ExecutiveState task;  // Give or Receive: the triple's task, for the failed ones
  const BehaviourContext* context;
  TargetCommitment commitment;

  HandoverModel(const HandoverParams& params, const AttentionParams& attention, msg::ExecutiveState task_state,
                const BehaviourContext* behaviour_context)
      : p(params),
        range(attention.periods),
        k_visibility(attention.visibility_threshold),
        k_reach(attention.reach_threshold),
        task(task_state),
        context(behaviour_context),
        commitment(params.hand_margin, attention.target_confirm) {}

  // Fills σ and the target from the best hand; `enabled` when one exists and is
  // reachable. The caller sets gripper_ready and the target object.
  // `previous_human` / `previous_hand`: the target of the previous sensing (the
  // behaviour's state before this activation), kept unless another hand is better
  // (see the header comment). `held_object`: GIVE's object (the hand's own for RECEIVE).
  Sensing sense_hand(const msg::SpatialFacts& facts, HandWanted wanted, std::string_view previous_human,
                     int previous_hand, std::string_view held_object, const msg::HandFacts** chosen = nullptr) const {
    Sensing s;
    const msg::HumanFacts* best_human = nullptr;
    int best_hand = -1;
    int best_rank = 0;  // task_recovery.hpp: 0 never failed, 1 failed and due, 2 waiting
    const msg::HumanFacts* kept_human = nullptr;  // the previous target, if it still qualifies
    int kept_rank = 0;
    for (const auto& human : facts.humans) {
      if (!human.tracked || human.distance_robot_pelvis > p.range_m) continue;
      for (int h = 0; h < 2; ++h) {
        const auto& hand = human.hands[static_cast<std::size_t>(h)];
        if ((wanted == HandWanted::Holding) == hand.holding.empty()) continue;
        const int rank = context != nullptr && context->recovery != nullptr
                             ? context->recovery->rank(task, human.id,
                                                       wanted == HandWanted::Holding ? std::string_view(hand.holding)
                                                                                     : held_object)
                             : 0;
        if (h == previous_hand && human.id == previous_human) {
          kept_human = &human;
          kept_rank = rank;
        }
        if (best_human == nullptr || rank < best_rank ||
            (rank == best_rank &&
             hand.reach_cost < best_human->hands[static_cast<std::size_t>(best_hand)].reach_cost)) {
          best_human = &human;
          best_hand = h;
          best_rank = rank;
        }
      }
    }
    if (best_human == nullptr) return s;
    if (kept_human != nullptr && (kept_human != best_human || best_hand != previous_hand)) {
      const double kept_cost = kept_human->hands[static_cast<std::size_t>(previous_hand)].reach_cost;
      const double best_cost = best_human->hands[static_cast<std::size_t>(best_hand)].reach_cost;
      // A kept hand out of reach (c_reach ≥ K_reachability: the enabling condition
      // fails for it) or ranked below the best gives way at once.
      const bool kept_ok = kept_rank <= best_rank && kept_cost < k_reach;
      if (commitment.keep(kept_ok, kept_cost, best_human->id, best_hand, best_cost, kept_human->id, previous_hand)) {
        best_human = kept_human;
        best_hand = previous_hand;
      }
    } else {
      commitment.keep(false, 0.0, "", -1, 0.0, "", -1);
    }
    const auto& hand = best_human->hands[static_cast<std::size_t>(best_hand)];
    if (chosen != nullptr) *chosen = &hand;
    s.sigma[0] = best_human->distance_robot_pelvis;  // σ[1] = c_dist(r, p)
    s.sigma[1] = best_human->visibility_of_robot;    // σ[2] = c_visib(h, r)
    s.sigma[2] = hand.distance_to_ee;                // σ[3] = c_dist(hand, ee)
    s.sigma[3] = hand.reach_cost;                    // σ[4] = c_reach(h, hand)
    s.human = best_human->id;
    s.hand = best_hand;
    s.enabled = s.sigma[3] < k_reach;
    s.visible = s.sigma[1] < k_visibility;
    return s;
  }

  double monitor(const Sensing& now, const History& history) const {
    const double f1 = linear_period(now.sigma[2], p.dmax_m, range.min, range.max);  // f¹ (as Eq. 14)
    const double v = p.gamma * std::abs(history.rate(2));                      // normalised hand speed
    const double f2 = v <= 1.0 ? (range.max - range.min) * (1.0 - v) + range.min   // Eq. 17
                               : static_cast<double>(range.min);
    return p.beta * f1 + (1.0 - p.beta) * f2;  // Eq. 16
  }

  static bool release(const Sensing& now, bool was_released) {
    return now.gripper_ready && (now.visible || was_released);
  }

  double motor(const Sensing& now, int period) const {
    return now.visible ? static_cast<double>(period) / range.max : -1.0;  // Eq. 18
  }
};

}  // namespace heed::controller::detail

// PLACE (SPEC §3): put the held object on a place target (basket).
//   σ_pl = ⟨d_gt, c_reach(r, t)⟩ of the most reachable place target (ties: nearer).
//   Enabled (and released) while the gripper holds an object and a target exists.
//   Target commitment as PICK's (attention.place.target_margin); a target whose PLACE
//   failed (task_recovery.hpp) ranks below every one that has not.
//   f_pl = (p_max − p_min)·σ1/dmax_pl + p_min (as Eq. 14); α_pl = p_pl / p_max (Eq. 15).
#include "behaviours/common.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

class Place final : public Behaviour {
 public:
  Place(const AttentionParams& params, const BehaviourContext* context)
      : Behaviour(msg::BehaviourId::Place, params.periods, params.tick_s),
        p_(params.place),
        range_(params.periods),
        context_(context),
        commitment_(params.place.target_margin, params.target_confirm) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool holding) const override {
    Sensing s;
    if (!holding) return s;
    const msg::TargetFacts* best = nullptr;
    const msg::TargetFacts* kept = nullptr;
    int best_rank = 0;  // task_recovery.hpp: 0 never failed, 1 failed and due, 2 waiting
    const auto rank_of = [&](const msg::TargetFacts& t) {
      return context_ != nullptr && context_->recovery != nullptr
                 ? context_->recovery->rank(msg::ExecutiveState::Place, "", t.id)
                 : 0;
    };
    for (const auto& target : facts.targets) {
      if (target.id == state().target_object) kept = &target;
      const int rank = rank_of(target);
      if (best == nullptr || rank < best_rank ||
          (rank == best_rank &&
           (target.robot_reach_cost < best->robot_reach_cost ||
            (target.robot_reach_cost == best->robot_reach_cost &&
             target.distance_to_gripper < best->distance_to_gripper)))) {
        best = &target;
        best_rank = rank;
      }
    }
    if (best != nullptr && kept != nullptr && kept != best) {
      const bool kept_ok = rank_of(*kept) <= best_rank;
      if (commitment_.keep(kept_ok, kept->robot_reach_cost, best->id, -1, best->robot_reach_cost, kept->id, -1))
        best = kept;
    } else {
      commitment_.keep(false, 0.0, "", -1, 0.0, "", -1);
    }
    if (best == nullptr) return s;
    s.enabled = true;
    s.sigma[0] = best->distance_to_gripper;  // σ_pl[1] = d_gt
    s.sigma[1] = best->robot_reach_cost;     // σ_pl[2] = c_reach(r, t)
    s.object = best->id;
    return s;
  }
  double monitor(const Sensing& now, const History& /*history*/) const override {
    return detail::linear_period(now.sigma[0], p_.dmax_m, range_.min, range_.max);  // as Eq. 14
  }
  bool release(const Sensing& /*now*/, bool /*was_released*/) const override { return true; }
  double motor(const Sensing& /*now*/, int period) const override {
    return static_cast<double>(period) / range_.max;  // Eq. 15
  }

 private:
  AttentionParams::Place p_;
  PeriodRange range_;
  const BehaviourContext* context_;
  detail::TargetCommitment commitment_;
};

}  // namespace

std::unique_ptr<Behaviour> make_place(const AttentionParams& params, const BehaviourContext* context) {
  return std::make_unique<Place>(params, context);
}

}  // namespace heed::controller

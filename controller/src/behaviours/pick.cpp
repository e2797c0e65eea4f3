// PICK (SPEC §3): take an object from the table.
//   σ_pk = ⟨d_go, c_reach(r, o)⟩ of the most reachable free object (visible, held by
//   nobody, d_go ≤ attention.pick.range_m, c_reach(r, o) < K_reachability; ties go to
//   the nearer one). Enabled (and released) when the gripper is not holding and
//   such an object exists.
//   Target commitment (behaviours/common.hpp): the object of the previous sensing is
//   kept while it qualifies unless another is more reachable by more than
//   attention.pick.target_margin on executive.n_confirm sensings in a row; an object
//   whose PICK failed (task_recovery.hpp) ranks below every one that has not.
//   f_pk = (p_max − p_min)·σ1/dmax_pk + p_min (Eq. 14): linear in the distance up to
//   dmax_pk, p_max beyond (φ clamps).
//   α_pk = p_pk / p_max (Eq. 15): slow near the object (Fitts).
#include <cmath>

#include "behaviours/common.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

// An object standing at a place target (within kPlacedRadius of it horizontally):
// PLACE put it there, PICK leaves it (a second object received would otherwise lose
// to picking the first one out of the basket again).
constexpr double kPlacedRadius = 0.15;  // m, about a basket's half width
bool at_place_target(const msg::SpatialFacts& facts, const msg::ObjectFacts& object) {
  for (const auto& target : facts.targets)
    if (std::hypot(object.pose.position[0] - target.pose.position[0], object.pose.position[1] - target.pose.position[1]) <
        kPlacedRadius)
      return true;
  return false;
}

class Pick final : public Behaviour {
 public:
  Pick(const AttentionParams& params, const BehaviourContext* context)
      : Behaviour(msg::BehaviourId::Pick, params.periods, params.tick_s),
        p_(params.pick),
        range_(params.periods),
        k_reach_(params.reach_threshold),
        context_(context),
        commitment_(params.pick.target_margin, params.target_confirm) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool holding) const override {
    Sensing s;
    if (holding) return s;
    const msg::ObjectFacts* best = nullptr;
    const msg::ObjectFacts* kept = nullptr;  // the previous target, if it still qualifies
    int best_rank = 0;  // task_recovery.hpp: 0 never failed, 1 failed and due, 2 waiting
    for (const auto& object : facts.objects) {
      if (!object.visible || !object.holder.empty()) continue;
      if (at_place_target(facts, object)) continue;  // placed already: not picked up again
      if (object.distance_to_gripper > p_.range_m || object.robot_reach_cost >= k_reach_) continue;
      if (object.id == state().target_object) kept = &object;
      const int rank = rank_of(object.id);
      if (best == nullptr || rank < best_rank ||
          (rank == best_rank &&
           (object.robot_reach_cost < best->robot_reach_cost ||
            (object.robot_reach_cost == best->robot_reach_cost &&
             object.distance_to_gripper < best->distance_to_gripper)))) {
        best = &object;
        best_rank = rank;
      }
    }
    if (best != nullptr && kept != nullptr && kept != best) {
      // A target that failed gives way at once to one ranked above it.
      const bool kept_ok = rank_of(kept->id) <= best_rank;
      if (commitment_.keep(kept_ok, kept->robot_reach_cost, best->id, -1, best->robot_reach_cost, kept->id, -1))
        best = kept;
    } else {
      commitment_.keep(false, 0.0, "", -1, 0.0, "", -1);  // nothing to keep: the count starts afresh
    }
    if (best == nullptr) return s;
    s.enabled = true;
    s.sigma[0] = best->distance_to_gripper;  // σ_pk[1] = d_go
    s.sigma[1] = best->robot_reach_cost;     // σ_pk[2] = c_reach(r, o)
    s.object = best->id;
    return s;
  }
  double monitor(const Sensing& now, const History& /*history*/) const override {
    return detail::linear_period(now.sigma[0], p_.dmax_m, range_.min, range_.max);  // Eq. 14
  }
  bool release(const Sensing& /*now*/, bool /*was_released*/) const override { return true; }
  double motor(const Sensing& /*now*/, int period) const override {
    return static_cast<double>(period) / range_.max;  // Eq. 15
  }

 private:
  AttentionParams::Pick p_;
  PeriodRange range_;
  double k_reach_;
  int rank_of(std::string_view id) const {
    return context_ != nullptr && context_->recovery != nullptr
               ? context_->recovery->rank(msg::ExecutiveState::Pick, "", id)
               : 0;
  }

  const BehaviourContext* context_;
  detail::TargetCommitment commitment_;
};

}  // namespace

std::unique_ptr<Behaviour> make_pick(const AttentionParams& params, const BehaviourContext* context) {
  return std::make_unique<Pick>(params, context);
}

}  // namespace heed::controller

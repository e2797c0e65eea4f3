// PICK (SPEC §3): take an object from the table.
//   σ_pk = ⟨d_go, c_reach(r, o)⟩ of the most reachable free object (visible, held by
//   nobody, d_go ≤ attention.pick.range_m, c_reach(r, o) < K_reachability; ties go to
//   the nearer one). Enabled (and released) when the gripper is not holding and
//   such an object exists.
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
  explicit Pick(const AttentionParams& params)
      : Behaviour(msg::BehaviourId::Pick, params.periods, params.tick_s),
        p_(params.pick),
        range_(params.periods),
        k_reach_(params.reach_threshold) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool holding) const override {
    Sensing s;
    if (holding) return s;
    const msg::ObjectFacts* best = nullptr;
    for (const auto& object : facts.objects) {
      if (!object.visible || !object.holder.empty()) continue;
      if (at_place_target(facts, object)) continue;  // placed already: not picked up again
      if (object.distance_to_gripper > p_.range_m || object.robot_reach_cost >= k_reach_) continue;
      if (best == nullptr || object.robot_reach_cost < best->robot_reach_cost ||
          (object.robot_reach_cost == best->robot_reach_cost &&
           object.distance_to_gripper < best->distance_to_gripper))
        best = &object;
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
};

}  // namespace

std::unique_ptr<Behaviour> make_pick(const AttentionParams& params) { return std::make_unique<Pick>(params); }

}  // namespace heed::controller

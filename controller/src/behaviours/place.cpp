// PLACE (SPEC §3): put the held object on a place target (basket).
//   σ_pl = ⟨d_gt, c_reach(r, t)⟩ of the most reachable place target (ties: nearer).
//   Enabled (and released) while the gripper holds an object and a target exists.
//   f_pl = (p_max − p_min)·σ1/dmax_pl + p_min (as Eq. 14); α_pl = p_pl / p_max (Eq. 15).
#include "behaviours/common.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

class Place final : public Behaviour {
 public:
  explicit Place(const AttentionParams& params)
      : Behaviour(msg::BehaviourId::Place, params.periods, params.tick_s), p_(params.place), range_(params.periods) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool holding) const override {
    Sensing s;
    if (!holding) return s;
    const msg::TargetFacts* best = nullptr;
    for (const auto& target : facts.targets) {
      if (best == nullptr || target.robot_reach_cost < best->robot_reach_cost ||
          (target.robot_reach_cost == best->robot_reach_cost &&
           target.distance_to_gripper < best->distance_to_gripper))
        best = &target;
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
};

}  // namespace

std::unique_ptr<Behaviour> make_place(const AttentionParams& params) { return std::make_unique<Place>(params); }

}  // namespace heed::controller

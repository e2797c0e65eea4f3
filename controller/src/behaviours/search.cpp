// SEARCH (SPEC §3): a visual scan of the scene looking for humans.
//   σ_sr = ⟨c_dist(r, p)⟩ of the nearest tracked human (0 and no target when none).
//   Always enabled and released; constant period p_sr: f_sr(σ, p') = p_sr.
//   Motor schema: the scan itself (no speed constraint, α = 1).
#include "behaviours/common.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

class Search final : public Behaviour {
 public:
  explicit Search(const AttentionParams& params)
      : Behaviour(msg::BehaviourId::Search, params.periods, params.tick_s), period_(params.search_period) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool /*holding*/) const override {
    Sensing s;
    s.enabled = true;
    if (const auto* human = detail::nearest_human(facts, 1e300)) {
      s.sigma[0] = human->distance_robot_pelvis;
      s.human = human->id;
    }
    return s;
  }
  double monitor(const Sensing& /*now*/, const History& /*history*/) const override {
    return period_;  // f_sr(σ_sr, p_sr') = p_sr: constant
  }
  bool release(const Sensing& /*now*/, bool /*was_released*/) const override { return true; }
  double motor(const Sensing& /*now*/, int /*period*/) const override { return 1.0; }

 private:
  int period_;
};

}  // namespace

std::unique_ptr<Behaviour> make_search(const AttentionParams& params, const BehaviourContext* /*context*/) { return std::make_unique<Search>(params); }

}  // namespace heed::controller

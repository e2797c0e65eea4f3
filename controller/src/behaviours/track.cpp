// TRACK (SPEC §3): keeps the head/camera on the nearest human within range.
//   σ_tr = ⟨c_dist(r, p)⟩ of the nearest tracked human within attention.track.range_m.
//   Enabled (and released) while such a human exists.
//   f_tr = β_tr·σ + γ_tr·v + δ_tr (Eq. 11 read as a sum, SPEC §3), with v = dσ/dt the
//   signed radial speed in m/s: negative when approaching, so approaching shortens
//   the period and receding relaxes it.
//   Motor schema: pointing the head (no speed constraint, α = 1).
// Tuning (config/heed.json): β = (p_max − p_min)/range, δ = p_min, so a still human
// spans [p_min, p_max] over [0, range]; γ = (p_max − p_min)/v_max, so approaching at
// v_max removes the whole range.
#include "behaviours/common.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

class Track final : public Behaviour {
 public:
  explicit Track(const AttentionParams& params)
      : Behaviour(msg::BehaviourId::Track, params.periods, params.tick_s), p_(params.track) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool /*holding*/) const override {
    Sensing s;
    if (const auto* human = detail::nearest_human(facts, p_.range_m)) {
      s.enabled = true;
      s.sigma[0] = human->distance_robot_pelvis;  // σ_tr[1] = c_dist(r, p)
      s.human = human->id;
    }
    return s;
  }
  double monitor(const Sensing& now, const History& history) const override {
    const double radial_speed = history.rate(0);                // (σ[1] − σ'[1]) / (p'·tick), m/s
    return p_.beta * now.sigma[0] + p_.gamma * radial_speed + p_.delta;  // Eq. 11 (as a sum)
  }
  bool release(const Sensing& /*now*/, bool /*was_released*/) const override { return true; }
  double motor(const Sensing& /*now*/, int /*period*/) const override { return 1.0; }

 private:
  AttentionParams::Track p_;
};

}  // namespace

std::unique_ptr<Behaviour> make_track(const AttentionParams& params, const BehaviourContext* /*context*/) { return std::make_unique<Track>(params); }

}  // namespace heed::controller

// AVOID (SPEC §3): human safety; modulates and, in danger, stops the arm.
//   σ_av = ⟨c_dist(r, p), c_dist(h, r), c_visib(h, r)⟩ over the tracked humans within
//   the interaction space (σ1 ≤ spaces.interaction_max_m, contact included):
//     σ1 = the nearest pelvis distance (that human is the target),
//     σ2 = the smallest body–robot distance of any of them,
//     σ3 = the largest visibility cost of the people the arm could meet (below),
//   and heed's fourth input, σ4 = the largest visibility cost of the others, the
//   bystanders.
//   The people the arm could meet (SPEC §3, several people): those in the proximity
//   space (σ1 ≤ spaces.proximity_max_m), the task's own human, and anyone whose pelvis
//   is within attention.avoid.path_reach_m (horizontally) of the arm's remaining path
//   (the tcp now and along the trajectory still to run, from the BehaviourContext).
//   Without a context everyone counts, and attention.avoid.stop_for_everyone keeps
//   the paper's rule (anyone in the band; heed eval paper reproduces the paper with it).
//   Enabled (and released) while such a human exists. The paper's band is
//   0.1 < σ1 ≤ 3 m; below 0.1 m AVOID stays enabled (and at p_min) to keep the stop.
//   f_av = β·σ1 + γ·σ2 + δ·v1 + λ (Eq. 12 read as a sum), v1 = dσ1/dt in m/s.
//   α_av = p_av / p_max if σ1 > contact and σ3 < K_visibility, else 0 (Eq. 13); a
//   bystander who does not see the robot (σ4 ≥ K_visibility) scales it by
//   1 − attention.avoid.bystander_slowdown · σ4: slower, never held still by them (the
//   separation monitor stops the arm for anyone who comes close).
// Tuning: β + γ = (p_max − p_min)/3 m and λ = p_min, so a still human spans the range
// over the 3 m band; δ = (p_max − p_min)/v_max as TRACK's γ.
#include <algorithm>
#include <cmath>

#include "behaviours/common.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

class Avoid final : public Behaviour {
 public:
  Avoid(const AttentionParams& params, const BehaviourContext* context)
      : Behaviour(msg::BehaviourId::Avoid, params.periods, params.tick_s),
        p_(params.avoid),
        p_max_(params.periods.max),
        contact_m_(params.contact_m),
        band_m_(params.interaction_max_m),
        proximity_m_(params.proximity_max_m),
        k_visibility_(params.visibility_threshold),
        context_(context) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool /*holding*/) const override {
    Sensing s;
    for (const auto& human : facts.humans) {
      if (!human.tracked || human.distance_robot_pelvis > band_m_) continue;
      if (!s.enabled || human.distance_robot_pelvis < s.sigma[0]) {
        s.sigma[0] = human.distance_robot_pelvis;  // σ_av[1]
        s.human = human.id;
      }
      s.sigma[1] = s.enabled ? std::min(s.sigma[1], human.distance_human_robot) : human.distance_human_robot;  // σ_av[2]
      // σ_av[3] over the people the arm could meet, σ4 over the bystanders.
      double& visibility = could_meet(human) ? s.sigma[2] : s.sigma[3];
      visibility = std::max(visibility, human.visibility_of_robot);
      s.enabled = true;
    }
    return s;
  }
  double monitor(const Sensing& now, const History& history) const override {
    const double radial_speed = history.rate(0);  // (σ[1] − σ'[1]) / (p'·tick), m/s
    return p_.beta * now.sigma[0] + p_.gamma * std::max(0.0, now.sigma[1]) + p_.delta * radial_speed +
           p_.lambda;  // Eq. 12 (as a sum)
  }
  bool release(const Sensing& /*now*/, bool /*was_released*/) const override { return true; }
  double motor(const Sensing& now, int period) const override {
    if (now.sigma[0] > contact_m_ && now.sigma[2] < k_visibility_) {
      const double alpha = static_cast<double>(period) / p_max_;  // Eq. 13, first case
      // A bystander who does not see the robot slows it (SPEC §3), never stops it.
      return now.sigma[3] >= k_visibility_ ? alpha * (1.0 - p_.bystander_slowdown * now.sigma[3]) : alpha;
    }
    return 0.0;  // Eq. 13, second case: stop
  }

 private:
  // Whether the arm could meet `human` (see the header): Eq. 13's visibility stop is theirs.
  bool could_meet(const msg::HumanFacts& human) const {
    if (p_.stop_for_everyone || context_ == nullptr) return true;
    if (human.distance_robot_pelvis <= proximity_m_) return true;
    if (!context_->task_human.empty() && human.id == context_->task_human) return true;
    for (const auto& point : context_->arm_path)
      if (std::hypot(point[0] - human.pelvis[0], point[1] - human.pelvis[1]) <= p_.path_reach_m) return true;
    return false;
  }

  AttentionParams::Avoid p_;
  int p_max_;
  double contact_m_;
  double band_m_;
  double proximity_m_;
  double k_visibility_;
  const BehaviourContext* context_;
};

}  // namespace

std::unique_ptr<Behaviour> make_avoid(const AttentionParams& params, const BehaviourContext* context) {
  return std::make_unique<Avoid>(params, context);
}

}  // namespace heed::controller

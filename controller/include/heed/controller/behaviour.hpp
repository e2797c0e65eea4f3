// The frequency-based attentional behaviour of the paper (§2.2.1, Fig. 4, Algorithm 1).
//
// A behaviour has a clock: a period p_b ∈ [p_min, p_max] ticks and a counter of the
// ticks since its last activation. `tick()` advances the counter; when the trigger ρ
// fires (Eq. 9) the perceptual schema runs: it reads σ_b from the spatial facts,
// computes the next period p_b = φ(f_b(σ_b, p_b')) (Eq. 8, Eq. 10), evaluates the
// releaser, computes the motor schema's output (speed α_b and target), stores σ_b as
// the last sensing and resets the counter. Between activations everything it
// outputs is unchanged (Eq. 10, second term).
//
// Writing a behaviour (one file in controller/src/behaviours/): derive from Behaviour
// and implement the four hooks below. The framework's tick() is `final`; the hooks
// are only ever called from it, in this order, on an activation:
//
//   sense(facts, holding)        perceptual schema: fill σ, say whether the enabling
//                                condition holds and name the target. Must not keep
//                                references to `facts` beyond the call.
//   monitor(now, history)        f_b: the unnormalised next period (any real, NaN is
//                                read as "maximum attention"). Called only when
//                                enabled; otherwise the period relaxes to p_max.
//   release(now, was_released)   the releaser: is the motor schema active. Called only
//                                when enabled (a disabled behaviour is not released);
//                                `was_released`: released at the previous activation,
//                                with the same target (for latching releasers).
//   motor(now, period)           α_b ∈ [−1, 1] for the new period. Called only when
//                                enabled; a disabled behaviour allows full speed (1).
//
// Hooks are const, must not allocate and must not throw: the whole tick is
// real-time safe (no allocation after construction, as long as object and human ids
// fit the capacity reserved in the output's strings, kIdCapacity characters).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "heed/controller/attention_params.hpp"
#include "heed/core/messages.hpp"

namespace heed::controller {

inline constexpr int kMaxSigma = 5;          // the longest σ of the paper (GIVE, RECEIVE)
inline constexpr std::size_t kIdCapacity = 64;  // reserved characters of each id string

// One activation's reading of the perceptual schema.
struct Sensing {
  std::array<double, kMaxSigma> sigma{};  // σ_b; the paper's σ_b[i] is sigma[i - 1]
  bool enabled = false;                   // the enabling condition (stimulus present)
  bool visible = true;                    // the target human sees the robot (GIVE, RECEIVE)
  bool gripper_ready = true;              // the gripper allows the motor schema (RECEIVE)
  std::string_view human;                 // target human id ("" none)
  std::string_view object;                // target object / place target id ("" none)
  int hand = -1;                          // target hand: 0 left, 1 right, -1 none
};

// What the monitoring function may know of the past: the rates of change of σ since
// the previous sensing of the same target, the previous period and the ticks since.
//
// rate(i) = dσ[i]/dt in units of σ per second (SPEC §3: velocities in m/s):
// Δσ / (elapsed_ticks · tick), or, when the facts carry stamps that advanced since the
// last sensing, Δσ / Δstamp — the same quotient with the true time between the two
// samples, which differs when perception updates slower than the attention tick. A
// sensing of the very same facts sample again (equal stamps) keeps the last rates.
// 0 without a previous sensing of the same target (first activation, target changed).
struct History {
  std::array<double, kMaxSigma> rates{};
  bool has_last = false;     // a previous sensing of the same target exists
  int previous_period = 10;  // p_b'
  int elapsed_ticks = 0;     // t − t' (= p_b' in adaptive mode, 1 in fixed-rate mode)

  double rate(int i) const { return rates[static_cast<std::size_t>(i)]; }
};

// Eq. 8: floor, then clamp to [p_min, p_max]. NaN maps to p_min (a monitoring function
// that cannot tell asks for maximum attention). Real-time safe.
int normalise_period(double x, PeriodRange range);

// Eq. 9: ρ(t, t', p_b') = 1 when t − t' = p_b'. `>=` so that a period lowered from
// outside (fixed-rate mode switched on) fires at once instead of never.
constexpr bool trigger(int elapsed_ticks, int previous_period) {
  return elapsed_ticks >= previous_period;
}

// The framework's interface, so that the system can hold any behaviour.
class AttentionalBehaviour {
 public:
  virtual ~AttentionalBehaviour() = default;
  // Advances the clock by one tick; runs the perceptual schema if ρ fires. Returns
  // whether it was activated. `fixed_rate`: the trigger fires every tick. Real-time safe.
  virtual bool tick(const msg::SpatialFacts& facts, bool fixed_rate) = 0;
  virtual const msg::BehaviourState& state() const = 0;
  virtual msg::BehaviourId id() const = 0;
  virtual void reset() = 0;
};

class Behaviour : public AttentionalBehaviour {
 public:
  Behaviour(msg::BehaviourId id, PeriodRange range, double tick_s);

  bool tick(const msg::SpatialFacts& facts, bool fixed_rate) final;
  const msg::BehaviourState& state() const final { return state_; }
  msg::BehaviourId id() const final { return id_; }
  // Back to the start-up state: period p_max, nothing sensed, not released. The first
  // tick after a reset activates (the system senses everything once at start-up).
  void reset() final;

  PeriodRange range() const { return range_; }

 protected:
  virtual Sensing sense(const msg::SpatialFacts& facts, bool holding) const = 0;
  virtual double monitor(const Sensing& now, const History& history) const = 0;
  virtual bool release(const Sensing& now, bool was_released) const = 0;
  virtual double motor(const Sensing& now, int period) const = 0;

 private:
  msg::BehaviourId id_;
  PeriodRange range_;
  double tick_s_;
  msg::BehaviourState state_;
  std::array<double, kMaxSigma> last_sigma_{};
  std::array<double, kMaxSigma> last_rates_{};
  std::int64_t last_stamp_ns_ = 0;
  bool has_last_ = false;
  std::string last_human_;
  std::string last_object_;
  int last_hand_ = -1;
};

}  // namespace heed::controller

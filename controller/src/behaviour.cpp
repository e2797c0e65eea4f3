// The behaviour framework: clock, trigger, normalisation and the activation sequence
// of Algorithm 1 (updateClock, readData, updateClockPeriod, checkReleaser,
// storeLastSensing, resetClock).
#include "heed/controller/behaviour.hpp"

#include <algorithm>
#include <cmath>

namespace heed::controller {

int normalise_period(double x, PeriodRange range) {
  if (std::isnan(x)) return range.min;
  if (x >= range.max) return range.max;  // Eq. 8, first case
  if (x <= range.min) return range.min;  // Eq. 8, third case
  return static_cast<int>(std::floor(x));  // Eq. 8, ⌊x⌋ for p_min < x < p_max
}

Behaviour::Behaviour(msg::BehaviourId id, PeriodRange range, double tick_s)
    : id_(id), range_(range), tick_s_(tick_s) {
  state_.target_human.reserve(kIdCapacity);
  state_.target_object.reserve(kIdCapacity);
  last_human_.reserve(kIdCapacity);
  last_object_.reserve(kIdCapacity);
  reset();
}

void Behaviour::reset() {
  state_.period = range_.max;
  state_.counter = range_.max - 1;  // the first tick activates
  state_.activated = false;
  state_.released = false;
  state_.enabled = false;
  state_.alpha = 1.0;
  state_.target_human.clear();
  state_.target_object.clear();
  state_.target_hand = -1;
  last_sigma_ = {};
  last_rates_ = {};
  last_stamp_ns_ = 0;
  has_last_ = false;
  last_human_.clear();
  last_object_.clear();
  last_hand_ = -1;
}

bool Behaviour::tick(const msg::SpatialFacts& facts, bool fixed_rate) {
  const int previous_period = state_.period;  // p_b'
  state_.counter += 1;                        // updateClock(): t − t' grows by one tick
  // Eq. 9. In the fixed-rate baseline the sensing period is 1 whatever p_b says; p_b
  // is still computed below and still sets α_b and the executive's comparisons.
  const int sensing_period = fixed_rate ? 1 : previous_period;
  if (!trigger(state_.counter, sensing_period)) {
    state_.activated = false;  // Eq. 10 with ρ = 0: p_b = p_b', outputs unchanged
    return false;
  }
  state_.activated = true;

  const bool holding = facts.gripper == msg::GripperState::Holding;
  const Sensing now = sense(facts, holding);  // readData()
  const bool same_target = has_last_ && now.human == last_human_ && now.object == last_object_ &&
                           now.hand == last_hand_;
  History history;
  history.has_last = same_target;
  history.previous_period = previous_period;
  history.elapsed_ticks = state_.counter;
  if (same_target) {
    const bool stamped = facts.stamp_ns > 0 && last_stamp_ns_ > 0;
    if (stamped && facts.stamp_ns == last_stamp_ns_) {
      history.rates = last_rates_;  // the same facts sample again: nothing new to differentiate
    } else {
      const double elapsed_s = stamped && facts.stamp_ns > last_stamp_ns_
                                   ? static_cast<double>(facts.stamp_ns - last_stamp_ns_) * 1e-9
                                   : state_.counter * tick_s_;  // (σ − σ') / (p_b' · tick)
      for (std::size_t i = 0; i < history.rates.size(); ++i)
        history.rates[i] = (now.sigma[i] - last_sigma_[i]) / elapsed_s;
    }
  }

  state_.enabled = now.enabled;
  if (now.enabled) {
    state_.period = normalise_period(monitor(now, history), range_);  // Eq. 10, ρ = 1: p_b = φ(f_b(σ_b, p_b'))
    state_.released = release(now, state_.released && same_target);  // checkReleaser()
    const double alpha = motor(now, state_.period);
    state_.alpha = std::isnan(alpha) ? 0.0 : std::clamp(alpha, -1.0, 1.0);
  } else {
    state_.period = range_.max;  // SPEC §3: a disabled behaviour relaxes to p_max
    state_.released = false;
    state_.alpha = 1.0;
  }
  state_.target_human.assign(now.human);
  state_.target_object.assign(now.object);
  state_.target_hand = now.hand;

  last_sigma_ = now.sigma;  // storeLastSensing()
  last_rates_ = history.rates;
  last_stamp_ns_ = facts.stamp_ns;
  has_last_ = true;
  last_human_.assign(now.human);
  last_object_.assign(now.object);
  last_hand_ = now.hand;

  state_.counter = 0;  // resetClock(): t' = t
  return true;
}

}  // namespace heed::controller

// Per-phase activation counts and velocity attenuation (SPEC §8).
#include "heed/controller/activation_log.hpp"

#include <numeric>

namespace heed::controller {

double PhaseRecord::activation_rate(msg::BehaviourId b) const {
  return ticks > 0 ? static_cast<double>(activations[static_cast<std::size_t>(b)]) / static_cast<double>(ticks) : 0.0;
}

double PhaseRecord::velocity_attenuation() const {
  return ticks > 0 ? attenuation_sum / static_cast<double>(ticks) : 0.0;
}

double PhaseRecord::dominant_activation_rate() const {
  return task == msg::ExecutiveState::Idle ? 0.0 : activation_rate(dominant_of(task));
}

ActivationLog::ActivationLog(std::size_t max_phases) : phases_(max_phases == 0 ? 1 : max_phases) {
  for (auto& phase : phases_) {
    phase.human.reserve(kIdCapacity);
    phase.object.reserve(kIdCapacity);
  }
}

void ActivationLog::reset() {
  count_ = 0;
  ticks_ = 0;
  totals_ = {};
  dropped_ = 0;
}

std::int64_t ActivationLog::total_activations() const {
  return std::accumulate(totals_.begin(), totals_.end(), std::int64_t{0});
}

void ActivationLog::record(std::int64_t tick, const BehaviourStates& behaviours, const ExecutiveOutput& executive) {
  const bool new_phase = count_ == 0 || executive.ended != TaskOutcome::Running ||
                         executive.state != phases_[count_ - 1].task;
  if (new_phase) {
    if (count_ > 0) {
      auto& closing = phases_[count_ - 1];
      closing.outcome = closing.task == msg::ExecutiveState::Idle ? TaskOutcome::Done : executive.ended;
    }
    if (count_ < phases_.size()) {
      auto& phase = phases_[count_++];
      phase.task = executive.state;
      phase.human.assign(executive.human);
      phase.object.assign(executive.object);
      phase.start_tick = tick;
      phase.ticks = 0;
      phase.activations = {};
      phase.attenuation_sum = 0.0;
      phase.outcome = TaskOutcome::Running;
    } else {
      ++dropped_;
      phases_[count_ - 1].outcome = TaskOutcome::Running;
    }
  }
  auto& phase = phases_[count_ - 1];
  ++phase.ticks;
  ++ticks_;
  phase.attenuation_sum += 1.0 - executive.alpha;
  for (std::size_t i = 0; i < behaviours.size(); ++i) {
    if (!behaviours[i].activated) continue;
    ++phase.activations[i];
    ++totals_[i];
  }
}

}  // namespace heed::controller

// What the evaluation counts (SPEC §8, the paper's Table 3): activations per behaviour
// in total and per task phase, and the velocity attenuation of each phase.
//
// A phase is a stretch of ticks with one executive state and one task run: it ends
// when the state changes or the task ends (done, aborted, switched), so PICK of one
// object followed at once by PICK of another gives two phases. IDLE stretches are
// phases too (task Idle); the evaluation keeps the task phases it wants.
//
// Real-time safe: record() allocates nothing; phases live in storage reserved at
// construction. When it is full, further ticks merge into the last phase and
// dropped_phases() counts the phases that could not be kept apart.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "heed/controller/executive.hpp"
#include "heed/core/messages.hpp"

namespace heed::controller {

struct PhaseRecord {
  msg::ExecutiveState task = msg::ExecutiveState::Idle;
  std::string human;   // the task triple when the phase began
  std::string object;
  std::int64_t start_tick = 0;  // tick number of the phase's first tick
  std::int64_t ticks = 0;
  std::array<std::int64_t, msg::kBehaviourCount> activations{};
  double attenuation_sum = 0.0;  // Σ (1 − α) over the phase's ticks
  TaskOutcome outcome = TaskOutcome::Running;

  // activations of `b` / ticks (the paper's activation rate); 0 for an empty phase.
  double activation_rate(msg::BehaviourId b) const;
  // mean(1 − α) over the phase (the paper's velocity attenuation).
  double velocity_attenuation() const;
  // Activation rate of the phase's dominant behaviour (0 for IDLE).
  double dominant_activation_rate() const;
};

class ActivationLog {
 public:
  explicit ActivationLog(std::size_t max_phases = 1024);

  // Adds one tick: `behaviours` after this tick, `executive` the decision of this tick.
  // Real-time safe.
  void record(std::int64_t tick, const BehaviourStates& behaviours, const ExecutiveOutput& executive);
  void reset();

  std::int64_t ticks() const { return ticks_; }
  std::int64_t activations(msg::BehaviourId b) const { return totals_[static_cast<std::size_t>(b)]; }
  const std::array<std::int64_t, msg::kBehaviourCount>& totals() const { return totals_; }
  std::int64_t total_activations() const;
  // Every phase so far, the last one still running.
  std::span<const PhaseRecord> phases() const { return {phases_.data(), count_}; }
  std::int64_t dropped_phases() const { return dropped_; }

 private:
  std::vector<PhaseRecord> phases_;
  std::size_t count_ = 0;
  std::int64_t ticks_ = 0;
  std::array<std::int64_t, msg::kBehaviourCount> totals_{};
  std::int64_t dropped_ = 0;
};

}  // namespace heed::controller

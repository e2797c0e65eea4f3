// The attentional system of one robot: the seven behaviours of SPEC §3 and the
// executive of SPEC §4, one call per attention tick (the paper's
// attentionalControlMain(), Algorithm 1).
//
//   auto system = AttentionSystem::from_config(config);
//   system.set_stop_listener(&executor);            // AVOID's bypass (optional)
//   every 10 ms:  const auto& state = system.tick(latest_facts, clock_ns);
//                 const auto& decision = system.executive();
//
// Order inside tick(): the recovery's back-offs and scene changes (task_recovery.hpp);
// every behaviour's clock (SEARCH, TRACK, AVOID, PICK, PLACE, GIVE, RECEIVE), with the
// behaviours' context (the task's human, the arm's remaining path, the failed
// triples); then AVOID's stop goes to the stop listener, before the executive
// decides anything (the paper's "AVOID can directly bypass the executive"); then the
// executive (a completed task is forgotten by the recovery); then the
// msg::AttentionState and the activation log are filled.
//
// Between ticks the owner reports what the task layer saw: task_failed() when the
// current task failed (it waits, ranked below other work), and set_arm_path() with
// the arm's remaining path (AVOID's people the arm could meet).
//
// Fixed-rate baseline (attention.fixed_rate, or set_fixed_rate()): every behaviour's
// perceptual schema runs every tick (sensing period 1); everything else is
// unchanged. heed's reading of "everything else unchanged": the monitoring functions
// still compute p_b, and p_b still sets α_b and the executive's comparisons, so the
// baseline moves and decides exactly as the attentional system would with the
// freshest data; only the number of activations differs. BehaviourState.period shows
// that p_b, and AttentionState.fixed_rate says the sensing period is 1.
//
// Real-time safe: tick() allocates nothing after construction (ids up to kIdCapacity
// characters). Not thread-safe: one thread ticks it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "heed/controller/activation_log.hpp"
#include "heed/controller/attention_params.hpp"
#include "heed/controller/behaviour.hpp"
#include "heed/controller/behaviours.hpp"
#include "heed/controller/task_recovery.hpp"
#include "heed/controller/executive.hpp"
#include "heed/core/messages.hpp"

namespace heed::config {
class Config;
}

namespace heed::controller {

// Receives AVOID's verdict every tick, ahead of the executive (the trajectory layer
// implements it). Called from tick(): must be real-time safe.
class StopListener {
 public:
  virtual ~StopListener() = default;
  // stop: AVOID demands zero speed now. alpha_avoid: α_AVOID (1 when AVOID is not
  // released).
  virtual void on_avoid(bool stop, double alpha_avoid) = 0;
};

class AttentionSystem {
 public:
  // Throws config::ConfigError when the parameters are inconsistent (start-up only).
  AttentionSystem(const AttentionParams& attention, const ExecutiveParams& executive);
  static AttentionSystem from_config(const config::Config& config);

  // One attention tick. `stamp_ns`: the time of this tick (Clock time). Real-time safe.
  const msg::AttentionState& tick(const msg::SpatialFacts& facts, std::int64_t stamp_ns);

  const msg::AttentionState& state() const { return state_; }
  const ExecutiveOutput& executive() const { return executive_.output(); }
  const TaskRecovery& recovery() const { return shared_->recovery; }

  // The task layer gave up the task (state, human, object) at `now_s`, in the scene
  // `facts`: the executive selects again at the next tick. Real-time safe.
  void task_failed(msg::ExecutiveState state, std::string_view human, std::string_view object,
                   const msg::SpatialFacts& facts, double now_s);
  // The tcp now and along the trajectory still to run (at most kMaxPathPoints are
  // kept); empty when the arm has nothing to do. Real-time safe.
  static constexpr std::size_t kMaxPathPoints = 32;
  void set_arm_path(std::span<const msg::Vec3> points);
  const ActivationLog& log() const { return log_; }
  const AttentionalBehaviour& behaviour(msg::BehaviourId id) const {
    return *behaviours_[static_cast<std::size_t>(id)];
  }
  const AttentionParams& params() const { return params_; }

  void set_fixed_rate(bool fixed) { fixed_rate_ = fixed; }
  // A live parameter edit (the dashboard's SetParameter): validates both sets, then
  // rebuilds the behaviours with the new parameters (their sensing starts afresh: each
  // is sensed at the next tick) while the executive keeps its task. The error gives the
  // reason when refused (nothing changes then). Allocates: not for the tick loop.
  Status apply_params(const AttentionParams& attention, const ExecutiveParams& executive);
  bool fixed_rate() const { return fixed_rate_; }
  void set_stop_listener(StopListener* listener) { stop_listener_ = listener; }
  // Back to start-up: behaviours, executive, log and tick count.
  void reset();

 private:
  // What the behaviours and the executive point to: on the heap, so that the system
  // can be moved (AttentionNode takes it by value) without those pointers dangling.
  struct Shared {
    explicit Shared(const ExecutiveParams& executive) : recovery(executive) {}
    TaskRecovery recovery;
    std::array<msg::Vec3, kMaxPathPoints> path{};
    std::size_t path_size = 0;
    std::string task_human;  // the executive's human at the last tick (the context's view of it)
    BehaviourContext context;
  };

  AttentionParams params_;
  std::unique_ptr<Shared> shared_;
  std::array<std::unique_ptr<Behaviour>, msg::kBehaviourCount> behaviours_;
  Executive executive_;
  std::string previous_human_, previous_object_;  // the task triple before this tick's step
  ActivationLog log_;
  msg::AttentionState state_;
  bool fixed_rate_ = false;
  StopListener* stop_listener_ = nullptr;
  std::int64_t tick_ = 0;
};

}  // namespace heed::controller

// One attention tick: behaviours, AVOID's bypass, executive, published state.
#include "heed/controller/attention_system.hpp"

#include "heed/controller/behaviours.hpp"
#include "heed/core/config.hpp"

namespace heed::controller {

AttentionSystem::AttentionSystem(const AttentionParams& attention, const ExecutiveParams& executive)
    : params_(attention), executive_(executive), fixed_rate_(attention.fixed_rate) {
  if (auto error = attention.validate()) throw config::ConfigError(*error);
  if (auto error = executive.validate()) throw config::ConfigError(*error);
  for (int i = 0; i < msg::kBehaviourCount; ++i)
    behaviours_[static_cast<std::size_t>(i)] = make_behaviour(static_cast<msg::BehaviourId>(i), attention);
  for (auto& b : state_.behaviours) {
    b.target_human.reserve(kIdCapacity);
    b.target_object.reserve(kIdCapacity);
  }
  state_.task_human.reserve(kIdCapacity);
  state_.task_object.reserve(kIdCapacity);
  state_.switch_reason.reserve(sizeof(ExecutiveOutput::reason));
  reset();
}

std::optional<std::string> AttentionSystem::apply_params(const AttentionParams& attention,
                                                         const ExecutiveParams& executive) {
  if (auto error = attention.validate()) return error;
  if (auto error = executive.validate()) return error;
  params_ = attention;
  fixed_rate_ = attention.fixed_rate;
  for (int i = 0; i < msg::kBehaviourCount; ++i) {
    const auto b = static_cast<std::size_t>(i);
    behaviours_[b] = make_behaviour(static_cast<msg::BehaviourId>(i), attention);
    state_.behaviours[b] = behaviours_[b]->state();
  }
  executive_.set_params(executive);
  return std::nullopt;
}

AttentionSystem AttentionSystem::from_config(const config::Config& config) {
  return AttentionSystem(AttentionParams::from_config(config), ExecutiveParams::from_config(config));
}

void AttentionSystem::reset() {
  for (std::size_t i = 0; i < behaviours_.size(); ++i) {
    behaviours_[i]->reset();
    state_.behaviours[i] = behaviours_[i]->state();
  }
  executive_.reset();
  log_.reset();
  tick_ = 0;
  state_.stamp_ns = 0;
  state_.tick = 0;
  state_.state = msg::ExecutiveState::Idle;
  state_.task_human.clear();
  state_.task_object.clear();
  state_.switch_reason.clear();
  state_.alpha = 1.0;
  state_.fixed_rate = fixed_rate_;
}

const msg::AttentionState& AttentionSystem::tick(const msg::SpatialFacts& facts, std::int64_t stamp_ns) {
  ++tick_;
  // Algorithm 1: every behaviour's clock, in id order.
  for (std::size_t i = 0; i < behaviours_.size(); ++i) {
    behaviours_[i]->tick(facts, fixed_rate_);
    state_.behaviours[i] = behaviours_[i]->state();
  }

  // AVOID bypasses the executive (Fig. 5): its stop reaches the arm before any task
  // decision of this tick. The one exception (executive.hpp): the task in progress
  // backs off because its human looks away (Eq. 18) and nobody is at contact; the
  // executive's α (−1) then moves the arm back, the separation monitor still guards.
  bool at_contact = false;
  for (const auto& human : facts.humans)
    if (human.tracked && human.distance_robot_pelvis <= params_.contact_m) at_contact = true;
  const auto& avoid = state_.behaviours[static_cast<std::size_t>(msg::BehaviourId::Avoid)];
  if (stop_listener_ != nullptr) {
    const bool stop = avoid.released && avoid.alpha <= 0.0 &&
                      !Executive::backing_off(executive_.output().state, state_.behaviours, at_contact);
    stop_listener_->on_avoid(stop, avoid.released ? avoid.alpha : 1.0);
  }

  const bool holding = facts.gripper == msg::GripperState::Holding;
  const auto& decision = executive_.step(state_.behaviours, holding, at_contact);  // selectActivity()

  state_.stamp_ns = stamp_ns;
  state_.tick = tick_;
  state_.state = decision.state;
  state_.task_human.assign(decision.human);
  state_.task_object.assign(decision.object);
  if (decision.reason[0] != '\0') state_.switch_reason.assign(decision.reason.data());
  state_.alpha = decision.alpha;
  state_.fixed_rate = fixed_rate_;
  log_.record(tick_, state_.behaviours, decision);
  return state_;
}

}  // namespace heed::controller

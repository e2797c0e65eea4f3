// One attention tick: behaviours, AVOID's bypass, executive, published state.
#include "heed/controller/attention_system.hpp"

#include <algorithm>

#include "heed/controller/behaviours.hpp"
#include "heed/core/config.hpp"

namespace heed::controller {

AttentionSystem::AttentionSystem(const AttentionParams& attention, const ExecutiveParams& executive)
    : params_(attention),
      shared_(std::make_unique<Shared>(executive)),
      executive_(executive, &shared_->recovery),
      fixed_rate_(attention.fixed_rate) {
  // Start-up cannot go on with parameters that contradict each other.
  if (auto s = attention.validate(); !s) throw config::ConfigError(s.message());
  if (auto s = executive.validate(); !s) throw config::ConfigError(s.message());
  shared_->task_human.reserve(kIdCapacity);
  previous_human_.reserve(kIdCapacity);
  previous_object_.reserve(kIdCapacity);
  shared_->context.recovery = &shared_->recovery;
  for (int i = 0; i < msg::kBehaviourCount; ++i)
    behaviours_[static_cast<std::size_t>(i)] = make_behaviour(static_cast<msg::BehaviourId>(i), attention, &shared_->context);
  for (auto& b : state_.behaviours) {
    b.target_human.reserve(kIdCapacity);
    b.target_object.reserve(kIdCapacity);
  }
  state_.task_human.reserve(kIdCapacity);
  state_.task_object.reserve(kIdCapacity);
  state_.switch_reason.reserve(sizeof(ExecutiveOutput::reason));
  reset();
}

Status AttentionSystem::apply_params(const AttentionParams& attention, const ExecutiveParams& executive) {
  if (auto s = attention.validate(); !s) return s;
  if (auto s = executive.validate(); !s) return s;
  params_ = attention;
  fixed_rate_ = attention.fixed_rate;
  for (int i = 0; i < msg::kBehaviourCount; ++i) {
    const auto b = static_cast<std::size_t>(i);
    behaviours_[b] = make_behaviour(static_cast<msg::BehaviourId>(i), attention, &shared_->context);
    state_.behaviours[b] = behaviours_[b]->state();
  }
  executive_.set_params(executive);
  shared_->recovery.set_params(executive);
  return {};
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
  shared_->recovery.reset();
  shared_->path_size = 0;
  shared_->task_human.clear();
  shared_->context.task_human = {};
  shared_->context.arm_path = {};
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

void AttentionSystem::task_failed(msg::ExecutiveState state, std::string_view human, std::string_view object,
                                  const msg::SpatialFacts& facts, double now_s) {
  shared_->recovery.failed(state, human, object, facts, now_s);
  const auto& e = executive_.output();
  if (e.state == state && e.human == human && e.object == object) executive_.task_failed();
}

void AttentionSystem::set_arm_path(std::span<const msg::Vec3> points) {
  auto& m = *shared_;
  m.path_size = std::min(points.size(), m.path.size());
  std::copy_n(points.begin(), m.path_size, m.path.begin());
}

const msg::AttentionState& AttentionSystem::tick(const msg::SpatialFacts& facts, std::int64_t stamp_ns) {
  ++tick_;
  auto& m = *shared_;
  m.recovery.update(facts, static_cast<double>(stamp_ns) * 1e-9);
  m.task_human.assign(executive_.output().human);
  m.context.task_human = m.task_human;
  m.context.arm_path = std::span<const msg::Vec3>(m.path.data(), m.path_size);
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
  const msg::ExecutiveState previous_state = executive_.output().state;
  previous_human_.assign(executive_.output().human);
  previous_object_.assign(executive_.output().object);
  const auto& decision = executive_.step(state_.behaviours, holding, at_contact);  // selectActivity()
  if (decision.ended == TaskOutcome::Done) m.recovery.succeeded(previous_state, previous_human_, previous_object_);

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

// The executive's decision of one tick (Algorithm 2, selectActivity()): keep or switch
// the task, select its target (selectTarget()) and the speed (setCost()).
#include "heed/controller/executive.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace heed::controller {
namespace {

using msg::BehaviourId;
using msg::ExecutiveState;

const msg::BehaviourState& of(const BehaviourStates& b, BehaviourId id) { return b[static_cast<std::size_t>(id)]; }

// SPEC §4 conflicts: RECEIVE↔PICK, GIVE↔PLACE (the other task consistent with the gripper).
BehaviourId conflict_of(BehaviourId task) {
  switch (task) {
    case BehaviourId::Pick: return BehaviourId::Receive;
    case BehaviourId::Receive: return BehaviourId::Pick;
    case BehaviourId::Give: return BehaviourId::Place;
    default: return BehaviourId::Give;  // Place
  }
}

}  // namespace

std::string_view command_name(Command command) {
  switch (command) {
    case Command::None: return "none";
    case Command::StartTask: return "start";
    case Command::Abort: return "abort";
    case Command::Replan: return "replan";
    case Command::Hold: return "hold";
  }
  return "?";
}

std::string_view outcome_name(TaskOutcome outcome) {
  switch (outcome) {
    case TaskOutcome::Running: return "running";
    case TaskOutcome::Done: return "done";
    case TaskOutcome::Aborted: return "aborted";
    case TaskOutcome::Switched: return "switched";
  }
  return "?";
}

Executive::Executive(ExecutiveParams params, const TaskRecovery* recovery) : params_(params), recovery_(recovery) {
  out_.human.reserve(kIdCapacity);
  out_.object.reserve(kIdCapacity);
  just_given_.reserve(kIdCapacity);
  just_received_.reserve(kIdCapacity);
  reset();
}

void Executive::reset() {
  out_.state = ExecutiveState::Idle;
  out_.human.clear();
  out_.object.clear();
  out_.hand = -1;
  out_.command = Command::None;
  out_.reason[0] = '\0';
  out_.ended = TaskOutcome::Running;
  out_.retry = 0;
  out_.alpha = out_.alpha_avoid = out_.alpha_task = 1.0;
  out_.stop = false;
  out_.pending_confirmations = 0;
  out_.task_switches = 0;
  out_.target_switches = 0;
  out_.retry = 0;
  failed_ = false;
  confirmations_ = 0;
  old_fresh_ = new_fresh_ = false;
  just_given_.clear();
  given_unoffered_steps_ = 0;
  just_received_.clear();
}

void Executive::task_failed() { failed_ = true; }

// A failed triple waiting out its back-off (task_recovery.hpp).
bool Executive::waiting(BehaviourId id, const msg::BehaviourState& b) const {
  return recovery_ != nullptr && recovery_->waiting(state_of(id), b.target_human, b.target_object);
}

bool Executive::excluded(BehaviourId id, const BehaviourStates& b) const {
  const auto& s = of(b, id);
  if (id == BehaviourId::Receive) return !just_given_.empty() && s.target_object == just_given_;
  if (id == BehaviourId::Give) return !just_received_.empty() && s.target_object == just_received_;
  return false;
}

void Executive::set_reason(const char* format, ...) {
  const std::size_t used = std::strlen(out_.reason.data());
  if (used + 1 >= out_.reason.size()) return;
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(out_.reason.data() + used, out_.reason.size() - used, format, args);
  va_end(args);
}

void Executive::enter(ExecutiveState state, const msg::BehaviourState& dominant) {
  out_.state = state;
  out_.human.assign(dominant.target_human);
  out_.object.assign(dominant.target_object);
  out_.hand = dominant.target_hand;
  confirmations_ = 0;
  old_fresh_ = new_fresh_ = false;
}

void Executive::select_from_idle(const BehaviourStates& b, bool holding, Command if_found, Command if_none) {
  // Human-directed first, so that a tie (equal periods) goes to it.
  const std::array<BehaviourId, 2> order =
      holding ? std::array{BehaviourId::Give, BehaviourId::Place} : std::array{BehaviourId::Receive, BehaviourId::Pick};
  const bool offer_pending = holding && of(b, BehaviourId::Receive).enabled;  // place first, then receive
  const msg::BehaviourState* best = nullptr;
  BehaviourId best_id = order[0];
  for (const BehaviourId id : order) {
    const auto& candidate = of(b, id);
    if (!candidate.released || excluded(id, b)) continue;
    if (id == BehaviourId::Give && offer_pending) continue;
    if (waiting(id, candidate)) continue;  // failed: other work first, then again when due
    if (best == nullptr || candidate.period < best->period) {
      best = &candidate;
      best_id = id;
    }
  }
  if (best == nullptr) {
    out_.command = if_none;
    return;
  }
  enter(state_of(best_id), *best);
  out_.command = if_found;
  out_.retry = recovery_ != nullptr ? recovery_->failures(out_.state, out_.human, out_.object) : 0;
  set_reason("%sstart %.*s (period %d%s)", out_.reason[0] != '\0' ? "; " : "",
             static_cast<int>(behaviour_label(best_id).size()), behaviour_label(best_id).data(), best->period,
             offer_pending ? ", place first: a human offers an object" : "");
  if (out_.retry > 0) set_reason(", retry after %d failure%s", out_.retry, out_.retry == 1 ? "" : "s");
}

bool Executive::backing_off(ExecutiveState state, const BehaviourStates& b, bool human_at_contact) {
  if (human_at_contact || (state != ExecutiveState::Give && state != ExecutiveState::Receive)) return false;
  const auto& dominant = of(b, dominant_of(state));
  return dominant.released && dominant.alpha < 0.0;  // Eq. 18: the task's human looks away
}

const ExecutiveOutput& Executive::step(const BehaviourStates& b, bool holding, bool human_at_contact) {
  out_.command = Command::None;
  out_.reason[0] = '\0';
  out_.ended = TaskOutcome::Running;
  out_.retry = 0;

  const auto& avoid = of(b, BehaviourId::Avoid);
  out_.alpha_avoid = avoid.released ? avoid.alpha : 1.0;
  const bool avoid_stop = avoid.released && avoid.alpha <= 0.0;

  // Handover memory: forget once the object is placed / no longer seen as offered.
  if (!holding) just_received_.clear();
  const auto& receive = of(b, BehaviourId::Receive);
  if (!just_given_.empty()) {
    if (receive.released && receive.target_object == just_given_)
      given_unoffered_steps_ = 0;
    else if ((receive.activated && !receive.target_object.empty() && receive.target_object != just_given_) ||
             ++given_unoffered_steps_ >= kForgetGivenSteps)
      just_given_.clear();  // another object offered, or none for a while
  }

  if (failed_ && out_.state != ExecutiveState::Idle) {
    // The task layer gave the task up: select again (the failed triple waits).
    failed_ = false;
    const auto label = behaviour_label(dominant_of(out_.state));
    out_.ended = TaskOutcome::Aborted;
    set_reason("%.*s failed", static_cast<int>(label.size()), label.data());
    out_.state = ExecutiveState::Idle;
    select_from_idle(b, holding, Command::StartTask, Command::None);
  } else if (out_.state == ExecutiveState::Idle) {
    failed_ = false;
    select_from_idle(b, holding, Command::StartTask, Command::None);
  } else {
    const BehaviourId d = dominant_of(out_.state);
    const auto label = behaviour_label(d);
    const int label_size = static_cast<int>(label.size());
    const auto& dominant = of(b, d);
    const bool done = (d == BehaviourId::Pick || d == BehaviourId::Receive) ? holding : !holding;
    if (done) {
      if (d == BehaviourId::Give) {
        just_given_.assign(out_.object);
        given_unoffered_steps_ = 0;
      }
      if (d == BehaviourId::Receive) just_received_.assign(out_.object);
      out_.ended = TaskOutcome::Done;
      set_reason("%.*s done", label_size, label.data());
      out_.state = ExecutiveState::Idle;
      select_from_idle(b, holding, Command::StartTask, Command::None);
    } else if (!dominant.released) {
      out_.ended = TaskOutcome::Aborted;
      set_reason("%.*s aborted: %.*s no longer released", label_size, label.data(), label_size, label.data());
      out_.state = ExecutiveState::Idle;
      select_from_idle(b, holding, Command::Replan, holding ? Command::Hold : Command::Abort);
    } else {
      const BehaviourId c = conflict_of(d);
      const auto& challenger = of(b, c);
      const bool blocked = (c == BehaviourId::Give && of(b, BehaviourId::Receive).enabled) ||  // place first
                           excluded(c, b);
      if (!challenger.released || blocked) {
        confirmations_ = 0;
        old_fresh_ = new_fresh_ = false;
      } else {
        old_fresh_ = old_fresh_ || dominant.activated;
        new_fresh_ = new_fresh_ || challenger.activated;
        if (old_fresh_ && new_fresh_) {  // one evaluation: both re-sensed since the last one
          old_fresh_ = new_fresh_ = false;
          if (dominant.period - challenger.period > params_.k_new_old)  // p_old − p_new > K_new_old
            ++confirmations_;
          else
            confirmations_ = 0;
        }
      }
      if (confirmations_ >= params_.n_confirm) {
        const auto new_label = behaviour_label(c);
        set_reason("switch %.*s -> %.*s: p_old - p_new = %d - %d > K_new_old = %d on %d evaluations", label_size,
                   label.data(), static_cast<int>(new_label.size()), new_label.data(), dominant.period,
                   challenger.period, params_.k_new_old, confirmations_);
        out_.ended = TaskOutcome::Switched;
        ++out_.task_switches;
        enter(state_of(c), challenger);
        out_.command = Command::Replan;
      } else if (dominant.target_human != out_.human || dominant.target_object != out_.object ||
                 dominant.target_hand != out_.hand) {
        // selectTarget(): the executive follows the dominant behaviour's target.
        out_.human.assign(dominant.target_human);
        out_.object.assign(dominant.target_object);
        out_.hand = dominant.target_hand;
        out_.command = Command::Replan;
        ++out_.target_switches;
        out_.retry = recovery_ != nullptr ? recovery_->failures(out_.state, out_.human, out_.object) : 0;
        set_reason("%.*s target changed: human '%s' hand %d object '%s'", label_size, label.data(),
                   out_.human.c_str(), out_.hand, out_.object.c_str());
      }
    }
  }
  out_.pending_confirmations = confirmations_;

  // setCost(): α = min(α_AVOID, α_task); AVOID's stop wins over forward motion, and
  // over a back-off only when a human is at contact (see the header).
  out_.alpha_task = out_.state == ExecutiveState::Idle ? 1.0 : of(b, dominant_of(out_.state)).alpha;
  out_.stop = avoid_stop && !backing_off(out_.state, b, human_at_contact);
  out_.alpha = out_.stop ? 0.0 : std::min(out_.alpha_avoid, out_.alpha_task);
  return out_;
}

}  // namespace heed::controller

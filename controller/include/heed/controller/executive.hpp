// The executive (SPEC §4; the paper's §2.2.3 and Algorithm 2, selectActivity()).
//
// Each attention tick, after the behaviours, `step()` reads their states and the
// gripper and decides the task triple (dominant behaviour, human, object/target),
// the command for the trajectory layer, and the speed α:
//
//  - States IDLE, PICK, PLACE, GIVE, RECEIVE; a task's behaviour is its dominant one.
//  - Candidates: released task behaviours consistent with the gripper (holding →
//    PLACE, GIVE; empty → PICK, RECEIVE). From IDLE the shortest period wins; ties go
//    to the human-directed task (GIVE/RECEIVE before PLACE/PICK).
//  - Place first: holding while a human offers an object (RECEIVE enabled but the
//    gripper full) removes GIVE from the candidates: place, then receive.
//  - Commitment: the task stays while its dominant behaviour stays released. The
//    conflicting behaviour (RECEIVE↔PICK, GIVE↔PLACE) takes over only when
//    p_old − p_new > K_new_old holds on N_confirm consecutive evaluations. An
//    evaluation is a tick by which both behaviours have been re-sensed since the
//    previous one (heed's reading of "repeated indication": one outlying sensing of
//    either behaviour counts at most once, however long its period).
//  - Completion, read from the gripper: PICK and RECEIVE end when it holds, PLACE
//    and GIVE when it no longer does. Then IDLE and select again in the same tick.
//  - Dominant no longer released (the human left, the object vanished): abort and
//    select again in the same tick (holding → PLACE).
//  - Target: the dominant behaviour's target; when it changes, replan (a target
//    switch, counted in target_switches). The behaviours commit to their targets
//    (behaviours/common.hpp: better by a margin on N_confirm sensings, or the old
//    target gone), so a target switch is rare, not sensor noise.
//  - Recovery (task_recovery.hpp): when the task layer reports that the task failed
//    (task_failed()), the executive returns to IDLE and selects again; a candidate
//    whose (task, human, object) is waiting out its back-off is not started, so other
//    work goes first, and the failed one is started again once it is due (retry > 0).
//  - Handover memory (heed's addition, from SPEC §4's task phases): an object just
//    received goes to PLACE, not back to a human by GIVE, until it is placed; an
//    object just given is not taken back by RECEIVE while the human still holds it
//    within reach (a new offer starts when RECEIVE stops seeing it, e.g. the hand is
//    lowered, and sees it again).
//  - α = min(α_AVOID, α_task) (SPEC §4). AVOID's 0 has two causes (Eq. 13): a human
//    at contact (σ1 ≤ 0.1 m), or a human who does not see the robot. A stop for
//    contact wins over everything. A stop for "not seen" wins over any forward
//    motion, but not over a back-off: when the task's own human looks away during
//    GIVE or RECEIVE, Eq. 18 asks for α = −1 (move back along the trajectory, away
//    from the person) and min(0, −1) = −1, as SPEC §4 writes it; without this Eq. 18's
//    second case could never act, since a person looking away always also trips
//    AVOID's visibility case. The separation monitor (SPEC §7) still caps |α| and
//    stops a backward motion like any other. AVOID's stop itself does not wait for
//    the executive: the system hands it to the trajectory layer before calling step()
//    (attention_system.hpp), with the same exception for the task in progress.
//
// Commands are events: Command::None on a tick where nothing changes. StartTask
// (from IDLE), Replan (abort the current motion, plan the new or re-targeted task
// from the current state: switches, re-targets, abort-and-reselect), Abort (stop and
// retreat, nothing else to do, gripper empty), Hold (stop and keep the held object:
// nothing else to do while holding).
//
// Real-time safe: step() allocates nothing (ids fit kIdCapacity; the reason is
// formatted into a fixed buffer).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "heed/controller/attention_params.hpp"
#include "heed/controller/behaviour.hpp"
#include "heed/controller/task_recovery.hpp"
#include "heed/core/messages.hpp"

namespace heed::controller {

enum class Command : std::uint8_t { None = 0, StartTask = 1, Abort = 2, Replan = 3, Hold = 4 };
std::string_view command_name(Command command);  // "none", "start", "abort", "replan", "hold"

// How the last task ended, for the phase records.
enum class TaskOutcome : std::uint8_t { Running = 0, Done = 1, Aborted = 2, Switched = 3 };
std::string_view outcome_name(TaskOutcome outcome);

using BehaviourStates = std::array<msg::BehaviourState, msg::kBehaviourCount>;

struct ExecutiveOutput {
  msg::ExecutiveState state = msg::ExecutiveState::Idle;
  std::string human;         // the task triple's human ("" none)
  std::string object;        // its object or place target ("" none)
  int hand = -1;             // target hand for GIVE/RECEIVE
  Command command = Command::None;
  std::array<char, 160> reason{};  // why this tick's command (empty for None)
  TaskOutcome ended = TaskOutcome::Running;  // how the previous task ended, this tick
  double alpha = 1.0;        // min(α_AVOID, α_task), 0 when AVOID stops
  double alpha_avoid = 1.0;  // α_AVOID
  double alpha_task = 1.0;   // α of the dominant behaviour (1 in IDLE)
  bool stop = false;         // AVOID's stop (also delivered ahead of the executive)
  int pending_confirmations = 0;  // evaluations so far in favour of a switch
  std::int64_t task_switches = 0;  // cumulative commitment-breaking switches
  std::int64_t target_switches = 0;  // cumulative changes of the task's target (human, object, hand)
  int retry = 0;  // a StartTask/Replan of a triple that failed this many times before (0: a first try)

  std::string_view reason_text() const { return reason.data(); }
};

class Executive {
 public:
  // `recovery`: the failed triples (owned by the caller, may be null: none fail).
  explicit Executive(ExecutiveParams params, const TaskRecovery* recovery = nullptr);

  // One evaluation (Algorithm 2). `holding`: the gripper holds an object.
  // `human_at_contact`: a human is within spaces.contact_m (AVOID's stop is then its
  // contact case, which also stops a back-off); the default keeps every AVOID stop a
  // stop. Real-time safe.
  const ExecutiveOutput& step(const BehaviourStates& behaviours, bool holding, bool human_at_contact = true);
  // Whether the dominant behaviour of `state` backs off (α < 0) in `behaviours` and
  // AVOID's stop, if any, may give way to it (no human at contact).
  static bool backing_off(msg::ExecutiveState state, const BehaviourStates& behaviours, bool human_at_contact);
  // The task layer reports that the current task failed: back to IDLE; the next step()
  // selects again (the recovery has recorded the failure). Real-time safe.
  void task_failed();
  const ExecutiveOutput& output() const { return out_; }
  // A live parameter edit: the current task and its confirmation count are kept.
  void set_params(const ExecutiveParams& params) { params_ = params; }
  const ExecutiveParams& params() const { return params_; }
  void reset();

  // What the robot just gave is not taken back until RECEIVE has seen no offer of it
  // for this many steps (the person lowered the hand; 1 s at the 10 ms attention tick),
  // or sees another object offered; not at the first sensing without an offer, which
  // comes right after the handover, before perception puts the object in the hand.
  static constexpr int kForgetGivenSteps = 100;

 private:
  void select_from_idle(const BehaviourStates& b, bool holding, Command if_found, Command if_none);
  void enter(msg::ExecutiveState state, const msg::BehaviourState& dominant);
  void set_reason(const char* format, ...) __attribute__((format(printf, 2, 3)));

  bool waiting(msg::BehaviourId id, const msg::BehaviourState& b) const;

  ExecutiveParams params_;
  const TaskRecovery* recovery_;
  ExecutiveOutput out_;
  bool failed_ = false;  // task_failed() since the last step
  bool excluded(msg::BehaviourId id, const BehaviourStates& b) const;

  int confirmations_ = 0;
  std::string just_given_;     // object handed to a human by the last GIVE
  // Steps since RECEIVE last saw just_given_ offered (kForgetGivenSteps).
  int given_unoffered_steps_ = 0;
  std::string just_received_;  // object taken from a human by the last RECEIVE
  bool old_fresh_ = false;
  bool new_fresh_ = false;
};

}  // namespace heed::controller

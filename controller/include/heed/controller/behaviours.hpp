// The seven attentional behaviours of SPEC §3 (the paper's §2.2.2), one factory each.
//
// Each is implemented in its own file, controller/src/behaviours/<name>.cpp, with the
// paper's equation numbers beside the lines that implement them. The table of SPEC §3
// is the contract; where heed decides something the table leaves open, the file's
// header says so. `make_behaviour` builds one by id; AttentionSystem builds all seven.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "heed/controller/attention_params.hpp"
#include "heed/controller/behaviour.hpp"
#include "heed/controller/task_recovery.hpp"

namespace heed::controller {

// What a behaviour may know beyond the facts, kept up to date by its owner
// (AttentionSystem) before every tick; the behaviour holds a pointer to it. Without a
// context (nullptr: unit tests of one behaviour) nothing is known: AVOID treats
// everyone as someone the arm could meet, and no target has failed.
struct BehaviourContext {
  std::string_view task_human;          // the current task's human ("" none): AVOID
  std::span<const msg::Vec3> arm_path;  // tcp points of the arm's remaining path (empty at rest): AVOID
  const TaskRecovery* recovery = nullptr;  // failed triples rank below others: PICK, PLACE, GIVE, RECEIVE
};

std::unique_ptr<Behaviour> make_search(const AttentionParams& params, const BehaviourContext* context = nullptr);
std::unique_ptr<Behaviour> make_track(const AttentionParams& params, const BehaviourContext* context = nullptr);
std::unique_ptr<Behaviour> make_avoid(const AttentionParams& params, const BehaviourContext* context = nullptr);
std::unique_ptr<Behaviour> make_pick(const AttentionParams& params, const BehaviourContext* context = nullptr);
std::unique_ptr<Behaviour> make_place(const AttentionParams& params, const BehaviourContext* context = nullptr);
std::unique_ptr<Behaviour> make_give(const AttentionParams& params, const BehaviourContext* context = nullptr);
std::unique_ptr<Behaviour> make_receive(const AttentionParams& params, const BehaviourContext* context = nullptr);

std::unique_ptr<Behaviour> make_behaviour(msg::BehaviourId id, const AttentionParams& params,
                                          const BehaviourContext* context = nullptr);

}  // namespace heed::controller

// The seven attentional behaviours of SPEC §3 (the paper's §2.2.2), one factory each.
//
// Each is implemented in its own file, controller/src/behaviours/<name>.cpp, with the
// paper's equation numbers beside the lines that implement them. The table of SPEC §3
// is the contract; where heed decides something the table leaves open, the file's
// header says so. `make_behaviour` builds one by id; AttentionSystem builds all seven.
#pragma once

#include <memory>

#include "heed/controller/attention_params.hpp"
#include "heed/controller/behaviour.hpp"

namespace heed::controller {

std::unique_ptr<Behaviour> make_search(const AttentionParams& params);
std::unique_ptr<Behaviour> make_track(const AttentionParams& params);
std::unique_ptr<Behaviour> make_avoid(const AttentionParams& params);
std::unique_ptr<Behaviour> make_pick(const AttentionParams& params);
std::unique_ptr<Behaviour> make_place(const AttentionParams& params);
std::unique_ptr<Behaviour> make_give(const AttentionParams& params);
std::unique_ptr<Behaviour> make_receive(const AttentionParams& params);

std::unique_ptr<Behaviour> make_behaviour(msg::BehaviourId id, const AttentionParams& params);

}  // namespace heed::controller

// make_behaviour: the one place that maps a BehaviourId to its file's factory.
#include "heed/controller/behaviours.hpp"

namespace heed::controller {

std::unique_ptr<Behaviour> make_behaviour(msg::BehaviourId id, const AttentionParams& params,
                                          const BehaviourContext* context) {
  switch (id) {
    case msg::BehaviourId::Search: return make_search(params, context);
    case msg::BehaviourId::Track: return make_track(params, context);
    case msg::BehaviourId::Avoid: return make_avoid(params, context);
    case msg::BehaviourId::Pick: return make_pick(params, context);
    case msg::BehaviourId::Place: return make_place(params, context);
    case msg::BehaviourId::Give: return make_give(params, context);
    case msg::BehaviourId::Receive: return make_receive(params, context);
  }
  return nullptr;
}

}  // namespace heed::controller

// The vocabulary of the messages: behaviour and task names, and which behaviour
// dominates which task.
#include "heed/core/messages.hpp"

namespace heed::msg {

std::string_view behaviour_name(BehaviourId id) {
  switch (id) {
    case BehaviourId::Search: return "search";
    case BehaviourId::Track: return "track";
    case BehaviourId::Avoid: return "avoid";
    case BehaviourId::Pick: return "pick";
    case BehaviourId::Place: return "place";
    case BehaviourId::Give: return "give";
    case BehaviourId::Receive: return "receive";
  }
  return "?";
}

std::string_view behaviour_label(BehaviourId id) {
  switch (id) {
    case BehaviourId::Search: return "SEARCH";
    case BehaviourId::Track: return "TRACK";
    case BehaviourId::Avoid: return "AVOID";
    case BehaviourId::Pick: return "PICK";
    case BehaviourId::Place: return "PLACE";
    case BehaviourId::Give: return "GIVE";
    case BehaviourId::Receive: return "RECEIVE";
  }
  return "?";
}

std::string_view state_name(ExecutiveState state) {
  switch (state) {
    case ExecutiveState::Idle: return "idle";
    case ExecutiveState::Pick: return "pick";
    case ExecutiveState::Place: return "place";
    case ExecutiveState::Give: return "give";
    case ExecutiveState::Receive: return "receive";
  }
  return "?";
}

std::optional<BehaviourId> behaviour_from_name(std::string_view name) {
  for (int i = 0; i < kBehaviourCount; ++i) {
    const auto id = static_cast<BehaviourId>(i);
    if (behaviour_name(id) == name) return id;
  }
  return std::nullopt;
}

std::optional<ExecutiveState> state_from_name(std::string_view name) {
  for (const auto s : {ExecutiveState::Idle, ExecutiveState::Pick, ExecutiveState::Place, ExecutiveState::Give,
                       ExecutiveState::Receive})
    if (state_name(s) == name) return s;
  return std::nullopt;
}

ExecutiveState state_of(BehaviourId task) {
  switch (task) {
    case BehaviourId::Pick: return ExecutiveState::Pick;
    case BehaviourId::Place: return ExecutiveState::Place;
    case BehaviourId::Give: return ExecutiveState::Give;
    case BehaviourId::Receive: return ExecutiveState::Receive;
    default: return ExecutiveState::Idle;
  }
}

BehaviourId dominant_of(ExecutiveState state) {
  switch (state) {
    case ExecutiveState::Pick: return BehaviourId::Pick;
    case ExecutiveState::Place: return BehaviourId::Place;
    case ExecutiveState::Give: return BehaviourId::Give;
    case ExecutiveState::Receive: return BehaviourId::Receive;
    case ExecutiveState::Idle: break;
  }
  return BehaviourId::Search;
}

}  // namespace heed::msg

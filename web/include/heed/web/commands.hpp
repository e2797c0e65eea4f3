// Validation of the dashboard's command messages, apart from the server that
// receives them and the node that forwards them.
//
// A client sends text such as
//   {"type":"command","id":7,"token":"…","command":"SetSpeed","argument":"0.5"}
//   {"type":"record","id":8,"token":"…","action":"start"}
// `command` is a msg::ScenarioCommand name ("Start", "Pause", "Resume", "Reset",
// "Load", "SetSpeed", "InjectEvent", "SetParameter", "Stop") or its short alias
// ("start", "pause", "resume", "reset", "load", "speed", "inject", "set", "stop").
// Every message needs the token. Arguments are checked here: Load names a known
// scenario, SetSpeed a factor in clock.real_time_factor's range, InjectEvent a JSON
// object whose "kind" is a known event, SetParameter "key=value" for a registered
// live parameter with a valid value. A refusal carries a reason naming the field,
// the value it got and what is allowed; the reply JSON echoes the client's id.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/messages.hpp"

namespace heed::config {
class Config;
}

namespace heed::web {

struct CommandRules {
  std::string token;                   // required, non-empty
  std::vector<std::string> scenarios;  // allowed Load arguments; empty = any safe name
  std::vector<std::string> event_kinds{"look_away", "look_at_robot", "walk_in", "walk_out",
                                       "offer_object", "take_object", "stop"};
  const config::Config* config = nullptr;  // validates SetParameter values (null: key only)
};

enum class RequestKind : std::uint8_t { Scenario, RecordStart, RecordStop };

struct ValidatedRequest {
  RequestKind kind = RequestKind::Scenario;
  msg::ScenarioControl control;  // command and argument (stamp and id set by the node)
  std::string client_id_json = "null";  // the client's "id", echoed in the reply
};

struct ValidationResult {
  std::optional<ValidatedRequest> request;  // set when accepted
  std::string reason;                       // why it was refused
  std::string client_id_json = "null";
};

[[nodiscard]] ValidationResult validate_request(std::string_view text, const CommandRules& rules);

// Reply texts of the dashboard protocol.
std::string accepted_reply(const std::string& client_id_json, std::int64_t command_id,
                           std::string_view detail = {});
std::string refused_reply(const std::string& client_id_json, std::string_view reason);

}  // namespace heed::web

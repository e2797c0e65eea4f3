// Command validation (see commands.hpp).
#include "heed/web/commands.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/message_json.hpp"

namespace heed::web {
namespace {

using nlohmann::json;

bool same_token(std::string_view a, std::string_view b) {
  // Compare in time independent of where they differ.
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const auto x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0u;
    const auto y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0u;
    diff |= x ^ y;
  }
  return diff == 0;
}

std::optional<msg::ScenarioCommand> command_of(std::string_view name) {
  using C = msg::ScenarioCommand;
  if (auto c = msg::parse_scenario_command(name)) return c;
  static constexpr std::pair<std::string_view, C> kAliases[] = {
      {"start", C::Start},       {"pause", C::Pause},         {"resume", C::Resume},
      {"reset", C::Reset},       {"load", C::Load},           {"speed", C::SetSpeed},
      {"inject", C::InjectEvent}, {"set", C::SetParameter},   {"stop", C::Stop}};
  for (const auto& [alias, c] : kAliases) {
    if (alias == name) return c;
  }
  return std::nullopt;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

bool safe_name(std::string_view name) {
  return !name.empty() && name.size() <= 128 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  }) && name.find("..") == std::string_view::npos;
}

// Whether the argument is valid for the command; the error gives the reason.
Status check_argument(msg::ScenarioCommand command, const std::string& argument, const CommandRules& rules) {
  using C = msg::ScenarioCommand;
  switch (command) {
    case C::Start: case C::Pause: case C::Resume: case C::Reset: case C::Stop:
      return {};
    case C::Load:
      if (!rules.scenarios.empty()) {
        if (std::find(rules.scenarios.begin(), rules.scenarios.end(), argument) == rules.scenarios.end())
          return Error{"Load: scenario \"" + argument + "\" is unknown; expected one of " + join(rules.scenarios)};
        return {};
      }
      if (!safe_name(argument)) return Error{"Load: scenario \"" + argument + "\" is not a valid name"};
      return {};
    case C::SetSpeed: {
      double min = 0.01;
      double max = 100;
      if (const auto* spec = config::find_spec("clock.real_time_factor")) {
        min = spec->min;
        max = spec->max;
      }
      char* end = nullptr;
      const double v = std::strtod(argument.c_str(), &end);
      if (argument.empty() || end != argument.c_str() + argument.size() || !std::isfinite(v) || v < min ||
          v > max)
        return Error{"SetSpeed: speed \"" + argument + "\": expected a number in [" + number_text(min) + ", " +
                     number_text(max) + "]"};
      return {};
    }
    case C::InjectEvent: {
      const json e = json::parse(argument, nullptr, false);
      if (e.is_discarded() || !e.is_object())
        return Error{"InjectEvent: argument must be a JSON object such as {\"kind\":\"look_away\",\"human\":\"h1\"}"};
      if (!e.contains("kind") || !e["kind"].is_string())
        return Error{"InjectEvent: the event needs a string \"kind\"; expected one of " + join(rules.event_kinds)};
      const std::string kind = e["kind"];
      if (std::find(rules.event_kinds.begin(), rules.event_kinds.end(), kind) == rules.event_kinds.end())
        return Error{"InjectEvent: kind \"" + kind + "\" is unknown; expected one of " + join(rules.event_kinds)};
      return {};
    }
    case C::SetParameter: {
      const auto eq = argument.find('=');
      if (eq == std::string::npos || eq == 0)
        return Error{"SetParameter: \"" + argument + "\": expected key=value"};
      const std::string key = argument.substr(0, eq);
      const auto* spec = config::find_spec(key);
      if (!spec) return Error{"SetParameter: " + key + " is not a registered parameter"};
      if (!spec->live) return Error{"SetParameter: " + key + " cannot be changed while running"};
      if (rules.config) {
        config::Config copy = *rules.config;
        if (auto s = copy.set(argument); !s) return Error{"SetParameter: " + s.message()};
      }
      return {};
    }
  }
  return Error{"unknown command"};
}

}  // namespace

ValidationResult validate_request(std::string_view text, const CommandRules& rules) {
  ValidationResult result;
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    result.reason = "malformed JSON";
    return result;
  }
  if (!j.is_object()) {
    result.reason = "expected a JSON object";
    return result;
  }
  if (j.contains("id")) result.client_id_json = j["id"].dump();
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) {
    result.reason = "missing \"type\" (\"command\" or \"record\")";
    return result;
  }
  const auto token = j.find("token");
  if (rules.token.empty()) {
    result.reason = "commands are disabled (no token configured)";
    return result;
  }
  if (token == j.end() || (token->is_string() && token->get_ref<const std::string&>().empty())) {
    result.reason = "a token is required";
    return result;
  }
  if (!token->is_string() || !same_token(token->get_ref<const std::string&>(), rules.token)) {
    result.reason = "wrong token";
    return result;
  }
  ValidatedRequest request;
  request.client_id_json = result.client_id_json;
  if (*type == "record") {
    const auto action = j.value("action", std::string{});
    if (action == "start") {
      request.kind = RequestKind::RecordStart;
    } else if (action == "stop") {
      request.kind = RequestKind::RecordStop;
    } else {
      result.reason = "record: action \"" + action + "\": expected \"start\" or \"stop\"";
      return result;
    }
    result.request = std::move(request);
    return result;
  }
  if (*type != "command") {
    result.reason = "unknown message type " + type->dump() + "; expected \"command\" or \"record\"";
    return result;
  }
  const auto name = j.find("command");
  if (name == j.end() || !name->is_string()) {
    result.reason = "missing \"command\"";
    return result;
  }
  const auto command = command_of(name->get_ref<const std::string&>());
  if (!command) {
    result.reason = "unknown command " + name->dump() +
                    "; expected Start, Pause, Resume, Reset, Load, SetSpeed, InjectEvent, "
                    "SetParameter or Stop";
    return result;
  }
  std::string argument;
  if (const auto a = j.find("argument"); a != j.end()) {
    if (a->is_string()) {
      argument = a->get<std::string>();
    } else if (a->is_number()) {
      argument = a->dump();
    } else if (a->is_object() && *command == msg::ScenarioCommand::InjectEvent) {
      argument = a->dump();
    } else {
      result.reason = "argument must be a string";
      return result;
    }
  }
  if (auto s = check_argument(*command, argument, rules); !s) {
    result.reason = s.message();
    return result;
  }
  request.control.command = *command;
  request.control.argument = std::move(argument);
  result.request = std::move(request);
  return result;
}

std::string accepted_reply(const std::string& client_id_json, std::int64_t command_id,
                           std::string_view detail) {
  json j{{"type", "reply"}, {"ok", true}, {"command_id", command_id}};
  if (!detail.empty()) j["detail"] = detail;
  return R"({"id":)" + client_id_json + "," + j.dump().substr(1);
}

std::string refused_reply(const std::string& client_id_json, std::string_view reason) {
  return R"({"id":)" + client_id_json + "," +
         json{{"type", "reply"}, {"ok", false}, {"reason", reason}}.dump().substr(1);
}

}  // namespace heed::web

// JSON forms of every message type, and a JSON Schema for each topic.
//
// One description per struct (core/src/message_json.cpp) drives to_json, from_json
// and the schema, so the three cannot disagree. Used by `heed topic echo`, the
// dashboard's WebSocket stream, the Foxglove bridge (jsonschema encoding) and MCAP.
// Enums are written as their enumerator names ("Pick", "LockStep"); fields keep the
// C++ names; fixed-size arrays are JSON arrays of that exact length.
//
//   nlohmann::json j = attention_state;              // needs <nlohmann/json.hpp>
//   auto back = j.get<heed::msg::AttentionState>();
//   std::string schema = heed::msg::json_schema(heed::transport::Topic::AttentionState);
//
// from_json is lenient about missing keys (the field keeps its default) and strict
// about everything else: a value of the wrong type throws nlohmann::json::exception,
// an unknown enum name or a non-object where a struct is expected throws
// std::invalid_argument whose message names the field. Non-finite numbers are
// written as null (JSON has no NaN) and do not read back.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include <nlohmann/json_fwd.hpp>

#include "heed/core/messages.hpp"
#include "heed/core/topics.hpp"

namespace heed::msg {

#define HEED_MSG_JSON_DECLARE(Type)                  \
  void to_json(nlohmann::json& j, const Type& value); \
  void from_json(const nlohmann::json& j, Type& value)

// Enums.
HEED_MSG_JSON_DECLARE(ClockMode);
HEED_MSG_JSON_DECLARE(JointCommandMode);
HEED_MSG_JSON_DECLARE(GripperAction);
HEED_MSG_JSON_DECLARE(ObjectShape);
HEED_MSG_JSON_DECLARE(GripperState);
HEED_MSG_JSON_DECLARE(BehaviourId);
HEED_MSG_JSON_DECLARE(ExecutiveState);
HEED_MSG_JSON_DECLARE(PlanTask);
HEED_MSG_JSON_DECLARE(PlanStatus);
HEED_MSG_JSON_DECLARE(ScenarioCommand);
HEED_MSG_JSON_DECLARE(EventLevel);
// Parts.
HEED_MSG_JSON_DECLARE(Pose);
HEED_MSG_JSON_DECLARE(HumanJoint);
HEED_MSG_JSON_DECLARE(HumanTruth);
HEED_MSG_JSON_DECLARE(ObjectTruth);
HEED_MSG_JSON_DECLARE(FixtureTruth);
HEED_MSG_JSON_DECLARE(ContactTruth);
HEED_MSG_JSON_DECLARE(HandFacts);
HEED_MSG_JSON_DECLARE(HumanFacts);
HEED_MSG_JSON_DECLARE(ObjectFacts);
HEED_MSG_JSON_DECLARE(TargetFacts);
HEED_MSG_JSON_DECLARE(FixtureFacts);
HEED_MSG_JSON_DECLARE(BehaviourState);
HEED_MSG_JSON_DECLARE(TrajectoryPoint);
// Topic messages.
HEED_MSG_JSON_DECLARE(Clock);
HEED_MSG_JSON_DECLARE(StepAck);
HEED_MSG_JSON_DECLARE(Heartbeat);
HEED_MSG_JSON_DECLARE(JointState);
HEED_MSG_JSON_DECLARE(JointCommand);
HEED_MSG_JSON_DECLARE(GripperCommand);
HEED_MSG_JSON_DECLARE(WorldTruth);
HEED_MSG_JSON_DECLARE(HumanSkeleton);
HEED_MSG_JSON_DECLARE(ObjectPose);
HEED_MSG_JSON_DECLARE(SpatialFacts);
HEED_MSG_JSON_DECLARE(AttentionState);
HEED_MSG_JSON_DECLARE(PlanRequest);
HEED_MSG_JSON_DECLARE(PlanResult);
HEED_MSG_JSON_DECLARE(ScenarioControl);
HEED_MSG_JSON_DECLARE(ScenarioStatus);
HEED_MSG_JSON_DECLARE(TwinDivergence);
HEED_MSG_JSON_DECLARE(Event);
HEED_MSG_JSON_DECLARE(SafetyScan);

#undef HEED_MSG_JSON_DECLARE

// Enumerator names, e.g. enum_name(BehaviourId::Pick) == "Pick"; parse_* is the inverse.
std::string_view enum_name(BehaviourId value);
std::string_view enum_name(ExecutiveState value);
std::string_view enum_name(ScenarioCommand value);
std::string_view enum_name(EventLevel value);
std::optional<ScenarioCommand> parse_scenario_command(std::string_view name);

// The JSON Schema (draft 2020-12 keywords, nested objects written inline, no $ref)
// of the message type carried on `topic`, as compact JSON text.
std::string json_schema(transport::Topic topic);
// The schema's name: the topic's IDL type name, e.g. "heed::msg::AttentionState".
std::string_view schema_name(transport::Topic topic);

// Calls f(std::type_identity<T>{}) with T the message type carried on `topic`, and
// returns what f returns (the same type for every T). Throws std::invalid_argument
// for Topic::Count. For code that handles samples by topic (echo, MCAP replay).
template <class F> decltype(auto) visit_message_type(transport::Topic topic, F&& f) {
  using transport::Topic;
  switch (topic) {
    case Topic::Clock: return f(std::type_identity<Clock>{});
    case Topic::StepAck: return f(std::type_identity<StepAck>{});
    case Topic::Heartbeat: return f(std::type_identity<Heartbeat>{});
    case Topic::JointState: return f(std::type_identity<JointState>{});
    case Topic::JointCommand: return f(std::type_identity<JointCommand>{});
    case Topic::GripperCommand: return f(std::type_identity<GripperCommand>{});
    case Topic::WorldTruth: return f(std::type_identity<WorldTruth>{});
    case Topic::HumanSkeleton: return f(std::type_identity<HumanSkeleton>{});
    case Topic::ObjectPose: return f(std::type_identity<ObjectPose>{});
    case Topic::SpatialFacts: return f(std::type_identity<SpatialFacts>{});
    case Topic::AttentionState: return f(std::type_identity<AttentionState>{});
    case Topic::PlanRequest: return f(std::type_identity<PlanRequest>{});
    case Topic::PlanResult: return f(std::type_identity<PlanResult>{});
    case Topic::ScenarioControl: return f(std::type_identity<ScenarioControl>{});
    case Topic::ScenarioStatus: return f(std::type_identity<ScenarioStatus>{});
    case Topic::TwinDivergence: return f(std::type_identity<TwinDivergence>{});
    case Topic::Event: return f(std::type_identity<Event>{});
    case Topic::SafetyScan: return f(std::type_identity<SafetyScan>{});
    case Topic::Count: break;
  }
  throw std::invalid_argument("visit_message_type: not a topic");
}

}  // namespace heed::msg

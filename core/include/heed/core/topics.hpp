// The topic table: every heed topic's stable name, rate and QoS, in one place.
//
// A topic carries exactly one message type of messages.hpp; `TopicOf<T>` maps the
// type to its topic. The table in core/src/topics.cpp is the single source of the
// names that `heed topic list` prints and that docs/topics.md documents.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "heed/core/messages.hpp"

namespace heed::transport {

enum class Topic : std::uint8_t {
  Clock, StepAck, Heartbeat, JointState, JointCommand, GripperCommand, WorldTruth,
  HumanSkeleton, ObjectPose, SpatialFacts, AttentionState, PlanRequest, PlanResult,
  ScenarioControl, ScenarioStatus, TwinDivergence, Event, SafetyScan,
  Count
};
inline constexpr int kTopicCount = static_cast<int>(Topic::Count);

enum class Reliability : std::uint8_t { BestEffort, Reliable };
enum class Durability : std::uint8_t { Volatile, TransientLocal };

// QoS of a topic. Zero durations mean "not set" (infinite).
struct QosProfile {
  Reliability reliability = Reliability::Reliable;
  Durability durability = Durability::Volatile;
  int depth = 1;                 // KEEP_LAST depth; 0 = KEEP_ALL
  double deadline_s = 0.0;       // readers are told when a writer misses it
  double liveliness_lease_s = 0.0;  // automatic liveliness lease of writers
};

struct TopicInfo {
  Topic id;
  std::string_view name;       // the DDS topic name, e.g. "heed/JointState"
  std::string_view type_name;  // the IDL type, e.g. "heed::msg::JointState"
  double nominal_rate_hz;      // 0 = on event
  QosProfile qos;
  std::string_view description;
};

const TopicInfo& topic_info(Topic topic);
std::span<const TopicInfo> all_topics();
// Accepts the short name ("JointState") or the full DDS name ("heed/JointState").
std::optional<Topic> find_topic(std::string_view name);

template <class T> struct TopicOf;  // specialised below for each message type
#define HEED_TOPIC_OF(Type, Id) \
  template <> struct TopicOf<msg::Type> { static constexpr Topic value = Topic::Id; }
HEED_TOPIC_OF(Clock, Clock);
HEED_TOPIC_OF(StepAck, StepAck);
HEED_TOPIC_OF(Heartbeat, Heartbeat);
HEED_TOPIC_OF(JointState, JointState);
HEED_TOPIC_OF(JointCommand, JointCommand);
HEED_TOPIC_OF(GripperCommand, GripperCommand);
HEED_TOPIC_OF(WorldTruth, WorldTruth);
HEED_TOPIC_OF(HumanSkeleton, HumanSkeleton);
HEED_TOPIC_OF(ObjectPose, ObjectPose);
HEED_TOPIC_OF(SpatialFacts, SpatialFacts);
HEED_TOPIC_OF(AttentionState, AttentionState);
HEED_TOPIC_OF(PlanRequest, PlanRequest);
HEED_TOPIC_OF(PlanResult, PlanResult);
HEED_TOPIC_OF(ScenarioControl, ScenarioControl);
HEED_TOPIC_OF(ScenarioStatus, ScenarioStatus);
HEED_TOPIC_OF(TwinDivergence, TwinDivergence);
HEED_TOPIC_OF(Event, Event);
HEED_TOPIC_OF(SafetyScan, SafetyScan);
#undef HEED_TOPIC_OF

}  // namespace heed::transport

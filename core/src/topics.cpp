#include "heed/core/topics.hpp"

#include <array>

namespace heed::transport {
namespace {
using R = Reliability;
using D = Durability;
// Safety-relevant topics carry a liveliness lease; their readers set a deadline of
// transport.deadline_factor nominal periods (see dds_transport.cpp). The values
// here are the defaults a reader gets when it names no override.
// clang-format off
constexpr std::array<TopicInfo, kTopicCount> kTopics{{
  {Topic::Clock, "heed/Clock", "heed::msg::Clock", 1000, {R::BestEffort, D::Volatile, 1, 0, 0}, "simulated time, one sample per physics step"},
  {Topic::StepAck, "heed/StepAck", "heed::msg::StepAck", 1000, {R::Reliable, D::Volatile, 0, 0, 0}, "lock-step: a node has finished a step"},
  {Topic::Heartbeat, "heed/Heartbeat", "heed::msg::Heartbeat", 10, {R::Reliable, D::TransientLocal, 1, 0, 0}, "process identity and state; liveliness"},
  {Topic::JointState, "heed/JointState", "heed::msg::JointState", 1000, {R::BestEffort, D::Volatile, 1, 0, 0}, "arm joint positions, velocities, gripper"},
  {Topic::JointCommand, "heed/JointCommand", "heed::msg::JointCommand", 1000, {R::BestEffort, D::Volatile, 1, 0, 0}, "arm joint set points from the trajectory executor"},
  {Topic::GripperCommand, "heed/GripperCommand", "heed::msg::GripperCommand", 0, {R::Reliable, D::TransientLocal, 1, 0, 0}, "open or close the gripper"},
  {Topic::WorldTruth, "heed/WorldTruth", "heed::msg::WorldTruth", 100, {R::BestEffort, D::Volatile, 1, 0, 0}, "simulated ground truth: humans, objects, fixtures"},
  {Topic::HumanSkeleton, "heed/HumanSkeleton", "heed::msg::HumanSkeleton", 30, {R::BestEffort, D::Volatile, 8, 0, 0}, "skeleton tracker output, one sample per human"},
  {Topic::ObjectPose, "heed/ObjectPose", "heed::msg::ObjectPose", 15, {R::BestEffort, D::Volatile, 16, 0, 0}, "marker localiser output, one sample per object"},
  {Topic::SpatialFacts, "heed/SpatialFacts", "heed::msg::SpatialFacts", 30, {R::Reliable, D::TransientLocal, 1, 0, 0}, "SPEC 2.5 facts for the attentional system"},
  {Topic::AttentionState, "heed/AttentionState", "heed::msg::AttentionState", 100, {R::Reliable, D::TransientLocal, 1, 0, 0}, "behaviours and executive, every attention tick"},
  {Topic::PlanRequest, "heed/PlanRequest", "heed::msg::PlanRequest", 0, {R::Reliable, D::Volatile, 4, 0, 0}, "task, start, goals, human snapshot"},
  {Topic::PlanResult, "heed/PlanResult", "heed::msg::PlanResult", 0, {R::Reliable, D::Volatile, 4, 0, 0}, "a timed trajectory or the reason there is none"},
  {Topic::ScenarioControl, "heed/ScenarioControl", "heed::msg::ScenarioControl", 0, {R::Reliable, D::Volatile, 16, 0, 0}, "start, pause, reset, load, inject, set"},
  {Topic::ScenarioStatus, "heed/ScenarioStatus", "heed::msg::ScenarioStatus", 0, {R::Reliable, D::TransientLocal, 1, 0, 0}, "scenario state and the answer to the last command"},
  {Topic::TwinDivergence, "heed/TwinDivergence", "heed::msg::TwinDivergence", 10, {R::BestEffort, D::Volatile, 1, 0, 0}, "mirror twin: predicted vs reported, one per 100 ms window"},
  {Topic::Event, "heed/Event", "heed::msg::Event", 0, {R::Reliable, D::Volatile, 0, 0, 0}, "task switches, grasps, stops, faults"},
  {Topic::SafetyScan, "heed/SafetyScan", "heed::msg::SafetyScan", 25, {R::BestEffort, D::Volatile, 1, 0, 0}, "360 deg safety laser scanner at shin height, for the separation monitor"},
}};
// clang-format on
}  // namespace

const TopicInfo& topic_info(Topic topic) { return kTopics[static_cast<std::size_t>(topic)]; }

std::span<const TopicInfo> all_topics() { return kTopics; }

std::optional<Topic> find_topic(std::string_view name) {
  for (const auto& t : kTopics) {
    if (t.name == name || t.name.substr(5) == name) return t.id;
  }
  return std::nullopt;
}

}  // namespace heed::transport

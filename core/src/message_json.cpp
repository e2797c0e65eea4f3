// JSON conversion and JSON Schemas of the message types (see message_json.hpp).
//
// Each struct is described once, as a tuple of (name, member pointer) pairs; the
// writer, the reader and the schema generator all walk that tuple.
#include "heed/core/message_json.hpp"

#include <array>
#include <cstdint>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

namespace heed::msg {
namespace {

using nlohmann::json;

// --- enums ------------------------------------------------------------------------

template <class E> struct EnumNames;
#define HEED_ENUM_NAMES(Type, ...)                                  \
  template <> struct EnumNames<Type> {                              \
    static constexpr auto names = std::to_array<std::string_view>({__VA_ARGS__}); \
    static constexpr std::string_view type = #Type;                 \
  }
HEED_ENUM_NAMES(ClockMode, "RealTime", "LockStep");
HEED_ENUM_NAMES(JointCommandMode, "Position", "Stop");
HEED_ENUM_NAMES(GripperAction, "Open", "Close");
HEED_ENUM_NAMES(ObjectShape, "Box", "Cylinder");
HEED_ENUM_NAMES(GripperState, "Open", "Closed", "Holding");
HEED_ENUM_NAMES(BehaviourId, "Search", "Track", "Avoid", "Pick", "Place", "Give", "Receive");
HEED_ENUM_NAMES(ExecutiveState, "Idle", "Pick", "Place", "Give", "Receive");
HEED_ENUM_NAMES(PlanTask, "MoveTo", "Pick", "Place", "Give", "Receive", "Retreat");
HEED_ENUM_NAMES(PlanStatus, "Ok", "NoIk", "StartInCollision", "GoalInCollision", "Timeout",
                "Cancelled", "InvalidRequest");
HEED_ENUM_NAMES(ScenarioCommand, "Start", "Pause", "Resume", "Reset", "Load", "SetSpeed",
                "InjectEvent", "SetParameter", "Stop");
HEED_ENUM_NAMES(EventLevel, "Info", "Warning", "Error");
#undef HEED_ENUM_NAMES

template <class E> std::string_view name_of(E value) {
  const auto index = static_cast<std::size_t>(value);
  const auto& names = EnumNames<E>::names;
  return index < names.size() ? names[index] : std::string_view{"?"};
}

template <class E> std::optional<E> parse_name(std::string_view name) {
  const auto& names = EnumNames<E>::names;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<E>(i);
  }
  return std::nullopt;
}

template <class E> void enum_to_json(json& j, E value) { j = std::string(name_of(value)); }

template <class E> void enum_from_json(const json& j, E& value) {
  const auto parsed = parse_name<E>(j.get_ref<const std::string&>());
  if (!parsed) {
    std::string allowed;
    for (auto n : EnumNames<E>::names) allowed += (allowed.empty() ? "" : ", ") + std::string(n);
    throw std::invalid_argument(std::string(EnumNames<E>::type) + " = \"" +
                                j.get<std::string>() + "\": expected one of " + allowed);
  }
  value = *parsed;
}

// --- struct descriptions ------------------------------------------------------------

template <class S, class M> struct Field {
  const char* name;
  M S::*member;
};
template <class S, class M> constexpr Field<S, M> field(const char* name, M S::*member) {
  return {name, member};
}

template <class T> struct Describe;
#define HEED_DESCRIBE(Type, ...)                                          \
  template <> struct Describe<Type> {                                     \
    static constexpr std::string_view type = #Type;                       \
    static constexpr auto fields() {                                      \
      using S = Type;                                                     \
      return std::make_tuple(__VA_ARGS__);                                \
    }                                                                     \
  }
#define F(name) field(#name, &S::name)

HEED_DESCRIBE(Pose, F(position), F(orientation));
HEED_DESCRIBE(Clock, F(stamp_ns), F(step), F(mode), F(real_time_factor), F(paused),
              F(topic_totals));
HEED_DESCRIBE(StepAck, F(node), F(step), F(published_per_topic));
HEED_DESCRIBE(Heartbeat, F(node), F(pid), F(stamp_ns), F(state));
HEED_DESCRIBE(JointState, F(stamp_ns), F(position), F(velocity), F(effort), F(gripper_opening),
              F(gripper_holding), F(held_object));
HEED_DESCRIBE(JointCommand, F(stamp_ns), F(mode), F(position), F(velocity), F(source));
HEED_DESCRIBE(GripperCommand, F(stamp_ns), F(action), F(source));
HEED_DESCRIBE(HumanJoint, F(name), F(position));
HEED_DESCRIBE(HumanTruth, F(id), F(pelvis), F(pelvis_velocity), F(head), F(gaze), F(hands),
              F(hand_velocity), F(hand_holding), F(joints));
HEED_DESCRIBE(ObjectTruth, F(id), F(shape), F(size), F(pose), F(velocity), F(holder), F(mass));
HEED_DESCRIBE(FixtureTruth, F(id), F(kind), F(pose), F(size));
HEED_DESCRIBE(ContactTruth, F(human), F(segment), F(robot_link), F(object), F(position), F(normal), F(depth),
              F(segment_radius),
              F(human_velocity), F(began_ns));
HEED_DESCRIBE(WorldTruth, F(stamp_ns), F(scenario), F(humans), F(objects), F(fixtures),
              F(robot_links), F(contacts));
HEED_DESCRIBE(HumanSkeleton, F(stamp_ns), F(id), F(tracked), F(joints), F(gaze));
HEED_DESCRIBE(ObjectPose, F(stamp_ns), F(id), F(visible), F(pose), F(shape), F(size));
HEED_DESCRIBE(HandFacts, F(position), F(velocity), F(reach_cost), F(distance_to_ee), F(holding));
HEED_DESCRIBE(HumanFacts, F(id), F(tracked), F(last_seen_ns), F(pelvis), F(pelvis_velocity),
              F(distance_robot_pelvis), F(distance_human_robot), F(visibility_of_robot), F(gaze),
              F(hands));
HEED_DESCRIBE(ObjectFacts, F(id), F(visible), F(pose), F(shape), F(size), F(velocity), F(distance_to_gripper),
              F(robot_reach_cost), F(holder));
HEED_DESCRIBE(TargetFacts, F(id), F(pose), F(distance_to_gripper), F(robot_reach_cost));
HEED_DESCRIBE(FixtureFacts, F(id), F(kind), F(pose), F(size));
HEED_DESCRIBE(SpatialFacts, F(stamp_ns), F(humans), F(objects), F(targets), F(fixtures), F(gripper),
              F(held_object), F(end_effector), F(end_effector_velocity));
HEED_DESCRIBE(BehaviourState, F(period), F(counter), F(activated), F(released), F(enabled),
              F(alpha), F(target_human), F(target_object), F(target_hand));
HEED_DESCRIBE(AttentionState, F(stamp_ns), F(tick), F(behaviours), F(state), F(task_human),
              F(task_object), F(switch_reason), F(alpha), F(alpha_s), F(tau), F(progress),
              F(fixed_rate), F(protective_stop), F(separation_m), F(protective_distance_m), F(stop_time_s));
HEED_DESCRIBE(PlanRequest, F(stamp_ns), F(request_id), F(task), F(start), F(goals), F(target),
              F(object), F(human), F(humans), F(use_cost));
HEED_DESCRIBE(TrajectoryPoint, F(time), F(position), F(velocity), F(acceleration));
HEED_DESCRIBE(PlanResult, F(stamp_ns), F(request_id), F(status), F(reason), F(planning_time_s),
              F(duration_s), F(path), F(trajectory), F(sample_period_s));
HEED_DESCRIBE(ScenarioControl, F(stamp_ns), F(command_id), F(command), F(argument));
HEED_DESCRIBE(ScenarioStatus, F(stamp_ns), F(scenario), F(state), F(last_command_id),
              F(last_command_result), F(session_id));
HEED_DESCRIBE(TwinDivergence, F(stamp_ns), F(joint_error), F(max_joint_error),
              F(end_effector_error), F(predicted_min_separation), F(actual_min_separation),
              F(horizon_s), F(predicted_links));
HEED_DESCRIBE(Event, F(stamp_ns), F(source), F(level), F(kind), F(detail));
HEED_DESCRIBE(SafetyScan, F(stamp_ns), F(origin), F(angle_min), F(angle_increment), F(range_max), F(ranges));
#undef F
#undef HEED_DESCRIBE

template <class T> void struct_to_json(json& j, const T& value) {
  j = json::object();
  std::apply([&](const auto&... f) { ((j[f.name] = value.*(f.member)), ...); },
             Describe<T>::fields());
}

template <class T> void struct_from_json(const json& j, T& value) {
  if (!j.is_object()) {
    throw std::invalid_argument(std::string(Describe<T>::type) + ": expected an object, got " +
                                j.type_name());
  }
  auto read = [&](const auto& f) {
    const auto it = j.find(f.name);
    if (it == j.end()) return;
    try {
      it->get_to(value.*(f.member));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(Describe<T>::type) + "." + f.name + ": " + e.what());
    }
  };
  std::apply([&](const auto&... f) { (read(f), ...); }, Describe<T>::fields());
}

// --- schemas ------------------------------------------------------------------------

template <class T> struct IsStdArray : std::false_type {};
template <class E, std::size_t N> struct IsStdArray<std::array<E, N>> : std::true_type {};
template <class T> struct IsStdVector : std::false_type {};
template <class E> struct IsStdVector<std::vector<E>> : std::true_type {};

template <class T> json schema_of() {
  if constexpr (std::is_same_v<T, bool>) {
    return {{"type", "boolean"}};
  } else if constexpr (std::is_enum_v<T>) {
    json names = json::array();
    for (auto n : EnumNames<T>::names) names.push_back(std::string(n));
    return {{"type", "string"}, {"enum", names}};
  } else if constexpr (std::is_integral_v<T>) {
    return {{"type", "integer"}};
  } else if constexpr (std::is_floating_point_v<T>) {
    return {{"type", "number"}};
  } else if constexpr (std::is_same_v<T, std::string>) {
    return {{"type", "string"}};
  } else if constexpr (IsStdArray<T>::value) {
    constexpr auto n = std::tuple_size_v<T>;
    return {{"type", "array"},
            {"items", schema_of<typename T::value_type>()},
            {"minItems", n},
            {"maxItems", n}};
  } else if constexpr (IsStdVector<T>::value) {
    return {{"type", "array"}, {"items", schema_of<typename T::value_type>()}};
  } else {
    json properties = json::object();
    json required = json::array();
    std::apply(
        [&](const auto&... f) {
          ((properties[f.name] =
                schema_of<std::remove_cvref_t<decltype(std::declval<T>().*(f.member))>>(),
            required.push_back(f.name)),
           ...);
        },
        Describe<T>::fields());
    return {{"type", "object"}, {"title", std::string(Describe<T>::type)},
            {"properties", properties}, {"required", required}};
  }
}

}  // namespace

#define HEED_ENUM_JSON(Type)                                                       \
  void to_json(json& j, const Type& value) { enum_to_json(j, value); }             \
  void from_json(const json& j, Type& value) { enum_from_json(j, value); }
HEED_ENUM_JSON(ClockMode)
HEED_ENUM_JSON(JointCommandMode)
HEED_ENUM_JSON(GripperAction)
HEED_ENUM_JSON(ObjectShape)
HEED_ENUM_JSON(GripperState)
HEED_ENUM_JSON(BehaviourId)
HEED_ENUM_JSON(ExecutiveState)
HEED_ENUM_JSON(PlanTask)
HEED_ENUM_JSON(PlanStatus)
HEED_ENUM_JSON(ScenarioCommand)
HEED_ENUM_JSON(EventLevel)
#undef HEED_ENUM_JSON

#define HEED_STRUCT_JSON(Type)                                                     \
  void to_json(json& j, const Type& value) { struct_to_json(j, value); }           \
  void from_json(const json& j, Type& value) { struct_from_json(j, value); }
HEED_STRUCT_JSON(Pose)
HEED_STRUCT_JSON(HumanJoint)
HEED_STRUCT_JSON(HumanTruth)
HEED_STRUCT_JSON(ObjectTruth)
HEED_STRUCT_JSON(FixtureTruth)
HEED_STRUCT_JSON(ContactTruth)
HEED_STRUCT_JSON(HandFacts)
HEED_STRUCT_JSON(HumanFacts)
HEED_STRUCT_JSON(ObjectFacts)
HEED_STRUCT_JSON(TargetFacts)
HEED_STRUCT_JSON(FixtureFacts)
HEED_STRUCT_JSON(BehaviourState)
HEED_STRUCT_JSON(TrajectoryPoint)
HEED_STRUCT_JSON(Clock)
HEED_STRUCT_JSON(StepAck)
HEED_STRUCT_JSON(Heartbeat)
HEED_STRUCT_JSON(JointState)
HEED_STRUCT_JSON(JointCommand)
HEED_STRUCT_JSON(GripperCommand)
HEED_STRUCT_JSON(WorldTruth)
HEED_STRUCT_JSON(HumanSkeleton)
HEED_STRUCT_JSON(ObjectPose)
HEED_STRUCT_JSON(SpatialFacts)
HEED_STRUCT_JSON(AttentionState)
HEED_STRUCT_JSON(PlanRequest)
HEED_STRUCT_JSON(PlanResult)
HEED_STRUCT_JSON(ScenarioControl)
HEED_STRUCT_JSON(ScenarioStatus)
HEED_STRUCT_JSON(TwinDivergence)
HEED_STRUCT_JSON(Event)
HEED_STRUCT_JSON(SafetyScan)
#undef HEED_STRUCT_JSON

std::string_view enum_name(BehaviourId value) { return name_of(value); }
std::string_view enum_name(ExecutiveState value) { return name_of(value); }
std::string_view enum_name(ScenarioCommand value) { return name_of(value); }
std::string_view enum_name(EventLevel value) { return name_of(value); }
std::optional<ScenarioCommand> parse_scenario_command(std::string_view name) {
  return parse_name<ScenarioCommand>(name);
}

std::string json_schema(transport::Topic topic) {
  json schema = visit_message_type(topic, [](auto type) {
    return schema_of<typename decltype(type)::type>();
  });
  schema["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  schema["description"] = std::string(transport::topic_info(topic).description);
  return schema.dump();
}

std::string_view schema_name(transport::Topic topic) {
  return transport::topic_info(topic).type_name;
}

}  // namespace heed::msg

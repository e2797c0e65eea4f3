// JSON forms of the messages: every type round-trips exactly, enums are written by
// name, bad input is refused with the field's name, and every message written
// validates against its topic's JSON Schema.
#include <gtest/gtest.h>

#include <random>

#include <nlohmann/json.hpp>

#include "heed/core/message_json.hpp"

using namespace heed::msg;
using heed::transport::Topic;
using heed::transport::kTopicCount;
using nlohmann::json;

namespace {

// A small JSON Schema checker for the keywords json_schema() uses.
std::string check(const json& schema, const json& value, const std::string& path) {
  const std::string type = schema.at("type");
  if (type == "object") {
    if (!value.is_object()) return path + ": not an object";
    for (const auto& key : schema.at("required")) {
      if (!value.contains(key.get<std::string>())) return path + ": missing " + key.get<std::string>();
    }
    for (const auto& [key, item] : value.items()) {
      if (!schema.at("properties").contains(key)) return path + ": unexpected " + key;
      auto e = check(schema["properties"][key], item, path + "." + key);
      if (!e.empty()) return e;
    }
  } else if (type == "array") {
    if (!value.is_array()) return path + ": not an array";
    if (schema.contains("minItems") && value.size() < schema["minItems"].get<std::size_t>())
      return path + ": too short";
    if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<std::size_t>())
      return path + ": too long";
    for (std::size_t i = 0; i < value.size(); ++i) {
      auto e = check(schema["items"], value[i], path + "[" + std::to_string(i) + "]");
      if (!e.empty()) return e;
    }
  } else if (type == "string") {
    if (!value.is_string()) return path + ": not a string";
    if (schema.contains("enum") &&
        std::find(schema["enum"].begin(), schema["enum"].end(), value) == schema["enum"].end())
      return path + ": not in enum";
  } else if (type == "integer") {
    if (!value.is_number_integer()) return path + ": not an integer";
  } else if (type == "number") {
    if (!value.is_number()) return path + ": not a number";
  } else if (type == "boolean") {
    if (!value.is_boolean()) return path + ": not a boolean";
  }
  return "";
}

AttentionState sample_attention() {
  AttentionState a;
  a.stamp_ns = 1'234'567'890;
  a.tick = 123;
  for (int i = 0; i < kBehaviourCount; ++i) {
    auto& b = a.behaviours[static_cast<std::size_t>(i)];
    b.period = 3 + i;
    b.counter = i;
    b.activated = i % 2 == 0;
    b.released = i == 3;
    b.enabled = i > 1;
    b.alpha = 0.125 * i;
    b.target_human = i == 5 ? "alice" : "";
    b.target_object = "cube_" + std::to_string(i);
    b.target_hand = i == 5 ? 1 : -1;
  }
  a.state = ExecutiveState::Give;
  a.task_human = "alice";
  a.task_object = "cube_1";
  a.switch_reason = "K_new_old = 1.5 > 1.2: p_give 4, p_pick 9";
  a.alpha = 0.4;
  a.alpha_s = 0.35;
  a.tau = 1.75;
  a.progress = 0.6;
  a.fixed_rate = true;
  return a;
}

WorldTruth sample_world() {
  WorldTruth w;
  w.stamp_ns = 42;
  w.scenario = "pick_and_give";
  HumanTruth h;
  h.id = "alice";
  h.pelvis = {{1.2, -0.3, 0.9}, {0, 0, 0.7071067811865476, 0.7071067811865476}};
  h.gaze = {-1, 0, 0};
  h.hands = {{{1.0, 0.2, 1.0}, {1.0, -0.2, 1.1}}};
  h.hand_holding = {"", "cube_2"};
  h.joints = {{"head", {1.2, -0.3, 1.7}}, {"neck", {1.2, -0.3, 1.5}}};
  w.humans.push_back(h);
  ObjectTruth o;
  o.id = "cylinder_1";
  o.shape = ObjectShape::Cylinder;
  o.size = {0.03, 0.03, 0.12};
  o.holder = "alice/right";
  w.objects.push_back(o);
  w.fixtures.push_back({"table", "table", {{0.6, 0, 0.35}, {0, 0, 0, 1}}, {0.8, 1.2, 0.7}});
  w.robot_links = {Pose{}, Pose{{0, 0, 0.3}, {0, 0, 0, 1}}};
  ContactTruth c;
  c.human = "alice";
  c.segment = "right_hand";
  c.robot_link = "lwr_link_7";
  c.object = "cylinder_1";
  c.position = {0.5, 0.1, 1.0};
  c.normal = {0, 0.6, 0.8};
  c.depth = 0.004;
  c.segment_radius = 0.045;
  c.human_velocity = {-0.3, 0, 0.1};
  c.began_ns = 41;
  w.contacts.push_back(c);
  return w;
}

}  // namespace

TEST(MessageJson, EnumsAreWrittenByName) {
  EXPECT_EQ(json(BehaviourId::Pick), json("Pick"));
  EXPECT_EQ(json(ClockMode::LockStep), json("LockStep"));
  EXPECT_EQ(json(PlanStatus::GoalInCollision), json("GoalInCollision"));
  EXPECT_EQ(json("InjectEvent").get<ScenarioCommand>(), ScenarioCommand::InjectEvent);
  EXPECT_EQ(enum_name(ExecutiveState::Receive), "Receive");
  EXPECT_EQ(parse_scenario_command("SetSpeed"), ScenarioCommand::SetSpeed);
  EXPECT_EQ(parse_scenario_command("Fly"), std::nullopt);
}

TEST(MessageJson, AttentionStateRoundTripsExactly) {
  const auto a = sample_attention();
  const json j = a;
  EXPECT_EQ(j["state"], "Give");
  EXPECT_EQ(j["behaviours"].size(), 7u);
  EXPECT_EQ(j["behaviours"][3]["released"], true);
  const auto back = json::parse(j.dump()).get<AttentionState>();
  EXPECT_EQ(json(back), j);
  EXPECT_EQ(back.behaviours[5].target_human, "alice");
  EXPECT_DOUBLE_EQ(back.alpha_s, 0.35);
  EXPECT_EQ(back.state, ExecutiveState::Give);
}

TEST(MessageJson, WorldTruthRoundTripsExactly) {
  const auto w = sample_world();
  const json j = w;
  EXPECT_EQ(j["objects"][0]["shape"], "Cylinder");
  const auto back = json::parse(j.dump()).get<WorldTruth>();
  EXPECT_EQ(json(back), j);
  EXPECT_EQ(back.humans.at(0).hand_holding[1], "cube_2");
  EXPECT_EQ(back.humans.at(0).joints.at(1).name, "neck");
  EXPECT_DOUBLE_EQ(back.humans.at(0).pelvis.orientation[3], 0.7071067811865476);
  ASSERT_EQ(back.contacts.size(), 1u);
  EXPECT_EQ(back.contacts[0].segment, "right_hand");
  EXPECT_DOUBLE_EQ(back.contacts[0].segment_radius, 0.045);
  EXPECT_EQ(back.contacts[0].began_ns, 41);
}

TEST(MessageJson, PlanResultAndControlRoundTrip) {
  PlanResult r;
  r.request_id = 9;
  r.status = PlanStatus::Timeout;
  r.reason = "no path in 2 s";
  r.path = {ArmVector{1, 2, 3, 4, 5, 6, 7}};
  r.trajectory.push_back({0.5, ArmVector{0.1}, ArmVector{0.2}, ArmVector{0.3}});
  const json j = r;
  EXPECT_EQ(json(j.get<PlanResult>()), j);
  ScenarioControl c{7, 3, ScenarioCommand::SetParameter, "attention.avoid.beta=2"};
  EXPECT_EQ(json(c)["command"], "SetParameter");
  const auto c2 = json(c).get<ScenarioControl>();
  EXPECT_EQ(c2.command, ScenarioCommand::SetParameter);
  EXPECT_EQ(c2.argument, c.argument);
}

TEST(MessageJson, RandomSpatialFactsRoundTrip) {
  const auto seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int n = 0; n < 50; ++n) {
    SpatialFacts f;
    f.stamp_ns = static_cast<std::int64_t>(rng() >> 2);
    f.gripper = static_cast<GripperState>(rng() % 3);
    f.end_effector = {u(rng), u(rng), u(rng)};
    for (std::uint64_t i = 0; i < rng() % 3; ++i) {
      HumanFacts h;
      h.id = "h" + std::to_string(i);
      h.tracked = rng() % 2 != 0;
      h.last_seen_ns = static_cast<std::int64_t>(rng() >> 2);
      h.distance_human_robot = u(rng);
      h.hands[1].reach_cost = u(rng);
      h.hands[0].holding = "x";
      f.humans.push_back(h);
    }
    f.objects.push_back({"o", true, {{u(rng), u(rng), u(rng)}, {0, 0, 0, 1}}, ObjectShape::Cylinder,
                         {u(rng), u(rng), u(rng)}, {}, u(rng), u(rng), ""});
    f.targets.push_back({"basket", {}, u(rng), u(rng)});
    f.fixtures.push_back({"table", "table", {{u(rng), u(rng), u(rng)}, {0, 0, 0, 1}}, {u(rng), u(rng), u(rng)}});
    const json j = f;
    const auto back = json::parse(j.dump()).get<SpatialFacts>();
    ASSERT_EQ(json(back), j);
    ASSERT_EQ(back.end_effector, f.end_effector);  // doubles survive text exactly
  }
}

TEST(MessageJson, EveryTopicDefaultRoundTripsAndMatchesItsSchema) {
  for (int t = 0; t < kTopicCount; ++t) {
    const auto topic = static_cast<Topic>(t);
    SCOPED_TRACE(std::string(schema_name(topic)));
    const json schema = json::parse(json_schema(topic));
    EXPECT_EQ(schema["type"], "object");
    EXPECT_TRUE(schema.contains("$schema"));
    visit_message_type(topic, [&](auto type) {
      using T = typename decltype(type)::type;
      const json j = T{};
      EXPECT_EQ(json(j.get<T>()), j);
      EXPECT_EQ(check(schema, j, "$"), "");
    });
  }
}

TEST(MessageJson, FilledMessagesMatchTheirSchemas) {
  EXPECT_EQ(check(json::parse(json_schema(Topic::AttentionState)), json(sample_attention()), "$"), "");
  EXPECT_EQ(check(json::parse(json_schema(Topic::WorldTruth)), json(sample_world()), "$"), "");
  const json schema = json::parse(json_schema(Topic::AttentionState));
  EXPECT_EQ(schema["properties"]["behaviours"]["minItems"], 7);
  EXPECT_EQ(schema["properties"]["state"]["enum"][2], "Place");
}

TEST(MessageJson, MissingKeysKeepDefaults) {
  const auto e = json::parse(R"({"kind": "grasp", "level": "Warning"})").get<Event>();
  EXPECT_EQ(e.kind, "grasp");
  EXPECT_EQ(e.level, EventLevel::Warning);
  EXPECT_EQ(e.stamp_ns, 0);
}

TEST(MessageJson, BadInputIsRefusedNamingTheField) {
  try {
    (void)json::parse(R"({"command": "Fly"})").get<ScenarioControl>();
    FAIL() << "accepted an unknown command";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ScenarioControl.command"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("SetParameter"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)json::parse(R"({"stamp_ns": "soon"})").get<Event>(), json::exception);
  EXPECT_THROW((void)json::parse(R"([1, 2])").get<Event>(), std::invalid_argument);
  EXPECT_THROW((void)json::parse(R"({"position": [1, 2]})").get<JointState>(), json::exception);
}

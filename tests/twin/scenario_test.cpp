// Scenario format: the starter scenarios load, and each kind of bad input is refused
// with a message that names the file and the JSON path (or line:column) of the fault.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "heed/twin/scenario.hpp"

namespace heed::twin {
namespace {

using json = nlohmann::json;

json minimal() {
  return json::parse(R"({
    "name": "t", "duration_limit_s": 10,
    "scene": {"objects": [{"id": "box1", "shape": "box", "size": [0.05, 0.05, 0.1],
                           "pose": {"position": [0.5, 0, 0.05]}, "mass": 0.2}]},
    "robot": {"initial_posture": [0, 0.5, 0, 1.5, 0, 1.0, 0]},
    "humans": [{"id": "h", "start": {"position": [2, 0], "yaw": 3.14},
                "timeline": [{"t": 0, "action": "look_at", "target": "robot"},
                             {"t": 1, "action": "walk_to", "target": [1, 0], "speed": 1.0},
                             {"t": 2, "action": "walk_to", "target": [1, 1], "speed": 1.0}]}]
  })");
}

std::string error_of(const json& doc) {
  auto r = parse_scenario(doc.dump(2), "x.json");
  EXPECT_FALSE(r.ok()) << "accepted: " << doc.dump();
  return r.message();
}

TEST(Scenario, MinimalDocumentParses) {
  auto r = parse_scenario(minimal().dump(), "x.json");
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->name, "t");
  ASSERT_EQ(r->humans.size(), 1u);
  EXPECT_EQ(r->humans[0].timeline.size(), 3u);
  EXPECT_EQ(r->humans[0].timeline[1].kind, ActionKind::WalkTo);
  EXPECT_DOUBLE_EQ(r->humans[0].timeline[1].target_xy[0], 1.0);
}

TEST(Scenario, StarterScenariosLoadByName) {
  for (const char* name : {"pick-and-place", "pick-and-give", "receive-and-place"}) {
    auto r = load_scenario(name);
    ASSERT_TRUE(r.ok()) << name << ": " << r.message();
    EXPECT_EQ(r->name, name);
    ASSERT_TRUE(r->robot.script.has_value()) << name;
    EXPECT_GE(r->robot.script->trajectory.size(), 3u) << name;
    EXPECT_TRUE(r->expect.has_value()) << name;
  }
  const auto names = list_scenarios();
  EXPECT_NE(std::find(names.begin(), names.end(), "pick-and-give"), names.end());
}

TEST(Scenario, UnknownNameListsKnownOnes) {
  auto r = load_scenario("no-such-scenario");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("no-such-scenario"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("pick-and-place"), std::string::npos) << r.message();
}

TEST(Scenario, MissingFileNamesThePath) {
  auto r = load_scenario("/nonexistent/dir/s.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("/nonexistent/dir/s.json"), std::string::npos) << r.message();
}

TEST(Scenario, SyntaxErrorGivesLineAndColumn) {
  auto r = parse_scenario("{\n  \"name\": \"t\",\n  \"seed\": 1,,\n}", "bad.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message().rfind("bad.json:3:", 0), 0u) << r.message();
}

TEST(Scenario, OutOfRangeNamesTheFullPath) {
  auto doc = minimal();
  doc["humans"][0]["timeline"][2]["speed"] = -1;
  const auto e = error_of(doc);
  EXPECT_NE(e.find("x.json: humans[0].timeline[2].speed = -1"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, 3]"), std::string::npos) << e;
}

TEST(Scenario, WrongTypeNamesThePath) {
  auto doc = minimal();
  doc["scene"]["objects"][0]["mass"] = "heavy";
  const auto e = error_of(doc);
  EXPECT_NE(e.find("scene.objects[0].mass = \"heavy\""), std::string::npos) << e;
}

TEST(Scenario, UnknownKeyIsRefused) {
  auto doc = minimal();
  doc["humans"][0]["timeline"][1]["sped"] = 1.0;
  const auto e = error_of(doc);
  EXPECT_NE(e.find("humans[0].timeline[1].sped is not a known key"), std::string::npos) << e;
  auto top = minimal();
  top["colour"] = "red";
  EXPECT_NE(error_of(top).find("colour is not a known key"), std::string::npos);
}

TEST(Scenario, MissingKeyIsNamed) {
  auto doc = minimal();
  doc["humans"][0]["timeline"][1].erase("speed");
  const auto e = error_of(doc);
  EXPECT_NE(e.find("humans[0].timeline[1].speed is missing"), std::string::npos) << e;
  auto no_robot = minimal();
  no_robot.erase("robot");
  EXPECT_NE(error_of(no_robot).find("robot is missing"), std::string::npos);
}

TEST(Scenario, UnknownActionAndEnumValuesAreRefused) {
  auto doc = minimal();
  doc["humans"][0]["timeline"][0]["action"] = "dance";
  EXPECT_NE(error_of(doc).find("humans[0].timeline[0].action = \"dance\""), std::string::npos);
  auto shape = minimal();
  shape["scene"]["objects"][0]["shape"] = "sphere";
  EXPECT_NE(error_of(shape).find("scene.objects[0].shape"), std::string::npos);
}

TEST(Scenario, ReferenceToUnknownObjectIsRefused) {
  auto doc = minimal();
  doc["humans"][0]["timeline"].push_back({{"t", 3}, {"action", "offer"}, {"hand", "right"}, {"object", "cup"}});
  const auto e = error_of(doc);
  EXPECT_NE(e.find("humans[0].timeline[3].object = \"cup\""), std::string::npos) << e;
  auto look = minimal();
  look["humans"][0]["timeline"][0]["target"] = "cup";
  EXPECT_NE(error_of(look).find("humans[0].timeline[0].target"), std::string::npos);
}

TEST(Scenario, ArraySizeIsChecked) {
  auto doc = minimal();
  doc["robot"]["initial_posture"] = {0, 0, 0};
  const auto size_error = error_of(doc);
  EXPECT_NE(size_error.find("robot.initial_posture = [0,0,0]: expected an array of 7 numbers"),
            std::string::npos) << size_error;
  auto element = minimal();
  element["scene"]["objects"][0]["size"][1] = "wide";
  EXPECT_NE(error_of(element).find("scene.objects[0].size[1]"), std::string::npos);
}

TEST(Scenario, TimelineMustNotGoBackInTime) {
  auto doc = minimal();
  doc["humans"][0]["timeline"][2]["t"] = 0.5;
  EXPECT_NE(error_of(doc).find("humans[0].timeline[2].t = 0.5"), std::string::npos);
  auto script = minimal();
  script["robot"]["script"] = {{"trajectory", {{{"t", 1}, {"q", {0, 0, 0, 0, 0, 0, 0}}},
                                               {{"t", 1}, {"q", {0, 0, 0, 0, 0, 0, 0}}}}}};
  EXPECT_NE(error_of(script).find("robot.script.trajectory[1].t = 1"), std::string::npos);
}

TEST(Scenario, DuplicateIdsAreRefused) {
  auto doc = minimal();
  doc["scene"]["objects"].push_back(doc["scene"]["objects"][0]);
  EXPECT_NE(error_of(doc).find("scene.objects[1].id = \"box1\""), std::string::npos);
}

TEST(Scenario, ExpectBlockIsKept) {
  auto doc = minimal();
  doc["expect"] = {{"tasks", {"pick", "place"}}, {"success", true}, {"safety", {{"min_separation_m", 0.2}}}};
  auto r = parse_scenario(doc.dump(), "x.json");
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_TRUE(r->expect);
  EXPECT_EQ(r->expect->tasks, (std::vector<std::string>{"pick", "place"}));
  EXPECT_DOUBLE_EQ(r->expect->safety.at("min_separation_m"), 0.2);
  doc["expect"]["tasks"] = {"juggle"};
  EXPECT_NE(error_of(doc).find("expect.tasks[0]"), std::string::npos);
}

// The schema is generated from the loader's rules: a changed range, choice or key
// list changes these values.
TEST(ScenarioSchema, CarriesTheLoadersRules) {
  const json schema = json::parse(scenario_schema());
  EXPECT_EQ(schema.at("$schema"), "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(schema.at("additionalProperties"), false);
  EXPECT_EQ(schema.at("required"), json({"name", "duration_limit_s", "scene", "robot"}));
  EXPECT_EQ(schema.at("properties").at("name").at("pattern"), "^[A-Za-z0-9_-]+$");
  EXPECT_EQ(schema.at("properties").at("seed").at("type"), "integer");
  EXPECT_EQ(schema.at("properties").at("seed").at("default"), 1);
  EXPECT_EQ(schema.at("properties").at("seed").at("maximum").dump(), "2147483647");
  EXPECT_EQ(schema.at("properties").at("duration_limit_s").at("exclusiveMinimum"), 0);
  EXPECT_FALSE(schema.at("properties").at("duration_limit_s").contains("minimum"));
  EXPECT_EQ(schema.at("properties").at("robot").at("properties").at("gripper").at("enum"), json({"open", "closed"}));
  const json& posture = schema.at("properties").at("robot").at("properties").at("initial_posture");
  EXPECT_EQ(posture.at("minItems"), 7);
  EXPECT_EQ(posture.at("maxItems"), 7);
  EXPECT_DOUBLE_EQ(posture.at("items").at("maximum").get<double>(), M_PI);

  const json& action = schema.at("properties").at("humans").at("items").at("properties").at("timeline").at("items");
  EXPECT_EQ(action.at("properties").at("action").at("enum").size(), 11u);
  const json* walk = nullptr;
  for (const auto& branch : action.at("allOf"))
    if (branch.at("if").at("properties").at("action").at("const") == "walk_to") walk = &branch.at("then");
  ASSERT_NE(walk, nullptr);
  EXPECT_EQ(walk->at("additionalProperties"), false);
  EXPECT_EQ(walk->at("required"), json({"t", "action", "target", "speed"}));
  const json& speed = walk->at("properties").at("speed");
  EXPECT_EQ(speed.at("exclusiveMinimum"), 0);
  EXPECT_EQ(speed.at("maximum"), 3);
  EXPECT_EQ(walk->at("properties").at("within_m").at("default"), 0.65);
  EXPECT_EQ(walk->at("dependentSchemas").at("within_m").at("properties").at("when").at("const"), "robot_near");
  const json& mass = schema.at("properties").at("scene").at("properties").at("objects").at("items")
                         .at("properties").at("mass");
  EXPECT_EQ(mass.at("exclusiveMinimum"), 0);
  EXPECT_EQ(mass.at("maximum"), 20);
}

// The defaults the schema publishes are the values the loader fills in.
TEST(ScenarioSchema, DefaultsAreTheLoadersDefaults) {
  const json schema = json::parse(scenario_schema());
  auto doc = minimal();
  doc["humans"][0]["timeline"].push_back({{"t", 3}, {"action", "leave"}});
  auto r = parse_scenario(doc.dump(), "x.json");
  ASSERT_TRUE(r.ok()) << r.message();
  const auto& leave = r->humans[0].timeline.back();
  json leave_schema;
  for (const auto& branch : schema["properties"]["humans"]["items"]["properties"]["timeline"]["items"]["allOf"])
    if (branch["if"]["properties"]["action"]["const"] == "leave") leave_schema = branch["then"];
  EXPECT_EQ(json(leave.target_xy), leave_schema["properties"]["target"]["default"]);
  EXPECT_EQ(json(leave.speed), leave_schema["properties"]["speed"]["default"]);
  EXPECT_EQ(json(r->seed), schema["properties"]["seed"]["default"]);
  EXPECT_DOUBLE_EQ(leave.within_m, 0.65);
}

TEST(Scenario, EveryProblemIsReported) {
  auto doc = minimal();
  doc["seed"] = -3;
  doc["humans"][0]["timeline"][1]["speed"] = 9;
  doc["humans"][0]["timeline"][2]["colour"] = "red";
  doc["robot"].erase("initial_posture");
  const auto errors = check_scenario(doc.dump(), "x.json");
  ASSERT_EQ(errors.size(), 4u) << testing::PrintToString(errors);
  EXPECT_EQ(errors[0], "x.json: seed = -3: expected an integer in [0, 2147483647]");
  EXPECT_EQ(errors[1], "x.json: robot.initial_posture is missing: expected an array of 7 numbers in [-3.14159, 3.14159]");
  EXPECT_EQ(errors[2], "x.json: humans[0].timeline[1].speed = 9: expected a number in (0, 3]");
  EXPECT_NE(errors[3].find("humans[0].timeline[2].colour is not a known key"), std::string::npos) << errors[3];
  EXPECT_TRUE(check_scenario(minimal().dump(), "x.json").empty());
  // The rules across keys are checked once the shape is right, every one of them.
  auto refs = minimal();
  refs["humans"][0]["timeline"][0]["target"] = "cup";
  refs["humans"][0]["timeline"][2]["t"] = 0.5;
  EXPECT_EQ(check_scenario(refs.dump(), "x.json").size(), 2u);
}

}  // namespace
}  // namespace heed::twin

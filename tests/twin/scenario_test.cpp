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
  return r.error;
}

TEST(Scenario, MinimalDocumentParses) {
  auto r = parse_scenario(minimal().dump(), "x.json");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.scenario->name, "t");
  ASSERT_EQ(r.scenario->humans.size(), 1u);
  EXPECT_EQ(r.scenario->humans[0].timeline.size(), 3u);
  EXPECT_EQ(r.scenario->humans[0].timeline[1].kind, ActionKind::WalkTo);
  EXPECT_DOUBLE_EQ(r.scenario->humans[0].timeline[1].target_xy[0], 1.0);
}

TEST(Scenario, StarterScenariosLoadByName) {
  for (const char* name : {"pick-and-place", "pick-and-give", "receive-and-place"}) {
    auto r = load_scenario(name);
    ASSERT_TRUE(r.ok()) << name << ": " << r.error;
    EXPECT_EQ(r.scenario->name, name);
    ASSERT_TRUE(r.scenario->robot.script.has_value()) << name;
    EXPECT_GE(r.scenario->robot.script->trajectory.size(), 3u) << name;
    EXPECT_TRUE(r.scenario->expect.has_value()) << name;
  }
  const auto names = list_scenarios();
  EXPECT_NE(std::find(names.begin(), names.end(), "pick-and-give"), names.end());
}

TEST(Scenario, UnknownNameListsKnownOnes) {
  auto r = load_scenario("no-such-scenario");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find("no-such-scenario"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("pick-and-place"), std::string::npos) << r.error;
}

TEST(Scenario, MissingFileNamesThePath) {
  auto r = load_scenario("/nonexistent/dir/s.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find("/nonexistent/dir/s.json"), std::string::npos) << r.error;
}

TEST(Scenario, SyntaxErrorGivesLineAndColumn) {
  auto r = parse_scenario("{\n  \"name\": \"t\",\n  \"seed\": 1,,\n}", "bad.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.rfind("bad.json:3:", 0), 0u) << r.error;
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
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_TRUE(r.scenario->expect);
  EXPECT_EQ(r.scenario->expect->tasks, (std::vector<std::string>{"pick", "place"}));
  EXPECT_DOUBLE_EQ(r.scenario->expect->safety.at("min_separation_m"), 0.2);
  doc["expect"]["tasks"] = {"juggle"};
  EXPECT_NE(error_of(doc).find("expect.tasks[0]"), std::string::npos);
}

}  // namespace
}  // namespace heed::twin

// A scenario: the scene, the robot's start, the humans and their timeline.
//
// Scenarios are JSON files (format in scenarios/README.md). `load_scenario` finds one
// by name in scenarios/ ("pick-and-place" -> <data root>/scenarios/pick-and-place.json)
// or takes a path, parses it and validates every key. A problem is returned as a
// value whose message names the file, the JSON path of the key and what was allowed
// (every problem found, one a line):
//
//   scenarios/x.json: humans[0].timeline[2].speed = -1: expected a number in (0, 3]
//   scenarios/x.json:12:5: syntax error: ...
//
// Unknown keys are refused, so a misspelt key never passes silently. The twin plays
// a Scenario (TwinNode); the `expect` block is kept for the evaluation of a later
// issue and not interpreted here.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/core/status.hpp"

namespace heed::twin {

using Vec2 = std::array<double, 2>;
using Vec3 = msg::Vec3;

// A pose in a scenario file: a position and a yaw about z (objects stand upright).
struct ScenePose {
  Vec3 position{0, 0, 0};
  double yaw = 0.0;
};

struct TableSpec {
  ScenePose top;             // centre of the table's top face
  Vec3 size{0.8, 1.2, 0.72}; // x, y extent and height (the table reaches down to the floor)
};

struct ObjectSpec {
  std::string id;
  msg::ObjectShape shape = msg::ObjectShape::Box;
  Vec3 size{0.05, 0.05, 0.1};  // box: full extents; cylinder: radius, radius, height
  ScenePose pose;              // centre of the object
  double mass = 0.2;           // kg
};

struct BasketSpec {
  std::string id = "basket";
  ScenePose pose;              // centre of the basket's bottom face
  Vec3 size{0.3, 0.3, 0.12};   // outer extents
  double wall = 0.01;          // wall thickness, m
};

struct PlaceTarget {
  std::string id;
  Vec3 position{0, 0, 0};
};

struct SceneSpec {
  double floor_z = 0.0;  // height of the floor the humans stand on
  std::optional<TableSpec> table;
  std::vector<ObjectSpec> objects;
  std::optional<BasketSpec> basket;
  std::vector<PlaceTarget> place_targets;
};

struct ScriptPoint {
  double t = 0.0;         // s from the scenario start
  msg::ArmVector q{};     // rad
};

struct GripperScriptPoint {
  double t = 0.0;
  msg::GripperAction action = msg::GripperAction::Open;
};

// A scripted arm motion, played by the twin while no controller commands the arm.
// Between points the joint set points are interpolated linearly (the motors smooth).
struct ArmScript {
  std::vector<ScriptPoint> trajectory;       // t strictly increasing
  std::vector<GripperScriptPoint> gripper;   // t non-decreasing
};

struct RobotSpec {
  msg::ArmVector initial_posture{};
  bool gripper_open = true;
  std::optional<ArmScript> script;
};

// What a human looks at, or where a hand reaches: the robot (its end effector), an
// object (by id), or a fixed point.
struct LookTarget {
  enum class Kind : std::uint8_t { Robot, Object, Point } kind = Kind::Robot;
  std::string object;      // Kind::Object
  Vec3 point{0, 0, 0};     // Kind::Point
};

enum class Hand : std::uint8_t { Left = 0, Right = 1 };

enum class ActionKind : std::uint8_t {
  WalkTo, Turn, LookAt, LookAway, Reach, Offer, Take, Hold, Release, Lower, Leave
};
std::string_view to_string(ActionKind kind);

// What a timed action waits for besides its time (`when`): the timeline is a queue,
// so the actions after a waiting one wait too.
enum class ActionCondition : std::uint8_t {
  Always,        // only the time
  RobotHolding,  // the robot's gripper holds an object
  RobotEmpty,    // the robot's gripper holds nothing
  Holding,       // a hand of this human holds an object
  Empty,         // this human's hands hold nothing
  RobotNear,     // the object the gripper holds is within `within_m` (horizontal) of this human's pelvis
};

// One timed action of a human. Which fields matter depends on `kind` (README).
struct HumanAction {
  double t = 0.0;              // start time, s from the scenario start
  ActionKind kind = ActionKind::WalkTo;
  Vec2 target_xy{0, 0};        // walk_to
  double speed = 1.0;          // walk_to, leave: m/s
  double yaw = 0.0;            // turn; look_away when has_yaw
  bool has_yaw = false;        // look_away: explicit direction
  LookTarget target;           // look_at, reach
  Hand hand = Hand::Right;     // reach, offer, take, hold, release, lower
  std::string object;          // offer, hold
  double let_go_after_s = 0.5; // offer: the hand lets go this long after the gripper closed on the object
  ActionCondition when = ActionCondition::Always;  // the action starts once this holds (and t has come)
  double after_s = 0.0;        // ... and has held this long
  double within_m = 0.65;      // when = robot_near: the horizontal distance held object - pelvis
  bool presented = false;      // take, offer: wait until the robot presents (README), then hand over
};

struct HumanSpec {
  std::string id;
  Vec2 start_xy{0, 0};
  double start_yaw = 0.0;
  std::optional<LookTarget> gaze;  // initial gaze; none = straight ahead
  std::vector<HumanAction> timeline;  // t non-decreasing
};

// The expected outcome (used by the evaluation of a later issue; kept as parsed).
struct Expectation {
  std::vector<std::string> tasks;  // e.g. {"pick", "place"}
  bool any_order = false;          // "order": "any": a multiset of tasks, not the first ones in order
  std::optional<bool> success;
  std::map<std::string, double> safety;  // e.g. min_separation_m, max_contacts
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;  // where it was loaded from ("" when parsed from text)
  std::int64_t seed = 1;
  double duration_limit_s = 60.0;
  SceneSpec scene;
  RobotSpec robot;
  std::vector<HumanSpec> humans;
  std::optional<Expectation> expect;

  const ObjectSpec* find_object(std::string_view id) const;
};

// The scenario, or every problem found in it: what load/parse return.
using ScenarioResult = Result<Scenario>;

// Parses and validates JSON text; `origin` names it in messages.
ScenarioResult parse_scenario(std::string_view text, std::string_view origin);
// `name_or_path`: a name looked up as <scenarios_dir>/<name>.json, or a file path
// (anything with a '/' or ending in .json). `scenarios_dir` defaults to
// config::data_root()/scenarios.
ScenarioResult load_scenario(std::string_view name_or_path,
                             const std::filesystem::path& scenarios_dir = {});
// Every problem of a scenario (each naming `origin` and the JSON path); empty when valid.
std::vector<std::string> check_scenario(std::string_view text, std::string_view origin);
std::vector<std::string> check_scenario_file(const std::filesystem::path& file);
// The scenario format's JSON Schema (draft 2020-12), generated from the same rules
// the loader validates with; the rules across keys are named in its descriptions.
std::string scenario_schema();
// The names of the scenarios in `scenarios_dir` (default as above), sorted.
std::vector<std::string> list_scenarios(const std::filesystem::path& scenarios_dir = {});

}  // namespace heed::twin

// Scenario parsing and validation (format: scenarios/README.md).
//
// Every key's rule (type, range, choices, identifier pattern, array sizes, required or
// optional, default, the keys allowed in an object) is declared once, in rules()
// below. Two readers use that declaration: the validator (Checker), which walks the
// document with the JSON path of every value and collects every problem, so that
// each message names the key exactly (`humans[0].timeline[2].speed`); and
// scenario_schema(), which writes the same rules as a JSON Schema (draft 2020-12).
// Rules across keys (unique ids, times in order, references to scene.objects, equal
// cylinder radii) are not JSON Schema: they are checked by read_document() once the
// document has the declared shape, and named in the schema's descriptions.
#include "heed/twin/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"

namespace heed::twin {
namespace {

using json = nlohmann::json;

constexpr double kMaxWalkSpeed = 3.0;  // SPEC §6: human pelvis v_max
constexpr double kWorldExtent = 50.0;  // |coordinate| allowed, m
constexpr double kMaxYaw = 2 * M_PI;   // |yaw| allowed, rad
constexpr double kMaxTime = 1e6;       // s
constexpr const char* kIdentifierPattern = "^[A-Za-z0-9_-]+$";
constexpr const char* kTargetText = "\"robot\", an object id or a point [x, y, z]";

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string show(const json& value) {
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

// ---- The declaration --------------------------------------------------------------

enum class Type { Object, Array, Number, Integer, Boolean, String, Identifier, Choice, Vector, Target, Tagged };

struct Rule;

// A key of an object.
struct Field {
  std::string key;
  const Rule* rule = nullptr;
  bool required = false;
  json fallback;                 // the value when the key is absent (null: none)
  std::string only_with_key;     // allowed only when this key of the same object ...
  std::string only_with_value;   // ... has this (string) value
};

struct Rule {
  Type type = Type::Object;
  std::string doc;                    // the schema's description
  double min = 0, max = 0;            // Number, Integer, Vector (each item)
  bool min_open = false, max_open = false;
  std::vector<std::string> choices;   // Choice; Tagged: the tag's values, one per branch
  std::vector<Field> fields;          // Object, in the order messages list them
  const Rule* items = nullptr;        // Array
  std::size_t min_items = 0;          // Array
  std::size_t size = 0;               // Vector: exactly this many numbers
  std::string tag;                    // Tagged: the key that selects the branch
  std::vector<const Rule*> branches;  // Tagged: an Object per choice

  const Field& field(std::string_view key) const {
    for (const auto& f : fields)
      if (f.key == key) return f;
    throw std::logic_error("scenario rules: no key " + std::string(key));
  }
};

// The rules of the scenario format, built once. `R` keeps them at stable addresses.
struct Rules {
  std::deque<Rule> arena;
  const Rule* root = nullptr;
  const Rule* pose = nullptr;
  const Rule* table = nullptr;
  const Rule* object = nullptr;
  const Rule* basket = nullptr;
  const Rule* place_target = nullptr;
  const Rule* scene = nullptr;
  const Rule* robot = nullptr;
  const Rule* script = nullptr;
  const Rule* script_point = nullptr;
  const Rule* gripper_point = nullptr;
  const Rule* human = nullptr;
  const Rule* start = nullptr;
  const Rule* expect = nullptr;
  const Rule* safety = nullptr;
  std::map<std::string, const Rule*, std::less<>> actions;  // action name -> its object

  const Rule* add(Rule r) {
    arena.push_back(std::move(r));
    return &arena.back();
  }
  const Rule* number(double min, double max, std::string doc, bool min_open = false) {
    Rule r;
    r.type = Type::Number;
    r.min = min;
    r.max = max;
    r.min_open = min_open;
    r.doc = std::move(doc);
    return add(std::move(r));
  }
  const Rule* integer(double min, double max, std::string doc) {
    Rule r;
    r.type = Type::Integer;
    r.min = min;
    r.max = max;
    r.doc = std::move(doc);
    return add(std::move(r));
  }
  const Rule* simple(Type type, std::string doc) {
    Rule r;
    r.type = type;
    r.doc = std::move(doc);
    return add(std::move(r));
  }
  const Rule* choice(std::vector<std::string> choices, std::string doc) {
    Rule r;
    r.type = Type::Choice;
    r.choices = std::move(choices);
    r.doc = std::move(doc);
    return add(std::move(r));
  }
  const Rule* vector(std::size_t n, double min, double max, std::string doc) {
    Rule r;
    r.type = Type::Vector;
    r.size = n;
    r.min = min;
    r.max = max;
    r.doc = std::move(doc);
    return add(std::move(r));
  }
  const Rule* array(const Rule* items, std::size_t min_items, std::string doc) {
    Rule r;
    r.type = Type::Array;
    r.items = items;
    r.min_items = min_items;
    r.doc = std::move(doc);
    return add(std::move(r));
  }
  const Rule* make_object(std::vector<Field> fields, std::string doc) {
    Rule r;
    r.type = Type::Object;
    r.fields = std::move(fields);
    r.doc = std::move(doc);
    return add(std::move(r));
  }
  static Field req(std::string key, const Rule* rule) { return Field{std::move(key), rule, true, {}, {}, {}}; }
  static Field opt(std::string key, const Rule* rule, json fallback = nullptr) {
    return Field{std::move(key), rule, false, std::move(fallback), {}, {}};
  }

  Rules() {
    const auto* yaw = number(-kMaxYaw, kMaxYaw, "yaw about z, rad");
    const auto* point3 = vector(3, -kWorldExtent, kWorldExtent, "[x, y, z] in m");
    const auto* point2 = vector(2, -kWorldExtent, kWorldExtent, "[x, y] in m");
    const auto* size3 = vector(3, 0.001, 10.0, "extents in m");
    const auto* posture = vector(7, -M_PI, M_PI, "7 joint angles in rad (within the URDF's limits: checked by the twin)");
    const auto* time = number(0, kMaxTime, "s from the scenario start");
    const auto* id = simple(Type::Identifier, "an identifier: letters, digits, '-', '_'");
    const auto* hand = choice({"left", "right"}, "which hand");
    const auto* target = simple(Type::Target,
        "\"robot\" (the end effector), the id of an object of scene.objects, or a point [x, y, z] in m");
    const auto* object_ref = simple(Type::Identifier, "the id of an object of scene.objects");
    const auto* speed = number(0, kMaxWalkSpeed, "walking speed, m/s", true);

    pose = make_object({req("position", point3), opt("yaw", yaw, 0.0)}, "a pose: position and yaw about z");
    table = make_object({req("top", pose), req("size", size3)},
                   "a solid box whose top face is centred at top.position; size = [x, y, height]");
    object = make_object({req("id", id), req("shape", choice({"box", "cylinder"}, "the object's shape")),
                     req("size", size3), req("pose", pose), req("mass", number(0, 20, "kg", true))},
                    "a movable object; size = full extents (box) or [radius, radius, height] (cylinder: the two "
                    "radii equal); pose.position is its centre");
    basket = make_object({opt("id", id, "basket"), req("pose", pose), req("size", size3),
                     opt("wall", number(0.001, 0.1, "wall thickness, m"), 0.01)},
                    "an open box of five static plates; pose.position is the centre of its bottom face");
    place_target = make_object({req("id", id), req("position", point3)}, "where PLACE may put things");
    scene = make_object({opt("floor_z", number(-5, 5, "height of the floor the humans stand on, m"), 0.0),
                    opt("table", table),
                    opt("objects", array(object, 0, "the objects; ids unique and not \"robot\"")),
                    opt("basket", basket),
                    opt("place_targets", array(place_target, 0, "place targets; ids unique"))},
                   "the scene on and around the table");

    script_point = make_object({req("t", time), req("q", posture)}, "a joint posture at time t");
    gripper_point = make_object({req("t", time), req("action", choice({"open", "close"}, "gripper command"))},
                           "a gripper command at time t");
    script = make_object({opt("trajectory", array(script_point, 1, "joint postures; t strictly increasing")),
                     opt("gripper", array(gripper_point, 0, "gripper commands; t non-decreasing"))},
                    "a scripted arm motion, played while no controller commands the arm");
    robot = make_object({req("initial_posture", posture),
                    opt("gripper", choice({"open", "closed"}, "the gripper at the start"), "open"),
                    opt("script", script)},
                   "the robot's start");

    // Keys every action may carry; `within_m` only with `"when": "robot_near"`.
    const auto* when = choice({"always", "robot_holding", "robot_empty", "holding", "empty", "robot_near"},
                              "what the action waits for besides its time");
    const auto* after = number(0, 600, "how long `when` has held before the action starts, s");
    Field within = opt("within_m", number(0, 3, "robot_near: horizontal distance held object - pelvis, m", true), 0.65);
    within.only_with_key = "when";
    within.only_with_value = "robot_near";
    const auto* presented = simple(Type::Boolean, "wait until the robot presents, then hand over");
    const auto action = [&](const std::string& name, std::vector<Field> own, std::string doc) {
      std::vector<Field> fields{req("t", time), req("action", choice({name}, "the action"))};
      for (auto& f : own) fields.push_back(std::move(f));
      fields.push_back(opt("when", when, "always"));
      fields.push_back(opt("after_s", after, 0.0));
      fields.push_back(within);
      actions[name] = make_object(std::move(fields), std::move(doc));
    };
    action("walk_to", {req("target", point2), req("speed", speed)}, "walk straight to target [x, y]");
    action("turn", {req("yaw", yaw)}, "turn on the spot");
    action("look_at", {req("target", target)}, "gaze follows the target");
    action("look_away", {opt("yaw", yaw)}, "gaze to that direction, else away from the robot");
    action("reach", {req("hand", hand), req("target", target)}, "the hand moves toward the target");
    action("offer",
           {req("hand", hand), req("object", object_ref),
            opt("let_go_after_s", number(0, 600, "the hand lets go this long after the gripper closed, s"), 0.5),
            opt("presented", presented, false)},
           "the hand holds the object out toward the robot");
    action("take", {req("hand", hand), opt("presented", presented, false)},
           "the hand goes under the object the robot holds");
    action("hold", {req("hand", hand), req("object", object_ref)}, "the object is put into the hand");
    action("release", {req("hand", hand)}, "the hand lets go");
    action("lower", {req("hand", hand)}, "the hand returns to its side");
    action("leave", {opt("target", point2, json::array({6.0, 0.0})), opt("speed", speed, 1.0)},
           "walk away; on arrival the human is gone");
    Rule tagged;
    tagged.type = Type::Tagged;
    tagged.tag = "action";
    tagged.doc = "a timed action {\"t\": s, \"action\": NAME, ...}";
    for (const auto& [name, rule] : actions) {
      tagged.choices.push_back(name);
      tagged.branches.push_back(rule);
    }
    const auto* timed_action = add(std::move(tagged));

    start = make_object({req("position", point2), opt("yaw", yaw, 0.0)}, "where the human stands at the start");
    human = make_object({req("id", id), req("start", start), opt("gaze", target),
                    opt("timeline", array(timed_action, 0, "the actions; t non-decreasing"))},
                   "a human; without gaze the human looks straight ahead");

    const auto* limit = number(0, 1e6, "a bound the evaluation checks");
    safety = make_object({opt("min_separation_m", limit), opt("max_contacts", limit),
                     opt("max_ee_speed_near_human_mps", limit), opt("max_protective_stops", limit),
                     opt("max_task_switches", limit)},
                    "safety bounds of the run");
    expect = make_object({opt("tasks", array(choice({"pick", "place", "give", "receive"}, "a task"), 0, "tasks completed")),
                     opt("order", choice({"sequence", "any"}, "sequence: `tasks` are the first tasks completed, in "
                                         "that order; any: each task completed at least as often as listed, in any order"),
                         "sequence"),
                     opt("success", simple(Type::Boolean, "the run succeeds")), opt("safety", safety)},
                    "the expected outcome, judged by the evaluation (heed run --json)");

    root = make_object({req("name", id), opt("description", simple(Type::String, "free text")),
                   opt("seed", integer(0, 2147483647, "random seed; --seed overrides it"), 1),
                   req("duration_limit_s", number(0, 1e5, "the scenario ends then, s", true)),
                   req("scene", scene), req("robot", robot),
                   opt("humans", array(human, 0, "the humans; ids unique")), opt("expect", expect)},
                  "a heed scenario (scenarios/README.md); object ids are unique and not \"robot\", place-target "
                  "and human ids are unique, a trajectory's t strictly increasing, gripper and timeline t "
                  "non-decreasing, gaze/target/object ids name objects of scene.objects: checked by the loader "
                  "beyond this schema");
  }
};

const Rules& rules() {
  static const Rules r;
  return r;
}

// ---- The validator ----------------------------------------------------------------

std::string range_text(const Rule& r) {
  const auto bound = [&](double v) {
    return r.type == Type::Integer ? std::to_string(static_cast<std::int64_t>(v)) : fmt(v);
  };
  return std::string(r.min_open ? "(" : "[") + bound(r.min) + ", " + bound(r.max) + (r.max_open ? ")" : "]");
}

// What a value of `r` must be, as the messages say it.
std::string expected_text(const Rule& r) {
  switch (r.type) {
    case Type::Object: return "an object";
    case Type::Array:
      return r.min_items > 0 ? "an array of at least " + std::to_string(r.min_items) + " items" : "an array";
    case Type::Number: return "a number in " + range_text(r);
    case Type::Integer: return "an integer in " + range_text(r);
    case Type::Boolean: return "true or false";
    case Type::String: return "a string";
    case Type::Identifier: return "an identifier (letters, digits, '-', '_')";
    case Type::Choice: {
      std::string list;
      for (const auto& c : r.choices) list += (list.empty() ? "" : " | ") + c;
      return "one of " + list;
    }
    case Type::Vector: return "an array of " + std::to_string(r.size) + " numbers in " + range_text(r);
    case Type::Target: return kTargetText;
    case Type::Tagged: return "an object {\"t\": s, \"action\": ...}";
  }
  return "?";
}

bool in_range(double v, const Rule& r) {
  return std::isfinite(v) && !(v < r.min) && !(v > r.max) && !(r.min_open && v == r.min) &&
         !(r.max_open && v == r.max);
}

bool is_identifier(const json& v) {
  if (!v.is_string()) return false;
  const auto& s = v.get_ref<const std::string&>();
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
  });
}

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string item(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// Collects problems, each naming the origin and the JSON path.
struct Problems {
  const std::string& origin;
  std::vector<std::string> list;

  void bad(const json& v, const std::string& path, std::string_view expected) {
    list.push_back(config::describe_error(origin, path, show(v), "expected " + std::string(expected)));
  }
  void missing(const std::string& path, std::string_view expected) {
    list.push_back(origin + ": " + path + " is missing: expected " + std::string(expected));
  }
  void unknown(const std::string& path, const Rule& r) {
    std::string allowed;
    for (const auto& f : r.fields) allowed += (allowed.empty() ? "" : ", ") + f.key;
    list.push_back(origin + ": " + path + " is not a known key (allowed here: " + allowed + ")");
  }
};

// Checks `v` against `r` and every value inside it, recording every problem. Inside a
// value of the wrong type nothing more is checked (there is nothing to check).
void check(const json& v, const Rule& r, const std::string& path, Problems& p) {
  switch (r.type) {
    case Type::Object: {
      if (!v.is_object()) return p.bad(v, path, expected_text(r));
      for (const auto& item : v.items()) {
        const std::string& key = item.key();  // a plain name: clang 14 cannot capture a structured binding
        if (std::none_of(r.fields.begin(), r.fields.end(), [&](const Field& f) { return f.key == key; }))
          p.unknown(child(path, key), r);
      }
      for (const auto& f : r.fields) {
        const auto it = v.find(f.key);
        if (it == v.end()) {
          if (f.required) p.missing(child(path, f.key), expected_text(*f.rule));
          continue;
        }
        if (!f.only_with_key.empty()) {
          const auto other = v.find(f.only_with_key);
          if (other == v.end() || *other != f.only_with_value) {
            p.bad(*it, child(path, f.key), "only with \"" + f.only_with_key + "\": \"" + f.only_with_value + "\"");
            continue;
          }
        }
        check(*it, *f.rule, child(path, f.key), p);
      }
      return;
    }
    case Type::Tagged: {
      if (!v.is_object()) return p.bad(v, path, expected_text(r));
      const auto tag = v.find(r.tag);
      if (tag == v.end()) return p.missing(child(path, r.tag), "the action's name");
      for (std::size_t i = 0; i < r.choices.size(); ++i)
        if (*tag == r.choices[i]) return check(v, *r.branches[i], path, p);
      Rule names;
      names.type = Type::Choice;
      names.choices = r.choices;
      return p.bad(*tag, child(path, r.tag), expected_text(names));
    }
    case Type::Array:
      if (!v.is_array() || v.size() < r.min_items) return p.bad(v, path, expected_text(r));
      for (std::size_t i = 0; i < v.size(); ++i) check(v[i], *r.items, item(path, i), p);
      return;
    case Type::Vector:
      if (!v.is_array() || v.size() != r.size) return p.bad(v, path, expected_text(r));
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!v[i].is_number() || !in_range(v[i].get<double>(), r)) p.bad(v[i], item(path, i), "a number in " + range_text(r));
      return;
    case Type::Number:
      if (!v.is_number() || !in_range(v.get<double>(), r)) p.bad(v, path, expected_text(r));
      return;
    case Type::Integer:
      if (!v.is_number_integer() || !in_range(static_cast<double>(v.get<std::int64_t>()), r))
        p.bad(v, path, expected_text(r));
      return;
    case Type::Boolean:
      if (!v.is_boolean()) p.bad(v, path, expected_text(r));
      return;
    case Type::String:
      if (!v.is_string()) p.bad(v, path, expected_text(r));
      return;
    case Type::Identifier:
      if (!is_identifier(v)) p.bad(v, path, expected_text(r));
      return;
    case Type::Choice:
      if (!v.is_string() || std::find(r.choices.begin(), r.choices.end(), v.get<std::string>()) == r.choices.end())
        p.bad(v, path, expected_text(r));
      return;
    case Type::Target:
      if (v.is_array()) {
        Rule point = r;
        point.type = Type::Vector;
        point.size = 3;
        point.min = -kWorldExtent;
        point.max = kWorldExtent;
        return check(v, point, path, p);
      }
      if (!v.is_string() || (v != "robot" && !is_identifier(v))) p.bad(v, path, kTargetText);
      return;
  }
}

// ---- The schema generator ---------------------------------------------------------

json number_schema(const Rule& r, const char* type) {
  json s{{"type", type}};
  const auto bound = [&](double v) {
    return r.type == Type::Integer ? json(static_cast<std::int64_t>(v)) : json(v);
  };
  s[r.min_open ? "exclusiveMinimum" : "minimum"] = bound(r.min);
  s[r.max_open ? "exclusiveMaximum" : "maximum"] = bound(r.max);
  return s;
}

json schema_of(const Rule& r) {
  json s;
  switch (r.type) {
    case Type::Object: {
      s = {{"type", "object"}, {"additionalProperties", false}};
      json properties = json::object();
      json required = json::array();
      json dependent = json::object();
      for (const auto& f : r.fields) {
        json property = schema_of(*f.rule);
        if (!f.fallback.is_null()) property["default"] = f.fallback;
        properties[f.key] = std::move(property);
        if (f.required) required.push_back(f.key);
        if (!f.only_with_key.empty())
          dependent[f.key] = {{"required", {f.only_with_key}},
                              {"properties", {{f.only_with_key, {{"const", f.only_with_value}}}}}};
      }
      s["properties"] = std::move(properties);
      if (!required.empty()) s["required"] = std::move(required);
      if (!dependent.empty()) s["dependentSchemas"] = std::move(dependent);
      break;
    }
    case Type::Tagged: {
      s = {{"type", "object"}, {"required", {r.tag}}, {"properties", {{r.tag, {{"enum", r.choices}}}}}};
      json branches = json::array();
      for (std::size_t i = 0; i < r.choices.size(); ++i)
        branches.push_back({{"if", {{"required", {r.tag}}, {"properties", {{r.tag, {{"const", r.choices[i]}}}}}}},
                            {"then", schema_of(*r.branches[i])}});
      s["allOf"] = std::move(branches);
      break;
    }
    case Type::Array:
      s = {{"type", "array"}, {"items", schema_of(*r.items)}};
      if (r.min_items > 0) s["minItems"] = r.min_items;
      break;
    case Type::Vector:
      s = {{"type", "array"}, {"items", number_schema(r, "number")}, {"minItems", r.size}, {"maxItems", r.size}};
      break;
    case Type::Number: s = number_schema(r, "number"); break;
    case Type::Integer: s = number_schema(r, "integer"); break;
    case Type::Boolean: s = {{"type", "boolean"}}; break;
    case Type::String: s = {{"type", "string"}}; break;
    case Type::Identifier: s = {{"type", "string"}, {"pattern", kIdentifierPattern}}; break;
    case Type::Choice: s = {{"type", "string"}, {"enum", r.choices}}; break;
    case Type::Target: {
      Rule point;
      point.type = Type::Vector;
      point.size = 3;
      point.min = -kWorldExtent;
      point.max = kWorldExtent;
      s = {{"anyOf", {json{{"const", "robot"}}, json{{"type", "string"}, {"pattern", kIdentifierPattern}},
                      schema_of(point)}}};
      break;
    }
  }
  if (!r.doc.empty()) s["description"] = r.doc;
  return s;
}

// ---- Reading a document that has the declared shape -------------------------------

// An object value with its rule: absent keys read as the declared default.
class Obj {
 public:
  Obj(const json& v, const Rule& r, std::string path) : v_(v), r_(r), path_(std::move(path)) {}
  bool has(std::string_view key) const { return v_.contains(key); }
  const json& get(std::string_view key) const {
    const auto it = v_.find(key);
    if (it != v_.end()) return *it;
    const auto& f = r_.field(key);
    if (f.fallback.is_null()) throw std::logic_error("scenario rules: " + std::string(key) + " has no default");
    return f.fallback;
  }
  double number(std::string_view key) const { return get(key).get<double>(); }
  std::string string(std::string_view key) const { return get(key).get<std::string>(); }
  template <std::size_t N> std::array<double, N> vector(std::string_view key) const {
    return get(key).get<std::array<double, N>>();
  }
  Obj sub(std::string_view key) const { return Obj(get(key), *r_.field(key).rule, path(key)); }
  std::string path(std::string_view key) const { return child(path_, key); }

 private:
  const json& v_;
  const Rule& r_;
  std::string path_;
};

ScenePose read_pose(const Obj& o) { return {o.vector<3>("position"), o.number("yaw")}; }

LookTarget read_target(const json& v, const std::string& path, const std::set<std::string>& object_ids,
                       Problems& p) {
  LookTarget target;
  if (v.is_array()) {
    target.kind = LookTarget::Kind::Point;
    target.point = v.get<Vec3>();
    return target;
  }
  const auto s = v.get<std::string>();
  if (s == "robot") return target;
  if (!object_ids.contains(s)) {
    std::string ids;
    for (const auto& id : object_ids) ids += " | " + id;
    p.bad(v, path, std::string(kTargetText) + " (objects:" + (ids.empty() ? std::string(" none") : ids) + ")");
  }
  target.kind = LookTarget::Kind::Object;
  target.object = s;
  return target;
}

Hand read_hand(const Obj& o) { return o.string("hand") == "left" ? Hand::Left : Hand::Right; }

std::string read_object_ref(const Obj& o, const std::set<std::string>& object_ids, Problems& p) {
  const auto id = o.string("object");
  if (!object_ids.contains(id)) p.bad(o.get("object"), o.path("object"), "the id of an object of scene.objects");
  return id;
}

HumanAction read_action(const Obj& n, const std::set<std::string>& object_ids, Problems& p) {
  HumanAction a;
  const auto kind = n.string("action");
  a.t = n.number("t");
  if (kind == "walk_to") {
    a.kind = ActionKind::WalkTo;
    a.target_xy = n.vector<2>("target");
    a.speed = n.number("speed");
  } else if (kind == "turn") {
    a.kind = ActionKind::Turn;
    a.yaw = n.number("yaw");
  } else if (kind == "look_at") {
    a.kind = ActionKind::LookAt;
    a.target = read_target(n.get("target"), n.path("target"), object_ids, p);
  } else if (kind == "look_away") {
    a.kind = ActionKind::LookAway;
    if (n.has("yaw")) {
      a.yaw = n.number("yaw");
      a.has_yaw = true;
    }
  } else if (kind == "reach") {
    a.kind = ActionKind::Reach;
    a.hand = read_hand(n);
    a.target = read_target(n.get("target"), n.path("target"), object_ids, p);
  } else if (kind == "offer") {
    a.kind = ActionKind::Offer;
    a.hand = read_hand(n);
    a.object = read_object_ref(n, object_ids, p);
    a.let_go_after_s = n.number("let_go_after_s");
    a.presented = n.get("presented").get<bool>();
  } else if (kind == "take") {
    a.kind = ActionKind::Take;
    a.hand = read_hand(n);
    a.presented = n.get("presented").get<bool>();
  } else if (kind == "hold") {
    a.kind = ActionKind::Hold;
    a.hand = read_hand(n);
    a.object = read_object_ref(n, object_ids, p);
  } else if (kind == "release" || kind == "lower") {
    a.kind = kind == "release" ? ActionKind::Release : ActionKind::Lower;
    a.hand = read_hand(n);
  } else {  // leave
    a.kind = ActionKind::Leave;
    a.target_xy = n.vector<2>("target");
    a.speed = n.number("speed");
  }
  const auto c = n.string("when");
  a.when = c == "robot_near"      ? ActionCondition::RobotNear
           : c == "robot_holding" ? ActionCondition::RobotHolding
           : c == "robot_empty"   ? ActionCondition::RobotEmpty
           : c == "holding"       ? ActionCondition::Holding
           : c == "empty"         ? ActionCondition::Empty
                                  : ActionCondition::Always;
  a.after_s = n.number("after_s");
  a.within_m = n.number("within_m");
  return a;
}

// Reads a document that passed check(), checking the rules across keys.
Scenario read_document(const json& doc, Problems& p) {
  const auto& R = rules();
  const Obj root(doc, *R.root, "");
  Scenario s;
  s.name = root.string("name");
  if (root.has("description")) s.description = root.string("description");
  s.seed = root.get("seed").get<std::int64_t>();
  s.duration_limit_s = root.number("duration_limit_s");

  const Obj scene = root.sub("scene");
  s.scene.floor_z = scene.number("floor_z");
  if (scene.has("table")) {
    const Obj t = scene.sub("table");
    s.scene.table = TableSpec{read_pose(t.sub("top")), t.vector<3>("size")};
  }
  std::set<std::string> ids;
  if (scene.has("objects")) {
    const auto& list = scene.get("objects");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Obj o(list[i], *R.object, item(scene.path("objects"), i));
      ObjectSpec obj;
      obj.id = o.string("id");
      if (obj.id == "robot") p.bad(o.get("id"), o.path("id"), "an identifier other than \"robot\"");
      else if (!ids.insert(obj.id).second) p.bad(o.get("id"), o.path("id"), "an id not used by another object");
      obj.shape = o.string("shape") == "box" ? msg::ObjectShape::Box : msg::ObjectShape::Cylinder;
      obj.size = o.vector<3>("size");
      if (obj.shape == msg::ObjectShape::Cylinder && obj.size[0] != obj.size[1])
        p.bad(o.get("size"), o.path("size"), "[radius, radius, height] with equal radii");
      obj.pose = read_pose(o.sub("pose"));
      obj.mass = o.number("mass");
      s.scene.objects.push_back(obj);
    }
  }
  if (scene.has("basket")) {
    const Obj b = scene.sub("basket");
    s.scene.basket = BasketSpec{b.string("id"), read_pose(b.sub("pose")), b.vector<3>("size"), b.number("wall")};
  }
  if (scene.has("place_targets")) {
    std::set<std::string> target_ids;
    const auto& list = scene.get("place_targets");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Obj t(list[i], *R.place_target, item(scene.path("place_targets"), i));
      PlaceTarget target{t.string("id"), t.vector<3>("position")};
      if (!target_ids.insert(target.id).second)
        p.bad(t.get("id"), t.path("id"), "an id not used by another place target");
      s.scene.place_targets.push_back(target);
    }
  }

  const Obj robot = root.sub("robot");
  s.robot.initial_posture = robot.vector<7>("initial_posture");
  s.robot.gripper_open = robot.string("gripper") == "open";
  if (robot.has("script")) {
    const Obj script = robot.sub("script");
    ArmScript arm;
    if (script.has("trajectory")) {
      const auto& list = script.get("trajectory");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const Obj pt(list[i], *R.script_point, item(script.path("trajectory"), i));
        const ScriptPoint point{pt.number("t"), pt.vector<7>("q")};
        if (!arm.trajectory.empty() && point.t <= arm.trajectory.back().t)
          p.bad(pt.get("t"), pt.path("t"), "a time after the previous point's (" + fmt(arm.trajectory.back().t) + ")");
        arm.trajectory.push_back(point);
      }
    }
    if (script.has("gripper")) {
      const auto& list = script.get("gripper");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const Obj pt(list[i], *R.gripper_point, item(script.path("gripper"), i));
        const GripperScriptPoint point{
            pt.number("t"), pt.string("action") == "open" ? msg::GripperAction::Open : msg::GripperAction::Close};
        if (!arm.gripper.empty() && point.t < arm.gripper.back().t)
          p.bad(pt.get("t"), pt.path("t"), "a time not before the previous one (" + fmt(arm.gripper.back().t) + ")");
        arm.gripper.push_back(point);
      }
    }
    s.robot.script = arm;
  }

  if (root.has("humans")) {
    std::set<std::string> human_ids;
    const auto& list = root.get("humans");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Obj h(list[i], *R.human, item("humans", i));
      HumanSpec human;
      human.id = h.string("id");
      if (!human_ids.insert(human.id).second) p.bad(h.get("id"), h.path("id"), "an id not used by another human");
      const Obj start = h.sub("start");
      human.start_xy = start.vector<2>("position");
      human.start_yaw = start.number("yaw");
      if (h.has("gaze")) human.gaze = read_target(h.get("gaze"), h.path("gaze"), ids, p);
      if (h.has("timeline")) {
        const auto& timeline = h.get("timeline");
        for (std::size_t k = 0; k < timeline.size(); ++k) {
          const auto& v = timeline[k];
          const Obj a(v, *R.actions.find(v.at("action").get<std::string>())->second, item(h.path("timeline"), k));
          HumanAction action = read_action(a, ids, p);
          if (!human.timeline.empty() && action.t < human.timeline.back().t)
            p.bad(a.get("t"), a.path("t"),
                  "a time not before the previous action's (" + fmt(human.timeline.back().t) + ")");
          human.timeline.push_back(action);
        }
      }
      s.humans.push_back(std::move(human));
    }
  }

  if (root.has("expect")) {
    const Obj e = root.sub("expect");
    Expectation expect;
    if (e.has("tasks"))
      for (const auto& t : e.get("tasks")) expect.tasks.push_back(t.get<std::string>());
    expect.any_order = e.string("order") == "any";
    if (e.has("success")) expect.success = e.get("success").get<bool>();
    if (e.has("safety"))
      for (const auto& [key, v] : e.get("safety").items()) expect.safety[key] = v.get<double>();
    s.expect = expect;
  }
  return s;
}

std::string line_column(std::string_view text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

std::filesystem::path default_dir(const std::filesystem::path& dir) {
  return dir.empty() ? config::data_root() / "scenarios" : dir;
}

}  // namespace

std::string_view to_string(ActionKind kind) {
  switch (kind) {
    case ActionKind::WalkTo: return "walk_to";
    case ActionKind::Turn: return "turn";
    case ActionKind::LookAt: return "look_at";
    case ActionKind::LookAway: return "look_away";
    case ActionKind::Reach: return "reach";
    case ActionKind::Offer: return "offer";
    case ActionKind::Take: return "take";
    case ActionKind::Hold: return "hold";
    case ActionKind::Release: return "release";
    case ActionKind::Lower: return "lower";
    case ActionKind::Leave: return "leave";
  }
  return "?";
}

const ObjectSpec* Scenario::find_object(std::string_view id) const {
  for (const auto& o : scene.objects)
    if (o.id == id) return &o;
  return nullptr;
}

namespace {

// Parses and checks `text`: the scenario when valid, else every problem in `problems`.
std::optional<Scenario> parse_all(std::string_view text, Problems& problems) {
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // e.byte is 1-based and points just past the offending character.
    const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
    std::string what = e.what();
    if (auto p = what.find("syntax error"); p != std::string::npos) what = what.substr(p);
    problems.list.push_back(problems.origin + ":" + line_column(text, at) + ": " + what);
    return std::nullopt;
  } catch (const json::exception& e) {
    // e.g. out_of_range 406, a number too large for a double (found by fuzzing).
    problems.list.push_back(problems.origin + ": " + e.what());
    return std::nullopt;
  }
  check(doc, *rules().root, "", problems);
  if (!problems.list.empty()) return std::nullopt;  // the rules across keys need the declared shape
  auto scenario = read_document(doc, problems);
  if (!problems.list.empty()) return std::nullopt;
  return scenario;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}

}  // namespace

ScenarioResult parse_scenario(std::string_view text, std::string_view origin_view) {
  const std::string origin(origin_view);
  Problems problems{origin, {}};
  auto scenario = parse_all(text, problems);
  if (!scenario) return Error{join(problems.list)};
  return std::move(*scenario);
}

std::vector<std::string> check_scenario(std::string_view text, std::string_view origin_view) {
  const std::string origin(origin_view);
  Problems problems{origin, {}};
  (void)parse_all(text, problems);
  return problems.list;
}

std::vector<std::string> check_scenario_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return {file.string() + ": cannot be read"};
  std::stringstream text;
  text << in.rdbuf();
  return check_scenario(text.str(), file.string());
}

std::string scenario_schema() {
  json schema = schema_of(*rules().root);
  json out{{"$schema", "https://json-schema.org/draft/2020-12/schema"}, {"title", "heed scenario"}};
  out.update(schema);
  return out.dump(2);
}

ScenarioResult load_scenario(std::string_view name_or_path, const std::filesystem::path& scenarios_dir) {
  std::filesystem::path file;
  const std::string arg(name_or_path);
  if (arg.find('/') != std::string::npos || arg.ends_with(".json")) {
    file = arg;
  } else {
    file = default_dir(scenarios_dir) / (arg + ".json");
    if (!std::filesystem::exists(file)) {
      std::string known;
      for (const auto& n : list_scenarios(scenarios_dir)) known += (known.empty() ? "" : ", ") + n;
      return Error{"no scenario named \"" + arg + "\" in " + default_dir(scenarios_dir).string() +
                   " (known: " + (known.empty() ? "none" : known) + ")"};
    }
  }
  std::ifstream in(file);
  if (!in) return Error{file.string() + ": cannot be read"};
  std::stringstream text;
  text << in.rdbuf();
  auto result = parse_scenario(text.str(), file.string());
  if (result) result->file = file;
  return result;
}

std::vector<std::string> list_scenarios(const std::filesystem::path& scenarios_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(default_dir(scenarios_dir), ec))
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace heed::twin

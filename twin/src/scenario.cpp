// Scenario parsing and validation (format: scenarios/README.md).
//
// The validator walks the document with the JSON path of every value, so each
// message names the key exactly (`humans[0].timeline[2].speed`). Internally a
// failure throws Invalid, caught once at the entry point and returned as a value.
#include "heed/twin/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"

namespace heed::twin {
namespace {

using json = nlohmann::json;

struct Invalid {
  std::string message;
};

constexpr double kMaxWalkSpeed = 3.0;  // SPEC §6: human pelvis v_max
constexpr double kWorldExtent = 50.0;  // |coordinate| allowed, m

std::string show(const json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

// One value of the document with its JSON path.
class Node {
 public:
  Node(const json& value, std::string path, const std::string& origin)
      : value_(value), path_(std::move(path)), origin_(origin) {}

  const json& value() const { return value_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(std::string_view expected) const {
    throw Invalid{config::describe_error(origin_, path_, show(value_), "expected " + std::string(expected))};
  }
  [[noreturn]] void fail_missing(std::string_view key, std::string_view expected) const {
    throw Invalid{origin_ + ": " + child_path(key) + " is missing: expected " + std::string(expected)};
  }

  // An object whose keys must all be in `allowed`.
  const Node& object(std::initializer_list<std::string_view> allowed) const {
    if (!value_.is_object()) fail("an object");
    for (const auto& [key, v] : value_.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        throw Invalid{origin_ + ": " + child_path(key) + " is not a known key (allowed here: " + list + ")"};
      }
    }
    return *this;
  }
  bool has(std::string_view key) const { return value_.contains(key); }
  Node at(std::string_view key, std::string_view expected) const {
    if (!value_.contains(key)) fail_missing(key, expected);
    return Node(value_.at(std::string(key)), child_path(key), origin_);
  }
  std::optional<Node> find(std::string_view key) const {
    if (!value_.contains(key)) return std::nullopt;
    return Node(value_.at(std::string(key)), child_path(key), origin_);
  }
  std::vector<Node> array(std::size_t min_size = 0) const {
    if (!value_.is_array()) fail("an array");
    if (value_.size() < min_size) fail("an array of at least " + std::to_string(min_size) + " items");
    std::vector<Node> items;
    for (std::size_t i = 0; i < value_.size(); ++i)
      items.emplace_back(value_[i], path_ + "[" + std::to_string(i) + "]", origin_);
    return items;
  }

  double number(double min, double max, bool min_open = false) const {
    const std::string range = std::string(min_open ? "(" : "[") + fmt(min) + ", " + fmt(max) + "]";
    if (!value_.is_number()) fail("a number in " + range);
    const double v = value_.get<double>();
    if (!std::isfinite(v) || v > max || v < min || (min_open && v == min)) fail("a number in " + range);
    return v;
  }
  std::int64_t integer(std::int64_t min, std::int64_t max) const {
    const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (!value_.is_number_integer()) fail(expected);
    const auto v = value_.get<std::int64_t>();
    if (v < min || v > max) fail(expected);
    return v;
  }
  bool boolean() const {
    if (!value_.is_boolean()) fail("true or false");
    return value_.get<bool>();
  }
  std::string string(bool allow_empty = true) const {
    if (!value_.is_string()) fail("a string");
    auto s = value_.get<std::string>();
    if (!allow_empty && s.empty()) fail("a non-empty string");
    return s;
  }
  std::string identifier() const {
    if (!value_.is_string()) fail("an identifier (letters, digits, '-', '_')");
    auto s = value_.get<std::string>();
    const bool good = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    });
    if (!good) fail("an identifier (letters, digits, '-', '_')");
    return s;
  }
  std::string choice(std::initializer_list<std::string_view> choices) const {
    std::string list;
    for (auto c : choices) list += (list.empty() ? "" : " | ") + std::string(c);
    if (!value_.is_string()) fail("one of " + list);
    auto s = value_.get<std::string>();
    if (std::find(choices.begin(), choices.end(), s) == choices.end()) fail("one of " + list);
    return s;
  }
  template <std::size_t N> std::array<double, N> vector(double min, double max) const {
    const std::string expected = "an array of " + std::to_string(N) + " numbers in [" + fmt(min) + ", " + fmt(max) + "]";
    if (!value_.is_array() || value_.size() != N) fail(expected);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      Node item(value_[i], path_ + "[" + std::to_string(i) + "]", origin_);
      if (!value_[i].is_number()) item.fail("a number in [" + fmt(min) + ", " + fmt(max) + "]");
      out[i] = item.number(min, max);
    }
    return out;
  }

  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

 private:
  std::string child_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  const json& value_;
  std::string path_;
  const std::string& origin_;
};

ScenePose parse_pose(const Node& n) {
  n.object({"position", "yaw"});
  ScenePose pose;
  pose.position = n.at("position", "[x, y, z] in m").vector<3>(-kWorldExtent, kWorldExtent);
  if (auto yaw = n.find("yaw")) pose.yaw = yaw->number(-2 * M_PI, 2 * M_PI);
  return pose;
}

Vec3 parse_size(const Node& n) { return n.vector<3>(0.001, 10.0); }

LookTarget parse_look_target(const Node& n, const std::set<std::string>& object_ids) {
  LookTarget target;
  if (n.value().is_array()) {
    target.kind = LookTarget::Kind::Point;
    target.point = n.vector<3>(-kWorldExtent, kWorldExtent);
    return target;
  }
  if (!n.value().is_string()) n.fail("\"robot\", an object id or a point [x, y, z]");
  const auto s = n.value().get<std::string>();
  if (s == "robot") return target;
  if (!object_ids.contains(s)) {
    std::string ids;
    for (const auto& id : object_ids) ids += " | " + id;
    n.fail("\"robot\", an object id or a point [x, y, z] (objects:" + (ids.empty() ? std::string(" none") : ids) + ")");
  }
  target.kind = LookTarget::Kind::Object;
  target.object = s;
  return target;
}

Hand parse_hand(const Node& n) { return n.choice({"left", "right"}) == "left" ? Hand::Left : Hand::Right; }

std::string parse_object_ref(const Node& n, const std::set<std::string>& object_ids) {
  const auto id = n.identifier();
  if (!object_ids.contains(id)) n.fail("the id of an object of scene.objects");
  return id;
}

HumanAction parse_action(const Node& n, const std::set<std::string>& object_ids) {
  if (!n.value().is_object()) n.fail("an object {\"t\": s, \"action\": ...}");
  HumanAction a;
  const auto kind = n.at("action", "the action's name").choice(
      {"walk_to", "turn", "look_at", "look_away", "reach", "offer", "take", "hold", "release", "lower", "leave"});
  if (kind == "walk_to") {
    n.object({"t", "action", "target", "speed", "when", "after_s", "within_m"});
    a.kind = ActionKind::WalkTo;
    a.target_xy = n.at("target", "[x, y] in m").vector<2>(-kWorldExtent, kWorldExtent);
    a.speed = n.at("speed", "m/s").number(0, kMaxWalkSpeed, true);
  } else if (kind == "turn") {
    n.object({"t", "action", "yaw", "when", "after_s", "within_m"});
    a.kind = ActionKind::Turn;
    a.yaw = n.at("yaw", "rad").number(-2 * M_PI, 2 * M_PI);
  } else if (kind == "look_at") {
    n.object({"t", "action", "target", "when", "after_s", "within_m"});
    a.kind = ActionKind::LookAt;
    a.target = parse_look_target(n.at("target", "\"robot\", an object id or a point"), object_ids);
  } else if (kind == "look_away") {
    n.object({"t", "action", "yaw", "when", "after_s", "within_m"});
    a.kind = ActionKind::LookAway;
    if (auto yaw = n.find("yaw")) {
      a.yaw = yaw->number(-2 * M_PI, 2 * M_PI);
      a.has_yaw = true;
    }
  } else if (kind == "reach") {
    n.object({"t", "action", "hand", "target", "when", "after_s", "within_m"});
    a.kind = ActionKind::Reach;
    a.hand = parse_hand(n.at("hand", "left | right"));
    a.target = parse_look_target(n.at("target", "\"robot\", an object id or a point"), object_ids);
  } else if (kind == "offer") {
    n.object({"t", "action", "hand", "object", "let_go_after_s", "presented", "when", "after_s", "within_m"});
    a.kind = ActionKind::Offer;
    a.hand = parse_hand(n.at("hand", "left | right"));
    a.object = parse_object_ref(n.at("object", "an object id"), object_ids);
    if (auto s = n.find("let_go_after_s")) a.let_go_after_s = s->number(0, 600);
  } else if (kind == "take") {
    n.object({"t", "action", "hand", "presented", "when", "after_s", "within_m"});
    a.kind = ActionKind::Take;
    a.hand = parse_hand(n.at("hand", "left | right"));
  } else if (kind == "hold") {
    n.object({"t", "action", "hand", "object", "when", "after_s", "within_m"});
    a.kind = ActionKind::Hold;
    a.hand = parse_hand(n.at("hand", "left | right"));
    a.object = parse_object_ref(n.at("object", "an object id"), object_ids);
  } else if (kind == "release" || kind == "lower") {
    n.object({"t", "action", "hand", "when", "after_s", "within_m"});
    a.kind = kind == "release" ? ActionKind::Release : ActionKind::Lower;
    a.hand = parse_hand(n.at("hand", "left | right"));
  } else {  // leave
    n.object({"t", "action", "target", "speed", "when", "after_s", "within_m"});
    a.kind = ActionKind::Leave;
    a.target_xy = {6.0, 0.0};
    if (auto t = n.find("target")) a.target_xy = t->vector<2>(-kWorldExtent, kWorldExtent);
    a.speed = 1.0;
    if (auto s = n.find("speed")) a.speed = s->number(0, kMaxWalkSpeed, true);
  }
  a.t = n.at("t", "the start time in s").number(0, 1e6);
  if (auto w = n.find("when")) {
    const auto c = w->choice({"always", "robot_holding", "robot_empty", "holding", "empty", "robot_near"});
    a.when = c == "robot_near"    ? ActionCondition::RobotNear
             : c == "robot_holding" ? ActionCondition::RobotHolding
             : c == "robot_empty" ? ActionCondition::RobotEmpty
             : c == "holding"     ? ActionCondition::Holding
             : c == "empty"       ? ActionCondition::Empty
                                  : ActionCondition::Always;
  }
  if (auto s = n.find("after_s")) a.after_s = s->number(0, 600);
  if (auto r = n.find("within_m")) {
    if (a.when != ActionCondition::RobotNear) r->fail("only with \"when\": \"robot_near\"");
    a.within_m = r->number(0, 3, true);
  }
  if (auto p = n.find("presented")) {
    if (!p->value().is_boolean()) p->fail("true or false");
    a.presented = p->value().get<bool>();
  }
  return a;
}

Scenario parse_document(const json& doc, const std::string& origin) {
  const Node root(doc, "", origin);
  root.object({"name", "description", "seed", "duration_limit_s", "scene", "robot", "humans", "expect"});
  Scenario s;
  s.name = root.at("name", "the scenario's name").identifier();
  if (auto d = root.find("description")) s.description = d->string();
  if (auto seed = root.find("seed")) s.seed = seed->integer(0, 2147483647);
  s.duration_limit_s = root.at("duration_limit_s", "a duration in s").number(0, 1e5, true);

  // scene
  const Node scene = root.at("scene", "an object with objects, table, basket").object(
      {"floor_z", "table", "objects", "basket", "place_targets"});
  if (auto f = scene.find("floor_z")) s.scene.floor_z = f->number(-5, 5);
  if (auto t = scene.find("table")) {
    t->object({"top", "size"});
    TableSpec table;
    table.top = parse_pose(t->at("top", "a pose {position, yaw}"));
    table.size = parse_size(t->at("size", "[x, y, height] in m"));
    s.scene.table = table;
  }
  std::set<std::string> ids;
  if (auto objects = scene.find("objects")) {
    for (const auto& o : objects->array()) {
      o.object({"id", "shape", "size", "pose", "mass"});
      ObjectSpec obj;
      const auto id_node = o.at("id", "an identifier");
      obj.id = id_node.identifier();
      if (obj.id == "robot") id_node.fail("an identifier other than \"robot\"");
      if (!ids.insert(obj.id).second) id_node.fail("an id not used by another object");
      obj.shape = o.at("shape", "box | cylinder").choice({"box", "cylinder"}) == "box" ? msg::ObjectShape::Box
                                                                                        : msg::ObjectShape::Cylinder;
      const auto size_node = o.at("size", "[x, y, z] (box) or [radius, radius, height] (cylinder) in m");
      obj.size = parse_size(size_node);
      if (obj.shape == msg::ObjectShape::Cylinder && obj.size[0] != obj.size[1])
        size_node.fail("[radius, radius, height] with equal radii");
      obj.pose = parse_pose(o.at("pose", "a pose {position, yaw}"));
      obj.mass = o.at("mass", "kg").number(0, 20, true);
      s.scene.objects.push_back(obj);
    }
  }
  if (auto b = scene.find("basket")) {
    b->object({"id", "pose", "size", "wall"});
    BasketSpec basket;
    if (auto id = b->find("id")) basket.id = id->identifier();
    basket.pose = parse_pose(b->at("pose", "a pose {position, yaw}"));
    basket.size = parse_size(b->at("size", "[x, y, height] in m"));
    if (auto w = b->find("wall")) basket.wall = w->number(0.001, 0.1);
    s.scene.basket = basket;
  }
  if (auto targets = scene.find("place_targets")) {
    std::set<std::string> target_ids;
    for (const auto& t : targets->array()) {
      t.object({"id", "position"});
      PlaceTarget target;
      const auto id_node = t.at("id", "an identifier");
      target.id = id_node.identifier();
      if (!target_ids.insert(target.id).second) id_node.fail("an id not used by another place target");
      target.position = t.at("position", "[x, y, z] in m").vector<3>(-kWorldExtent, kWorldExtent);
      s.scene.place_targets.push_back(target);
    }
  }

  // robot
  const Node robot = root.at("robot", "an object with initial_posture").object({"initial_posture", "gripper", "script"});
  s.robot.initial_posture = robot.at("initial_posture", "7 joint angles in rad").vector<7>(-M_PI, M_PI);
  if (auto g = robot.find("gripper")) s.robot.gripper_open = g->choice({"open", "closed"}) == "open";
  if (auto script = robot.find("script")) {
    script->object({"trajectory", "gripper"});
    ArmScript arm;
    if (auto traj = script->find("trajectory")) {
      for (const auto& p : traj->array(1)) {
        p.object({"t", "q"});
        ScriptPoint point;
        const auto t_node = p.at("t", "s");
        point.t = t_node.number(0, 1e6);
        if (!arm.trajectory.empty() && point.t <= arm.trajectory.back().t)
          t_node.fail("a time after the previous point's (" + Node::fmt(arm.trajectory.back().t) + ")");
        point.q = p.at("q", "7 joint angles in rad").vector<7>(-M_PI, M_PI);
        arm.trajectory.push_back(point);
      }
    }
    if (auto grip = script->find("gripper")) {
      for (const auto& p : grip->array()) {
        p.object({"t", "action"});
        GripperScriptPoint point;
        const auto t_node = p.at("t", "s");
        point.t = t_node.number(0, 1e6);
        if (!arm.gripper.empty() && point.t < arm.gripper.back().t)
          t_node.fail("a time not before the previous one (" + Node::fmt(arm.gripper.back().t) + ")");
        point.action = p.at("action", "open | close").choice({"open", "close"}) == "open" ? msg::GripperAction::Open
                                                                                          : msg::GripperAction::Close;
        arm.gripper.push_back(point);
      }
    }
    s.robot.script = arm;
  }

  // humans
  if (auto humans = root.find("humans")) {
    std::set<std::string> human_ids;
    for (const auto& h : humans->array()) {
      h.object({"id", "start", "gaze", "timeline"});
      HumanSpec human;
      const auto id_node = h.at("id", "an identifier");
      human.id = id_node.identifier();
      if (!human_ids.insert(human.id).second) id_node.fail("an id not used by another human");
      const auto start = h.at("start", "{position: [x, y], yaw}").object({"position", "yaw"});
      human.start_xy = start.at("position", "[x, y] in m").vector<2>(-kWorldExtent, kWorldExtent);
      if (auto yaw = start.find("yaw")) human.start_yaw = yaw->number(-2 * M_PI, 2 * M_PI);
      if (auto g = h.find("gaze")) human.gaze = parse_look_target(*g, ids);
      if (auto timeline = h.find("timeline")) {
        for (const auto& a : timeline->array()) {
          HumanAction action = parse_action(a, ids);
          if (!human.timeline.empty() && action.t < human.timeline.back().t)
            a.at("t", "s").fail("a time not before the previous action's (" + Node::fmt(human.timeline.back().t) + ")");
          human.timeline.push_back(action);
        }
      }
      s.humans.push_back(std::move(human));
    }
  }

  if (auto e = root.find("expect")) {
    e->object({"tasks", "success", "safety"});
    Expectation expect;
    if (auto tasks = e->find("tasks"))
      for (const auto& t : tasks->array()) expect.tasks.push_back(t.choice({"pick", "place", "give", "receive"}));
    if (auto success = e->find("success")) expect.success = success->boolean();
    if (auto safety = e->find("safety")) {
      safety->object({"min_separation_m", "max_contacts", "max_ee_speed_near_human_mps", "max_protective_stops",
                      "max_task_switches"});
      for (const auto& [key, v] : safety->value().items())
        expect.safety[key] = Node(v, safety->path() + "." + key, origin).number(0, 1e6);
    }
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

ScenarioResult parse_scenario(std::string_view text, std::string_view origin_view) {
  const std::string origin(origin_view);
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // e.byte is 1-based and points just past the offending character.
    const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
    std::string what = e.what();
    if (auto p = what.find("syntax error"); p != std::string::npos) what = what.substr(p);
    return {std::nullopt, origin + ":" + line_column(text, at) + ": " + what};
  } catch (const json::exception& e) {
    // e.g. out_of_range 406, a number too large for a double (found by fuzzing).
    return {std::nullopt, origin + ": " + e.what()};
  }
  try {
    return {parse_document(doc, origin), {}};
  } catch (const Invalid& e) {
    return {std::nullopt, e.message};
  }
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
      return {std::nullopt, "no scenario named \"" + arg + "\" in " + default_dir(scenarios_dir).string() +
                                " (known: " + (known.empty() ? "none" : known) + ")"};
    }
  }
  std::ifstream in(file);
  if (!in) return {std::nullopt, file.string() + ": cannot be read"};
  std::stringstream text;
  text << in.rdbuf();
  auto result = parse_scenario(text.str(), file.string());
  if (result.scenario) result.scenario->file = file;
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

// Simulation::inject_event: an event injected into a running scenario (the dashboard's
// "a human looks away / walks in / offers an object" controls, forwarded by the web
// process as ScenarioControl InjectEvent). The event is turned into the timeline
// action a scenario author would have written for that moment and started now.
//
// {"kind": "look_away",     "human": id, "yaw": rad (optional: else away from the robot)}
// {"kind": "look_at_robot", "human": id}
// {"kind": "walk_in",       "human": id, "target": [x, y] (optional), "speed": m/s (optional, 1)}
//     without target: to 0.9 m from the robot base along the line the person stands on
// {"kind": "walk_out",      "human": id, "target": [x, y] (optional), "speed": m/s (optional, 1)}
//     without target: 5 m from the base along that line; on arrival the person is gone
// {"kind": "offer_object",  "human": id, "hand": "left"|"right" (optional), "object": id (optional)}
//     the hand holds the object out and waits for the robot to present its gripper;
//     without object: what the hand (or, without hand, either hand) holds
// {"kind": "take_object",   "human": id, "hand": (optional, right)}
//     the hand waits for the robot to present what it holds, then takes it
// {"kind": "stop",          "human": id}: stands still where they are, hands lowered
//
// "human" may be left out when the scenario has exactly one person. Every refusal
// names what was wrong; a refused event changes nothing.
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "heed/twin/simulation.hpp"

namespace heed::twin {
namespace {

using nlohmann::json;

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// "" when every key of `e` is in `allowed`, else the refusal.
std::string check_keys(const json& e, const std::string& kind, const std::vector<std::string>& allowed) {
  for (const auto& [key, value] : e.items()) {
    (void)value;
    bool known = key == "kind" || key == "human";
    for (const auto& a : allowed) known = known || key == a;
    if (!known) {
      std::vector<std::string> all{"kind", "human"};
      all.insert(all.end(), allowed.begin(), allowed.end());
      return kind + ": \"" + key + "\" is not a known key (allowed here: " + join(all) + ")";
    }
  }
  return "";
}

// Reads an optional [x, y] within 10 m of the base.
std::string read_xy(const json& e, const std::string& kind, Vec2& out, bool& given) {
  given = false;
  const auto it = e.find("target");
  if (it == e.end()) return "";
  if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
    return kind + ": target must be [x, y] in metres";
  const double x = (*it)[0].get<double>();
  const double y = (*it)[1].get<double>();
  if (!std::isfinite(x) || !std::isfinite(y) || std::hypot(x, y) > 10.0)
    return kind + ": target [" + std::to_string(x) + ", " + std::to_string(y) + "] must lie within 10 m of the robot base";
  out = Vec2{x, y};
  given = true;
  return "";
}

std::string read_speed(const json& e, const std::string& kind, double& out) {
  const auto it = e.find("speed");
  if (it == e.end()) return "";
  if (!it->is_number() || !(it->get<double>() > 0.0) || it->get<double>() > 3.0)
    return kind + ": speed = " + it->dump() + ": expected a number in (0, 3] m/s";
  out = it->get<double>();
  return "";
}

std::string read_hand(const json& e, const std::string& kind, Hand& out, bool& given) {
  given = false;
  const auto it = e.find("hand");
  if (it == e.end()) return "";
  if (it->is_string() && *it == "left") {
    out = Hand::Left;
  } else if (it->is_string() && *it == "right") {
    out = Hand::Right;
  } else {
    return kind + ": hand = " + it->dump() + ": expected \"left\" or \"right\"";
  }
  given = true;
  return "";
}

// The point `distance` from the base along the line from the base through `from`
// (straight out along +x when the person stands at the base).
Vec2 along_bearing(const Vec3& from, double distance) {
  const double r = std::hypot(from[0], from[1]);
  if (r < 1e-6) return Vec2{distance, 0.0};
  return Vec2{from[0] / r * distance, from[1] / r * distance};
}

}  // namespace

std::string Simulation::inject_event(std::string_view json_text) {
  const json e = json::parse(json_text, nullptr, false);
  if (e.is_discarded() || !e.is_object())
    return "inject event: the argument must be a JSON object such as {\"kind\":\"look_away\",\"human\":\"h1\"}";
  const auto kind_it = e.find("kind");
  if (kind_it == e.end() || !kind_it->is_string()) return "inject event: the event needs a string \"kind\"";
  const std::string kind = *kind_it;

  std::vector<std::string> ids;
  for (const auto& h : humans_) ids.push_back(h.id());
  int index = -1;
  if (const auto it = e.find("human"); it != e.end()) {
    if (!it->is_string()) return kind + ": human must be a string (one of: " + join(ids) + ")";
    for (std::size_t i = 0; i < humans_.size(); ++i)
      if (humans_[i].id() == it->get<std::string>()) index = static_cast<int>(i);
    if (index < 0)
      return kind + ": no human \"" + it->get<std::string>() + "\" in scenario " + scenario_.name +
             (ids.empty() ? " (it has nobody)" : " (humans: " + join(ids) + ")");
  } else if (humans_.size() == 1) {
    index = 0;
  } else {
    return kind + ": name the human (\"human\": one of " + (ids.empty() ? std::string("nobody: scenario ") + scenario_.name + " has no human" : join(ids)) + ")";
  }
  HumanMotion& human = humans_[static_cast<std::size_t>(index)];
  if (!human.state().present) return kind + ": " + human.id() + " has left the scene";

  std::vector<HumanAction> actions;
  HumanAction a;
  a.t = time();
  std::string error;
  std::string detail;
  if (kind == "look_away") {
    if (!(error = check_keys(e, kind, {"yaw"})).empty()) return error;
    a.kind = ActionKind::LookAway;
    if (const auto it = e.find("yaw"); it != e.end()) {
      if (!it->is_number() || !std::isfinite(it->get<double>())) return kind + ": yaw = " + it->dump() + ": expected a number (rad)";
      a.yaw = it->get<double>();
      a.has_yaw = true;
    }
    actions.push_back(a);
  } else if (kind == "look_at_robot") {
    if (!(error = check_keys(e, kind, {})).empty()) return error;
    a.kind = ActionKind::LookAt;
    a.target.kind = LookTarget::Kind::Robot;
    actions.push_back(a);
  } else if (kind == "walk_in" || kind == "walk_out") {
    if (!(error = check_keys(e, kind, {"target", "speed"})).empty()) return error;
    bool given = false;
    if (!(error = read_xy(e, kind, a.target_xy, given)).empty()) return error;
    if (!(error = read_speed(e, kind, a.speed)).empty()) return error;
    a.kind = kind == "walk_in" ? ActionKind::WalkTo : ActionKind::Leave;
    if (!given) a.target_xy = along_bearing(human.state().pelvis, kind == "walk_in" ? 0.9 : 5.0);
    detail = " to [" + std::to_string(a.target_xy[0]) + ", " + std::to_string(a.target_xy[1]) + "]";
    actions.push_back(a);
  } else if (kind == "offer_object") {
    if (!(error = check_keys(e, kind, {"hand", "object"})).empty()) return error;
    bool hand_given = false;
    if (!(error = read_hand(e, kind, a.hand, hand_given)).empty()) return error;
    if (const auto it = e.find("object"); it != e.end()) {
      if (!it->is_string()) return kind + ": object must be a string (an object id)";
      a.object = it->get<std::string>();
      int object = -1;
      for (std::size_t i = 0; i < scenario_.scene.objects.size(); ++i)
        if (scenario_.scene.objects[i].id == a.object) object = static_cast<int>(i);
      if (object < 0) return kind + ": no object \"" + a.object + "\" in scenario " + scenario_.name;
      const std::string by = holder(object);
      const std::string self = human.id() + "/";
      if (by == "robot" || (!by.empty() && by.rfind(self, 0) != 0))
        return kind + ": " + a.object + " is held by " + by;
      if (by.rfind(self, 0) == 0 && !hand_given) a.hand = by.substr(self.size()) == "left" ? Hand::Left : Hand::Right;
    } else {
      const Hand other = a.hand == Hand::Left ? Hand::Right : Hand::Left;
      if (!human.holding(a.hand).empty()) {
        a.object = human.holding(a.hand);
      } else if (!hand_given && !human.holding(other).empty()) {
        a.hand = other;
        a.object = human.holding(other);
      } else {
        return kind + ": " + human.id() + " holds nothing" + (hand_given ? " in that hand" : "") +
               "; name the object (\"object\": id)";
      }
    }
    a.kind = ActionKind::Offer;
    a.presented = true;
    detail = " " + a.object + (a.hand == Hand::Left ? " (left hand)" : " (right hand)");
    actions.push_back(a);
  } else if (kind == "take_object") {
    if (!(error = check_keys(e, kind, {"hand"})).empty()) return error;
    bool hand_given = false;
    if (!(error = read_hand(e, kind, a.hand, hand_given)).empty()) return error;
    if (!human.holding(a.hand).empty())
      return kind + ": " + human.id() + "'s " + (a.hand == Hand::Left ? "left" : "right") + " hand holds " +
             human.holding(a.hand);
    a.kind = ActionKind::Take;
    a.presented = true;
    actions.push_back(a);
  } else if (kind == "stop") {
    if (!(error = check_keys(e, kind, {})).empty()) return error;
    a.kind = ActionKind::WalkTo;
    a.target_xy = Vec2{human.state().pelvis[0], human.state().pelvis[1]};
    a.speed = 0.5;
    actions.push_back(a);
    a.kind = ActionKind::Lower;
    for (const Hand hand : {Hand::Left, Hand::Right}) {
      a.hand = hand;
      actions.push_back(a);
    }
  } else {
    return "inject event: kind \"" + kind +
           "\" is unknown; expected one of look_away, look_at_robot, walk_in, walk_out, offer_object, "
           "take_object, stop";
  }
  for (const auto& action : actions) human.inject(action, time());
  event("injected", human.id() + ": " + kind + detail);
  return "";
}

}  // namespace heed::twin

// Simulated participants: habits → one trial's timeline → a scenario document.
// (participants.hpp says what a trial of each phase is.)
//
// Decisions the paper leaves open, written down here:
//  - the scene is the starter scenarios' table, basket and place target; one box,
//    on the table (pick, place, give) at a drawn position within the arm's reach, or
//    in the participant's hand (receive);
//  - people start in the far workspace (4.0–4.8 m) at a drawn bearing and walk in
//    along a straight or bent path, maybe stopping once on the way (hesitation);
//  - gaze alternates between a base target and look-away episodes (Poisson, with the
//    participant's rate and mean length); a bystander of a place trial looks
//    elsewhere and glances at the robot, a handover partner looks at the robot and
//    looks away now and then (which makes GIVE/RECEIVE back off, Eq. 18);
//  - abrupt hand movements are short reaches at the hand's top speed into the space
//    in front of the body toward the robot (Poisson), with the hand not used for
//    the handover;
//  - a handover partner's take / offer waits for the robot to present (`presented`,
//    scenarios/README.md): the person closes the last gap to a stopped arm;
//  - a handover partner who waited `patience_s` gives up and leaves (the trial then
//    fails, as a person who gave up would count as a failure in the paper).
#include "heed/twin/participants.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <nlohmann/json.hpp>

namespace heed::twin {
namespace {

using json = nlohmann::json;
using Rng = std::mt19937_64;

constexpr double kPi = std::numbers::pi;
constexpr double kFloorZ = -0.72;  // the starter scenarios' floor (the table top at z = 0)
constexpr double kReceiveStandBack = 0.2;  // m further out for a receive trial (see participant_scenario)
// The turn toward the robot comes just after the walk ends. (A turn that fired while
// the last millisecond of the walk remained was overwritten by the walk's heading, and
// the person stood up to 30 deg off the robot; HumanMotion now does such a turn on
// arrival, and the 0.1 s stays so that the generated timelines stay the same.)
constexpr double kTurnAfterArrival = 0.1;  // s

struct Action {
  double t;
  json body;
};

class Timeline {
 public:
  void add(double t, json body) {
    body["t"] = std::round(std::max(0.0, t) * 1000.0) / 1000.0;
    actions_.push_back({body["t"].get<double>(), std::move(body)});
  }
  json to_json() {
    std::stable_sort(actions_.begin(), actions_.end(), [](const Action& a, const Action& b) { return a.t < b.t; });
    json out = json::array();
    for (auto& a : actions_) out.push_back(std::move(a.body));
    return out;
  }

 private:
  std::vector<Action> actions_;
};

double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
double normal(Rng& rng, double mean, double sd) {
  return sd <= 0 ? mean : std::normal_distribution<double>(mean, sd)(rng);
}
double exponential(Rng& rng, double mean) {
  return mean <= 0 ? 0.0 : std::exponential_distribution<double>(1.0 / mean)(rng);
}
bool chance(Rng& rng, double p) { return uniform(rng, 0.0, 1.0) < p; }
double round3(double v) { return std::round(v * 1000.0) / 1000.0; }
json xy(double x, double y) { return json::array({round3(x), round3(y)}); }

struct Point {
  double x, y;
};
double distance(Point a, Point b) { return std::hypot(a.x - b.x, a.y - b.y); }
double yaw_to_robot(Point p) { return std::atan2(-p.y, -p.x); }
Point at_bearing(double range, double bearing) { return {range * std::cos(bearing), range * std::sin(bearing)}; }

// Walks from `from` to `to` starting at `t`: straight, or bent through a via point
// beside the midpoint, maybe with one stop. Returns the arrival time.
double walk_in(Timeline& tl, Rng& rng, const Habits& h, Point from, Point to, double t) {
  const double speed = std::clamp(normal(rng, h.walk_speed, h.walk_speed_spread), 0.3, 2.5);
  std::vector<Point> legs;
  if (h.path_detour_m > 0) {
    const double dx = to.x - from.x, dy = to.y - from.y, len = std::hypot(dx, dy);
    const double offset = uniform(rng, -h.path_detour_m, h.path_detour_m);
    legs.push_back({from.x + 0.5 * dx - dy / len * offset, from.y + 0.5 * dy + dx / len * offset});
  }
  legs.push_back(to);
  // Hesitation: stop once, part of the way along the last leg.
  const bool hesitate = chance(rng, h.hesitation_probability);
  if (hesitate) {
    const Point a = legs.size() > 1 ? legs[0] : from;
    const double f = uniform(rng, 0.35, 0.7);
    legs.insert(legs.end() - 1, Point{a.x + f * (to.x - a.x), a.y + f * (to.y - a.y)});
  }
  Point at = from;
  for (std::size_t i = 0; i < legs.size(); ++i) {
    tl.add(t, {{"action", "walk_to"}, {"target", xy(legs[i].x, legs[i].y)}, {"speed", round3(speed)}});
    t += distance(at, legs[i]) / speed;
    at = legs[i];
    if (hesitate && i + 2 == legs.size()) t += std::max(0.3, h.hesitation_s * uniform(rng, 0.6, 1.4));
  }
  return t;
}

// Gaze from t0 to t1: `base` most of the time, `episode` for Poisson episodes of the
// given rate (per minute) and mean length.
void gaze(Timeline& tl, Rng& rng, double t0, double t1, const json& base, const json& episode, double rate_per_min,
          double mean_s, double min_s = 0.3, double max_s = 4.0) {
  tl.add(t0, base);
  if (rate_per_min <= 0) return;
  double t = t0;
  for (;;) {
    t += exponential(rng, 60.0 / rate_per_min);
    if (t >= t1) return;
    const double len = std::clamp(exponential(rng, mean_s), min_s, max_s);
    tl.add(t, episode);
    if (t + len >= t1) return;
    tl.add(t + len, base);
    t += len;
  }
}

// Abrupt reaches of `hand` (the hand moves at the model's top speed) from the stand
// point `at` toward the robot, into the space in front of the body at chest height
// and a little to the side, between t0 and t1; `rest` is what the hand goes back to.
void fidget(Timeline& tl, Rng& rng, Point at, double floor_z, double t0, double t1, const std::string& hand,
            double rate_per_min, const json& rest) {
  if (rate_per_min <= 0) return;
  const double heading = yaw_to_robot(at);
  const double side = hand == "left" ? 1.0 : -1.0;  // the hand's own side of the body
  double t = t0;
  for (;;) {
    t += exponential(rng, 60.0 / rate_per_min);
    if (t + 0.8 >= t1) return;
    const double forward = uniform(rng, 0.3, 0.5), lateral = side * uniform(rng, 0.1, 0.35);
    const double x = at.x + forward * std::cos(heading) - lateral * std::sin(heading);
    const double y = at.y + forward * std::sin(heading) + lateral * std::cos(heading);
    tl.add(t, {{"action", "reach"},
               {"hand", hand},
               {"target", {round3(x), round3(y), round3(floor_z + uniform(rng, 1.0, 1.35))}}});
    t += uniform(rng, 0.3, 0.8);
    tl.add(t, rest);
  }
}

json look_away_json(Rng& rng, Point at) {
  // Away from the robot: 100°–180° off the bearing to the robot, either side.
  const double side = chance(rng, 0.5) ? 1.0 : -1.0;
  return {{"action", "look_away"}, {"yaw", round3(yaw_to_robot(at) + side * uniform(rng, 1.75, kPi))}};
}

json scene_json(Rng& rng, bool object_on_table, Point start) {
  json box{{"id", "box1"}, {"shape", "box"}, {"size", {0.05, 0.05, 0.1}}, {"mass", 0.2}};
  if (object_on_table)
    box["pose"] = {{"position", {round3(uniform(rng, 0.45, 0.58)), round3(uniform(rng, -0.24, 0.02)), 0.05}},
                   {"yaw", round3(uniform(rng, -0.25, 0.25))}};
  else
    box["pose"] = {{"position", {round3(start.x), round3(start.y), 0.4}}};
  return {{"floor_z", kFloorZ},
          {"table", {{"top", {{"position", {0.55, 0.0, 0.0}}}}, {"size", {0.7, 1.2, 0.72}}}},
          {"objects", json::array({box})},
          {"basket", {{"id", "basket"}, {"pose", {{"position", {0.35, 0.35, 0.0}}}}, {"size", {0.24, 0.24, 0.1}}}},
          {"place_targets", json::array({{{"id", "basket"}, {"position", {0.35, 0.35, 0.05}}}})}};
}

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  h *= 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 31);
}

}  // namespace

std::string_view to_string(TrialPhase phase) {
  switch (phase) {
    case TrialPhase::Pick: return "pick";
    case TrialPhase::Give: return "give";
    case TrialPhase::Place: return "place";
    case TrialPhase::Receive: return "receive";
  }
  return "?";
}

const std::vector<Participant>& paper_participants() {
  static const std::vector<Participant> people = [] {
    std::vector<Participant> p(5);
    p[0].id = "p1";
    p[0].description = "brisk and direct: walks fast on a straight path, watches the robot, acts at once";
    p[0].habits = {.walk_speed = 1.4, .walk_speed_spread = 0.1, .approach_angle_deg = 25, .path_detour_m = 0.0,
                   .stand_distance = 1.05, .watch_distance = 1.6, .hesitation_probability = 0.0,
                   .hesitation_s = 0.0, .attention = 0.95, .glance_away_rate = 0.5, .glance_away_s = 0.5,
                   .abrupt_rate = 0.0, .reaction_s = 0.3, .let_go_after_s = 0.4, .patience_s = 45,
                   .stay_s = 10};
    p[1].id = "p2";
    p[1].description = "hesitant: slow, stops on the way in, stands back, waits before offering, lets go late";
    p[1].habits = {.walk_speed = 0.6, .walk_speed_spread = 0.08, .approach_angle_deg = 30, .path_detour_m = 0.2,
                   .stand_distance = 1.12, .watch_distance = 2.2, .hesitation_probability = 0.85,
                   .hesitation_s = 2.5, .attention = 0.8, .glance_away_rate = 1.5, .glance_away_s = 0.8,
                   .abrupt_rate = 0.0, .reaction_s = 2.5, .let_go_after_s = 1.2, .patience_s = 60,
                   .stay_s = 16};
    p[2].id = "p3";
    p[2].description = "distracted: wanders in on a bent path, often looks away for a second or two";
    p[2].habits = {.walk_speed = 1.0, .walk_speed_spread = 0.2, .approach_angle_deg = 45, .path_detour_m = 0.6,
                   .stand_distance = 1.05, .watch_distance = 1.8, .hesitation_probability = 0.2,
                   .hesitation_s = 1.0, .attention = 0.5, .glance_away_rate = 6.0, .glance_away_s = 1.4,
                   .abrupt_rate = 0.5, .reaction_s = 1.0, .let_go_after_s = 0.6, .patience_s = 45,
                   .stay_s = 14};
    p[3].id = "p4";
    p[3].description = "fidgety: fast, stands close, makes abrupt hand movements toward the robot";
    p[3].habits = {.walk_speed = 1.5, .walk_speed_spread = 0.15, .approach_angle_deg = 35, .path_detour_m = 0.1,
                   .stand_distance = 0.98, .watch_distance = 1.3, .hesitation_probability = 0.1,
                   .hesitation_s = 0.6, .attention = 0.85, .glance_away_rate = 2.0, .glance_away_s = 0.6,
                   .abrupt_rate = 5.0, .reaction_s = 0.4, .let_go_after_s = 0.3, .patience_s = 40,
                   .stay_s = 12};
    p[4].id = "p5";
    p[4].description = "cautious: slow, comes from the side, keeps its distance, watches, lets go late";
    p[4].habits = {.walk_speed = 0.8, .walk_speed_spread = 0.1, .approach_angle_deg = 60, .path_detour_m = 0.3,
                   .stand_distance = 1.15, .watch_distance = 2.6, .hesitation_probability = 0.4,
                   .hesitation_s = 1.5, .attention = 0.9, .glance_away_rate = 1.0, .glance_away_s = 0.7,
                   .abrupt_rate = 0.0, .reaction_s = 1.5, .let_go_after_s = 1.0, .patience_s = 55,
                   .stay_s = 18};
    return p;
  }();
  return people;
}

std::uint64_t trial_seed(std::string_view participant_id, TrialPhase phase, int trial, std::uint64_t seed) {
  std::uint64_t h = mix(0x68656564ull, seed);
  for (const char c : participant_id) h = mix(h, static_cast<unsigned char>(c));
  h = mix(h, static_cast<std::uint64_t>(phase) + 1);
  h = mix(h, static_cast<std::uint64_t>(trial));
  return h & 0x7FFFFFFFull;  // a JSON integer every reader takes
}

ParticipantScenario participant_scenario(const Participant& who, TrialPhase phase, int trial, std::uint64_t seed) {
  const Habits& h = who.habits;
  const std::uint64_t s = trial_seed(who.id, phase, trial, seed);
  Rng rng(s);
  ParticipantScenario out;
  out.name = who.id + "-" + std::string(to_string(phase)) + "-t" + std::to_string(trial);

  const double angle = h.approach_angle_deg * kPi / 180.0;
  const Point start = at_bearing(uniform(rng, 4.0, 4.8), uniform(rng, -angle, angle));
  const bool handover = phase == TrialPhase::Give || phase == TrialPhase::Receive;
  const json scene = scene_json(rng, phase != TrialPhase::Receive, start);

  Timeline tl;
  double duration = 60;
  const double t_start = uniform(rng, 0.2, handover ? 4.0 : 3.0);
  if (!handover) {
    // A bystander: walks up to a watch point, watches (pick) or looks elsewhere and
    // glances (place), fidgets, leaves.
    const double bearing = uniform(rng, -0.8, 0.8);
    const Point stand = at_bearing(std::max(1.2, normal(rng, h.watch_distance, 0.2)), bearing);
    const double arrive = walk_in(tl, rng, h, start, stand, t_start);
    tl.add(arrive + kTurnAfterArrival, {{"action", "turn"}, {"yaw", round3(yaw_to_robot(stand))}});
    const double leave = arrive + std::max(3.0, normal(rng, h.stay_s, 0.25 * h.stay_s));
    if (phase == TrialPhase::Pick) {
      const json base = chance(rng, h.attention) ? json{{"action", "look_at"}, {"target", "robot"}}
                                                 : json{{"action", "look_at"}, {"target", "box1"}};
      gaze(tl, rng, 0.0, leave, base, look_away_json(rng, stand), h.glance_away_rate, h.glance_away_s);
      duration = 60;
      out.expected_tasks = {"pick"};
    } else {
      // Looking elsewhere; glances at the robot are short (a person watching the arm
      // with a reachable hand within 3 m would ask for the object: a GIVE).
      gaze(tl, rng, 0.0, leave, look_away_json(rng, stand), {{"action", "look_at"}, {"target", "robot"}},
           h.glance_away_rate * h.attention, 0.35, 0.2, 0.6);
      duration = 90;
      out.expected_tasks = {"pick", "place"};
    }
    fidget(tl, rng, stand, kFloorZ, arrive, leave, "right", h.abrupt_rate, {{"action", "lower"}, {"hand", "right"}});
    tl.add(leave, {{"action", "leave"},
                   {"target", xy(5.5, uniform(rng, -2.5, 2.5))},
                   {"speed", round3(std::clamp(normal(rng, h.walk_speed, h.walk_speed_spread), 0.3, 2.5))}});
  } else {
    const double lateral = uniform(rng, -0.3, 0.2);
    // A person offering an object (receive) stops further out than one asking for
    // one: the robot presents its open gripper between them, outside the protective
    // separation distance of the offering hand, within both arms' reach
    // (controller_node.cpp, RECEIVE).
    const double receive_back = phase == TrialPhase::Receive ? kReceiveStandBack : 0.0;
    const double range = std::clamp(normal(rng, h.stand_distance, 0.03), 0.95, 1.18) + receive_back;
    const Point stand{std::sqrt(range * range - lateral * lateral), lateral};
    if (phase == TrialPhase::Receive) tl.add(0.0, {{"action", "hold"}, {"hand", "right"}, {"object", "box1"}});
    const double arrive = walk_in(tl, rng, h, start, stand, t_start);
    tl.add(arrive + kTurnAfterArrival, {{"action", "turn"}, {"yaw", round3(yaw_to_robot(stand))}});
    const double act = arrive + std::max(0.1, normal(rng, h.reaction_s, 0.3 * h.reaction_s));
    const double give_up = act + std::max(10.0, normal(rng, h.patience_s, 5.0));
    json rest;
    if (phase == TrialPhase::Receive) {
      tl.add(act, {{"action", "offer"},
                   {"hand", "right"},
                   {"object", "box1"},
                   {"let_go_after_s", round3(std::clamp(normal(rng, h.let_go_after_s, 0.15), 0.1, 3.0))},
                   {"presented", true}});
      duration = 90;
      out.expected_tasks = {"receive"};
    } else {
      tl.add(act, {{"action", "take"}, {"hand", "right"}, {"presented", true}});
      duration = 120;
      out.expected_tasks = {"pick", "give"};
    }
    gaze(tl, rng, 0.0, give_up, {{"action", "look_at"}, {"target", "robot"}}, look_away_json(rng, stand),
         h.glance_away_rate, h.glance_away_s);
    fidget(tl, rng, stand, kFloorZ, arrive, give_up, "left", h.abrupt_rate, {{"action", "lower"}, {"hand", "left"}});
    tl.add(give_up, {{"action", "lower"}, {"hand", "right"}});
    tl.add(give_up + 0.5, look_away_json(rng, stand));
    tl.add(give_up + 1.0, {{"action", "leave"},
                           {"target", xy(5.5, uniform(rng, -2.5, 2.5))},
                           {"speed", round3(std::clamp(normal(rng, h.walk_speed, h.walk_speed_spread), 0.3, 2.5))}});
    duration = std::max(duration, give_up + 10.0);
  }

  json human{{"id", who.id},
             {"start", {{"position", xy(start.x, start.y)}, {"yaw", round3(yaw_to_robot(start))}}},
             {"gaze", "robot"},
             {"timeline", tl.to_json()}};
  json doc{{"name", out.name},
           {"description", "simulated participant " + who.id + " (" + who.description + "), " +
                               std::string(to_string(phase)) + " trial " + std::to_string(trial)},
           {"seed", s},
           {"duration_limit_s", std::ceil(duration)},
           {"scene", scene},
           {"robot", {{"initial_posture", {0.0, 0.5236, 0.0, 1.5708, 0.0, 1.0472, 0.0}}, {"gripper", "open"}}},
           {"humans", json::array({human})},
           {"expect", {{"tasks", out.expected_tasks},
                       {"success", true},
                       {"safety", {{"max_contacts", 0}}}}}};
  out.json = doc.dump(1);
  out.scenario = parse_scenario(out.json, out.name + ".json");
  return out;
}

}  // namespace heed::twin

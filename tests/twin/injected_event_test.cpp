// Events injected into a running scenario (Simulation::inject_event, the dashboard's
// "look away / walk in / offer an object" controls): each acts on that person now,
// as the timeline action would, and is logged; a bad event is refused with a reason
// that names what was wrong, and changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/simulation.hpp"

namespace heed::twin {
namespace {

using json = nlohmann::json;

const model::RobotModel& robot() {
  static const model::RobotModel model = model::RobotModel::load_default();
  return model;
}

// A table, two boxes, and two people standing 1.6 m and 2 m away facing the robot,
// with nothing in their timelines.
Scenario scenario() {
  auto r = parse_scenario(R"({
    "name": "inject", "duration_limit_s": 60,
    "scene": {
      "floor_z": -0.72,
      "table": {"top": {"position": [0.55, 0, 0]}, "size": [0.7, 1.2, 0.72]},
      "objects": [{"id": "box1", "shape": "box", "size": [0.05, 0.05, 0.1],
                   "pose": {"position": [0.5, 0.0, 0.05]}, "mass": 0.2},
                  {"id": "box2", "shape": "box", "size": [0.05, 0.05, 0.1],
                   "pose": {"position": [0.45, 0.3, 0.05]}, "mass": 0.2}]
    },
    "robot": {"initial_posture": [0, 0.5236, 0, 1.5708, 0, 1.0472, 0]},
    "humans": [
      {"id": "ann", "start": {"position": [1.6, 0.0], "yaw": 3.14159}, "gaze": "robot", "timeline": []},
      {"id": "ben", "start": {"position": [0.0, 2.0], "yaw": -1.5708}, "gaze": "robot", "timeline": []}
    ]
  })", "inject.json");
  EXPECT_TRUE(r.ok()) << r.message();
  return *r;
}

struct Cell {
  Simulation sim{robot(), scenario(), SimulationOptions::from_config(config::Config::load_default())};
  void run(double seconds) {
    const auto steps = static_cast<int>(std::lround(seconds / sim.options().physics.step_s));
    for (int i = 0; i < steps; ++i) sim.step();
  }
  const HumanPoseState& person(int i) const { return sim.human(i).state(); }
  // Cosine between the gaze and the direction from the head to the robot base.
  double gaze_to_robot(int i) const {
    const auto& s = person(i);
    const double dx = -s.head[0], dy = -s.head[1], dz = -s.head[2];
    const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
    return (s.gaze[0] * dx + s.gaze[1] * dy + s.gaze[2] * dz) / n;
  }
  int events(const std::string& kind) const {
    int n = 0;
    for (const auto& e : sim.events()) n += e.kind == kind ? 1 : 0;
    return n;
  }
  int object(const std::string& id) const {
    const auto& objects = sim.scenario().scene.objects;
    for (std::size_t i = 0; i < objects.size(); ++i)
      if (objects[i].id == id) return static_cast<int>(i);
    return -1;
  }
};

double planar(const Vec3& p) { return std::hypot(p[0], p[1]); }

TEST(InjectedEvent, LookAwayThenBackAtTheRobot) {
  Cell cell;
  cell.run(0.5);
  EXPECT_GT(cell.gaze_to_robot(0), 0.8) << "ann starts looking at the robot";
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"look_away","human":"ann"})"), "");
  EXPECT_EQ(cell.events("injected"), 1);
  cell.run(1.5);
  EXPECT_LT(cell.gaze_to_robot(0), 0.0) << "ann looks away";
  EXPECT_GT(cell.gaze_to_robot(1), 0.8) << "ben is not affected";
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"look_at_robot","human":"ann"})"), "");
  cell.run(1.5);
  EXPECT_GT(cell.gaze_to_robot(0), 0.8) << "ann looks back";
}

TEST(InjectedEvent, WalkInStopsNearTheRobotAndWalkOutLeaves) {
  Cell cell;
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"walk_in","human":"ben","speed":1.2})"), "");
  cell.run(0.5);
  EXPECT_GT(planar(cell.person(1).velocity), 0.5) << "ben walks";
  cell.run(3.0);
  EXPECT_NEAR(planar(cell.person(1).pelvis), 0.9, 0.05) << "ben stops 0.9 m from the base";
  EXPECT_NEAR(cell.person(1).pelvis[0], 0.0, 0.05) << "along the line he stood on";
  EXPECT_NEAR(planar(cell.person(0).pelvis), 1.6, 0.01) << "ann stays";
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"walk_in","human":"ann","target":[1.2,-0.4]})"), "");
  cell.run(2.0);
  EXPECT_NEAR(cell.person(0).pelvis[0], 1.2, 0.05);
  EXPECT_NEAR(cell.person(0).pelvis[1], -0.4, 0.05);
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"walk_out","human":"ann","speed":2.5})"), "");
  cell.run(4.0);
  EXPECT_FALSE(cell.person(0).present) << "ann has left the scene";
  EXPECT_NE(cell.sim.inject_event(R"({"kind":"look_away","human":"ann"})").find("ann has left the scene"),
            std::string::npos);
}

TEST(InjectedEvent, StopHaltsAWalkingPerson) {
  Cell cell;
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"walk_in","human":"ben","speed":1.0})"), "");
  cell.run(0.5);
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"stop","human":"ben"})"), "");
  const double at = planar(cell.person(1).pelvis);
  cell.run(2.0);
  EXPECT_LT(planar(cell.person(1).velocity), 0.05);
  EXPECT_NEAR(planar(cell.person(1).pelvis), at, 0.1) << "ben stays about where he was stopped";
  EXPECT_GT(planar(cell.person(1).pelvis), 1.3) << "and did not walk on to 0.9 m";
}

TEST(InjectedEvent, OfferTakesTheObjectIntoTheHandAndHoldsItOut) {
  Cell cell;
  EXPECT_NE(cell.sim.inject_event(R"({"kind":"offer_object","human":"ann"})").find("ann holds nothing"),
            std::string::npos);
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"offer_object","human":"ann","object":"box2","hand":"left"})"), "");
  cell.run(1.5);
  EXPECT_EQ(cell.sim.holder(cell.object("box2")), "ann/left");
  EXPECT_EQ(cell.person(0).hand_mode[0], HandMode::Offer);
  EXPECT_NE(cell.sim.inject_event(R"({"kind":"offer_object","human":"ben","object":"box2"})").find("box2 is held by ann/left"),
            std::string::npos);
  // Without an object the hand that holds one offers it again.
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"offer_object","human":"ann"})"), "");
  EXPECT_EQ(cell.sim.inject_event(R"({"kind":"take_object","human":"ben","hand":"right"})"), "");
  cell.run(0.1);
  EXPECT_EQ(cell.person(1).hand_mode[1], HandMode::Take);
  EXPECT_NE(cell.sim.inject_event(R"({"kind":"take_object","human":"ann","hand":"left"})").find("left hand holds box2"),
            std::string::npos);
}

TEST(InjectedEvent, BadEventsAreRefusedWithTheReasonAndChangeNothing) {
  Cell cell;
  cell.run(0.2);
  const auto before = cell.person(0).pelvis;
  struct Case {
    const char* event;
    const char* reason;
  };
  const Case cases[] = {
      {"look away", "must be a JSON object"},
      {"[1, 2]", "must be a JSON object"},
      {R"({"human":"ann"})", "needs a string \"kind\""},
      {R"({"kind":"dance","human":"ann"})", "kind \"dance\" is unknown"},
      {R"({"kind":"look_away"})", "name the human (\"human\": one of ann, ben)"},
      {R"({"kind":"look_away","human":"zoe"})", "no human \"zoe\" in scenario inject (humans: ann, ben)"},
      {R"({"kind":"look_away","human":7})", "human must be a string"},
      {R"({"kind":"look_away","human":"ann","yaw":"north"})", "yaw = \"north\""},
      {R"({"kind":"walk_in","human":"ann","sped":1})", "\"sped\" is not a known key (allowed here: kind, human, target, speed)"},
      {R"({"kind":"walk_in","human":"ann","speed":9})", "speed = 9: expected a number in (0, 3] m/s"},
      {R"({"kind":"walk_in","human":"ann","target":[40,0]})", "must lie within 10 m"},
      {R"({"kind":"walk_in","human":"ann","target":"door"})", "target must be [x, y]"},
      {R"({"kind":"offer_object","human":"ann","object":"vase"})", "no object \"vase\""},
      {R"({"kind":"offer_object","human":"ann","hand":"middle","object":"box1"})", "hand = \"middle\""},
  };
  for (const auto& c : cases) {
    const std::string reason = cell.sim.inject_event(c.event);
    EXPECT_NE(reason.find(c.reason), std::string::npos) << c.event << " -> " << reason;
  }
  EXPECT_EQ(cell.events("injected"), 0);
  cell.run(1.0);
  EXPECT_NEAR(cell.person(0).pelvis[0], before[0], 1e-9);
  EXPECT_NEAR(cell.person(0).pelvis[1], before[1], 1e-9);
  EXPECT_EQ(cell.sim.holder(cell.object("box1")), "");
}

}  // namespace
}  // namespace heed::twin

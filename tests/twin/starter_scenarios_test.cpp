// The starter scenarios played with their scripted arm motion reach their outcome:
// the box ends in the basket, in bob's hand, or in the basket after carol's handover.
#include <gtest/gtest.h>

#include <cmath>

#include "heed/core/config.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/simulation.hpp"

namespace heed::twin {
namespace {

struct Played {
  std::vector<std::string> events;
  std::string holder;
  msg::Vec3 box{0, 0, 0};
  double max_joint_travel = 0;
};

Played play(const std::string& name) {
  auto loaded = load_scenario(name);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  static const model::RobotModel robot = model::RobotModel::load_default();
  Simulation sim(robot, *loaded, SimulationOptions::from_config(config::Config::load_default()));
  Played played;
  msg::JointState start;
  sim.fill_joint_state(start);
  while (!sim.time_limit_reached()) {
    sim.step();
    for (const auto& e : sim.events()) played.events.push_back(e.kind + ": " + e.detail);
    sim.clear_events();
    msg::JointState js;
    sim.fill_joint_state(js);
    for (std::size_t i = 0; i < js.position.size(); ++i)
      played.max_joint_travel = std::max(played.max_joint_travel, std::abs(js.position[i] - start.position[i]));
  }
  const int box = sim.physics().object_index("box1");
  played.holder = sim.holder(box);
  played.box = sim.physics().object_pose(box).position;
  return played;
}

std::string joined(const std::vector<std::string>& events) {
  std::string s;
  for (const auto& e : events) s += e + "\n";
  return s;
}

bool in_basket(const msg::Vec3& p) {
  return std::abs(p[0] - 0.35) < 0.11 && std::abs(p[1] - 0.35) < 0.11 && p[2] > 0 && p[2] < 0.1;
}

TEST(StarterScenarios, PickAndPlacePutsTheBoxInTheBasket) {
  const auto played = play("pick-and-place");
  EXPECT_GT(played.max_joint_travel, 0.5);  // the arm visibly moves
  EXPECT_EQ(played.holder, "");
  EXPECT_TRUE(in_basket(played.box)) << played.box[0] << ", " << played.box[1] << ", " << played.box[2] << "\n"
                                     << joined(played.events);
}

TEST(StarterScenarios, PickAndGiveEndsInBobsHand) {
  const auto played = play("pick-and-give");
  EXPECT_EQ(played.holder, "bob/right") << joined(played.events);
}

// carol stands 1.35 m out and holds the box in front of her until the gripper is
// presented within her reach; the script is the controller's own arm motion of this
// scenario (pre-receive pose, retreat, place), so the twin alone plays the handover.
TEST(StarterScenarios, ReceiveAndPlaceTakesFromCarolAndPlaces) {
  const auto played = play("receive-and-place");
  bool closed_on_hers = false, handover = false;
  for (const auto& e : played.events) {
    closed_on_hers = closed_on_hers || e == "grasp: robot closed on box1 held by carol/right";
    handover = handover || (closed_on_hers && e.rfind("handover", 0) == 0);
  }
  EXPECT_TRUE(closed_on_hers) << joined(played.events);
  EXPECT_TRUE(handover) << joined(played.events);
  EXPECT_EQ(played.holder, "");
  EXPECT_TRUE(in_basket(played.box)) << played.box[0] << ", " << played.box[1] << ", " << played.box[2] << "\n"
                                     << joined(played.events);
}

}  // namespace
}  // namespace heed::twin

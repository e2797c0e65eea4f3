// The simulated cell: the arm follows commands and scripts, the gripper grasps,
// lifts and releases, handovers move objects between gripper and hand, and humans
// follow their timeline.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/simulation.hpp"

namespace heed::twin {
namespace {

using json = nlohmann::json;

const model::RobotModel& robot() {
  static const model::RobotModel model = model::RobotModel::load_default();
  return model;
}

SimulationOptions options() { return SimulationOptions::from_config(config::Config::load_default()); }

// A table in front of the robot (top at z = 0) and one box on it.
json base_scenario() {
  return json::parse(R"({
    "name": "unit", "duration_limit_s": 30,
    "scene": {
      "floor_z": -0.72,
      "table": {"top": {"position": [0.55, 0, 0]}, "size": [0.7, 1.2, 0.72]},
      "objects": [{"id": "box1", "shape": "box", "size": [0.05, 0.05, 0.1],
                   "pose": {"position": [0.5, 0.0, 0.05]}, "mass": 0.2}]
    },
    "robot": {"initial_posture": [0, 0.5236, 0, 1.5708, 0, 1.0472, 0]},
    "humans": []
  })");
}

Scenario make(const json& doc) {
  auto r = parse_scenario(doc.dump(), "unit.json");
  EXPECT_TRUE(r.ok()) << r.message();
  return *r;
}

void run(Simulation& sim, double seconds) {
  const auto steps = static_cast<int>(std::lround(seconds / sim.options().physics.step_s));
  for (int i = 0; i < steps; ++i) sim.step();
}

void run_commanded(Simulation& sim, double seconds, const msg::ArmVector& q) {
  msg::JointCommand command;
  command.position = q;
  const auto steps = static_cast<int>(std::lround(seconds / sim.options().physics.step_s));
  for (int i = 0; i < steps; ++i) {
    sim.command_arm(command);
    sim.step();
  }
}

double max_error(const msg::ArmVector& a, const msg::ArmVector& b) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

// Top-down grasp posture above (x, 0, z) of the tcp (from the planar IK of the layout).
msg::ArmVector top_down(double x, double z) {
  const double l1 = 0.40, l2 = 0.39, tool = 0.178, shoulder = 0.31;
  const double dr = x, dz = z + tool - shoulder;
  const double c4 = (dr * dr + dz * dz - l1 * l1 - l2 * l2) / (2 * l1 * l2);
  const double a4 = std::acos(c4);
  const double a2 = std::atan2(dr, dz) - std::atan2(l2 * std::sin(a4), l1 + l2 * std::cos(a4));
  return {0, a2, 0, a4, 0, M_PI - a2 - a4, 0};
}

TEST(Simulation, ArmTracksJointCommand) {
  Simulation sim(robot(), make(base_scenario()), options());
  const msg::ArmVector target{0.4, 0.3, -0.2, 1.2, 0.3, 0.8, -0.5};
  run_commanded(sim, 3.0, target);
  msg::JointState js;
  sim.fill_joint_state(js);
  EXPECT_LT(max_error(js.position, target), 0.01);
  EXPECT_EQ(sim.arm_source(), ArmSource::Controller);
  for (double v : js.velocity) EXPECT_LT(std::abs(v), 0.05);
}

TEST(Simulation, ArmHoldsWhenCommandsStop) {
  Simulation sim(robot(), make(base_scenario()), options());
  run_commanded(sim, 2.0, {0.3, 0.4, 0, 1.3, 0, 0.9, 0});
  msg::JointState before;
  sim.fill_joint_state(before);
  run(sim, 1.0);  // no commands: after the timeout the arm holds where it is
  msg::JointState after;
  sim.fill_joint_state(after);
  EXPECT_EQ(sim.arm_source(), ArmSource::Hold);
  EXPECT_LT(max_error(before.position, after.position), 0.01);
}

TEST(Simulation, ScriptedTrajectoryMovesJointState) {
  auto doc = base_scenario();
  doc["robot"]["script"] = {{"trajectory", {{{"t", 0.0}, {"q", {0, 0.5236, 0, 1.5708, 0, 1.0472, 0}}},
                                            {{"t", 2.0}, {"q", {0.8, 0.3, 0, 1.2, 0, 1.0, 0}}}}}};
  Simulation sim(robot(), make(doc), options());
  run(sim, 1.0);
  msg::JointState mid;
  sim.fill_joint_state(mid);
  EXPECT_EQ(sim.arm_source(), ArmSource::Script);
  EXPECT_GT(mid.position[0], 0.2);
  EXPECT_LT(mid.position[0], 0.6);
  run(sim, 2.0);
  msg::JointState end;
  sim.fill_joint_state(end);
  EXPECT_NEAR(end.position[0], 0.8, 0.01);
  EXPECT_NEAR(end.position[3], 1.2, 0.01);
}

TEST(Simulation, GripperGraspsLiftsAndReleasesBox) {
  Simulation sim(robot(), make(base_scenario()), options());
  run_commanded(sim, 1.5, top_down(0.5, 0.20));
  run_commanded(sim, 1.5, top_down(0.5, 0.07));
  const double tcp_z = sim.physics().tcp_pose().position[2];
  EXPECT_NEAR(tcp_z, 0.07, 0.01);
  sim.command_gripper(msg::GripperAction::Close);
  run_commanded(sim, 0.8, top_down(0.5, 0.07));
  msg::JointState js;
  sim.fill_joint_state(js);
  ASSERT_TRUE(js.gripper_holding) << "opening " << js.gripper_opening;
  EXPECT_EQ(js.held_object, "box1");
  EXPECT_NEAR(js.gripper_opening, 0.05, 0.01);
  ASSERT_FALSE(sim.events().empty());
  EXPECT_EQ(sim.events().back().kind, "grasp");

  const double z0 = sim.physics().object_pose(0).position[2];
  run_commanded(sim, 2.0, top_down(0.5, 0.30));
  const double z1 = sim.physics().object_pose(0).position[2];
  const double lift = sim.physics().tcp_pose().position[2] - tcp_z;
  EXPECT_GT(z1 - z0, 0.18);
  EXPECT_NEAR(z1 - z0, lift, 0.02);  // the box rises with the tcp
  EXPECT_EQ(sim.holder(0), "robot");

  sim.command_gripper(msg::GripperAction::Open);
  run_commanded(sim, 1.0, top_down(0.5, 0.30));
  sim.fill_joint_state(js);
  EXPECT_FALSE(js.gripper_holding);
  EXPECT_EQ(sim.holder(0), "");
  EXPECT_NEAR(sim.physics().object_pose(0).position[2], 0.05, 0.02);  // fell back to the table
  EXPECT_EQ(sim.events().back().kind, "release");
}

// A box held in the gripper, the arm held still with its wrist bent to the limit: the
// arm stays still. The grasp is the constraint alone; had the fingers' squeeze been
// solved against it as well, the two would push inside the one multibody (measured
// before: joints moving at 0.04-0.07 rad/s here, and in a generated cell a wrist
// shaken 9 mrad past its limit).
TEST(Simulation, HeldBoxAndArmStayStill) {
  auto doc = base_scenario();
  doc["scene"]["objects"][0]["pose"]["yaw"] = 0.6;  // the fingers close on its edges
  Simulation sim(robot(), make(doc), options());
  run_commanded(sim, 1.5, top_down(0.5, 0.20));
  run_commanded(sim, 1.5, top_down(0.5, 0.07));
  sim.command_gripper(msg::GripperAction::Close);
  run_commanded(sim, 0.8, top_down(0.5, 0.07));
  msg::ArmVector q = top_down(0.5, 0.30);
  run_commanded(sim, 2.0, q);
  q[5] = robot().upper_limits()[5];
  run_commanded(sim, 1.5, q);
  ASSERT_EQ(sim.holder(0), "robot");
  const double opening = sim.physics().gripper_opening();
  double fastest = 0;
  for (int i = 0; i < 3000; ++i) {
    msg::JointCommand command;
    command.position = q;
    sim.command_arm(command);
    sim.step();
    for (const double v : sim.physics().joint_velocities()) fastest = std::max(fastest, std::abs(v));
  }
  EXPECT_LT(fastest, 0.005);
  EXPECT_LT(sim.physics().joint_positions()[5], robot().upper_limits()[5] + 0.001);
  EXPECT_NEAR(sim.physics().gripper_opening(), opening, 0.0005);  // the fingers hold where they closed
  EXPECT_EQ(sim.holder(0), "robot");
}

TEST(Simulation, ClosingOnNothingGraspsNothing) {
  Simulation sim(robot(), make(base_scenario()), options());
  run_commanded(sim, 1.5, top_down(0.4, 0.25));
  sim.command_gripper(msg::GripperAction::Close);
  run_commanded(sim, 1.0, top_down(0.4, 0.25));
  msg::JointState js;
  sim.fill_joint_state(js);
  EXPECT_FALSE(js.gripper_holding);
  EXPECT_LT(js.gripper_opening, 0.005);
}

json human_scenario() {
  auto doc = base_scenario();
  doc["humans"] = json::parse(R"([{"id": "bob", "start": {"position": [3.0, 0.0], "yaw": 3.14159},
      "timeline": [{"t": 0.5, "action": "walk_to", "target": [1.0, 0.0], "speed": 1.0}]}])");
  return doc;
}

TEST(Simulation, HumanWalksToTargetAtGivenSpeed) {
  Simulation sim(robot(), make(human_scenario()), options());
  run(sim, 1.5);  // walking for 1 s at 1 m/s
  EXPECT_NEAR(sim.human(0).state().pelvis[0], 2.0, 0.01);
  EXPECT_NEAR(sim.human(0).state().velocity[0], -1.0, 0.01);
  run(sim, 1.0);
  EXPECT_NEAR(sim.human(0).state().pelvis[0], 1.0, 0.01);
  run(sim, 0.1);
  EXPECT_NEAR(sim.human(0).state().pelvis[0], 1.0, 1e-9);
  EXPECT_NEAR(sim.human(0).state().velocity[0], 0.0, 1e-9);
  msg::WorldTruth truth;
  sim.fill_world_truth(truth);
  ASSERT_EQ(truth.humans.size(), 1u);
  EXPECT_EQ(truth.humans[0].id, "bob");
  EXPECT_EQ(truth.humans[0].joints.size(), static_cast<std::size_t>(kHumanJointCount));
  EXPECT_NEAR(truth.humans[0].pelvis.position[2], -0.72 + model::HumanModel().pelvis_height(), 1e-9);
  EXPECT_EQ(truth.humans[0].joints[0].name, "pelvis");
}

TEST(Simulation, HumanLooksAwayAndLeaves) {
  auto doc = human_scenario();
  doc["humans"][0]["timeline"] = json::parse(R"([
      {"t": 0.0, "action": "look_at", "target": "robot"},
      {"t": 0.5, "action": "look_away"},
      {"t": 1.0, "action": "leave", "target": [5.0, 0.0], "speed": 2.0}])");
  Simulation sim(robot(), make(doc), options());
  run(sim, 0.2);
  EXPECT_LT(sim.human(0).state().gaze[0], -0.5);  // toward the robot at the origin
  run(sim, 0.5);
  EXPECT_GT(sim.human(0).state().gaze[0], 0.9);  // away from it
  run(sim, 2.0);
  EXPECT_FALSE(sim.human(0).state().present);
  msg::WorldTruth truth;
  sim.fill_world_truth(truth);
  EXPECT_TRUE(truth.humans.empty());
}

TEST(Simulation, HandoverFromGripperToHand) {
  auto doc = human_scenario();
  doc["humans"][0]["timeline"] = json::parse(R"([
      {"t": 0.0, "action": "walk_to", "target": [1.0, 0.0], "speed": 1.5},
      {"t": 0.0, "action": "look_at", "target": "robot"},
      {"t": 3.0, "action": "take", "hand": "right"}])");
  Simulation sim(robot(), make(doc), options());
  run_commanded(sim, 1.5, top_down(0.5, 0.20));
  run_commanded(sim, 1.5, top_down(0.5, 0.07));
  sim.command_gripper(msg::GripperAction::Close);
  run_commanded(sim, 0.8, top_down(0.5, 0.07));
  ASSERT_EQ(sim.holder(0), "robot");
  run_commanded(sim, 2.5, top_down(0.62, 0.35));  // hold it out toward the human
  const auto& state = sim.human(0).state();
  const auto box = sim.physics().object_pose(0).position;
  const auto hand = state.hand[1];
  const double gap = std::hypot(std::hypot(box[0] - hand[0], box[1] - hand[1]), box[2] - hand[2]);
  EXPECT_LT(gap, 0.08) << "hand " << hand[0] << "," << hand[1] << "," << hand[2];
  sim.command_gripper(msg::GripperAction::Open);
  run_commanded(sim, 0.5, top_down(0.62, 0.35));
  EXPECT_EQ(sim.holder(0), "bob/right");
  EXPECT_EQ(sim.human(0).holding(Hand::Right), "box1");
  bool handover = false;
  for (const auto& e : sim.events()) handover = handover || e.kind == "handover";
  EXPECT_TRUE(handover);
  // The object goes with the hand, not down to the table.
  run_commanded(sim, 1.0, top_down(0.45, 0.30));
  EXPECT_GT(sim.physics().object_pose(0).position[2], 0.15);
}

TEST(Simulation, HandoverFromHandToGripper) {
  auto doc = human_scenario();
  doc["scene"]["objects"][0]["pose"]["position"] = {0.3, 0.5, 0.05};
  doc["humans"][0]["timeline"] = json::parse(R"([
      {"t": 0.0, "action": "hold", "hand": "right", "object": "box1"},
      {"t": 0.0, "action": "walk_to", "target": [1.0, 0.0], "speed": 1.5},
      {"t": 1.5, "action": "offer", "hand": "right", "object": "box1", "let_go_after_s": 0.3}])");
  Simulation sim(robot(), make(doc), options());
  run(sim, 3.0);
  EXPECT_EQ(sim.holder(0), "bob/right");
  const auto box = sim.physics().object_pose(0).position;
  // Reach the offered box from above and close.
  const double reach_x = std::hypot(box[0], box[1]);
  msg::ArmVector above = top_down(reach_x, box[2] + 0.12), at = top_down(reach_x, box[2] + 0.02);
  above[0] = at[0] = std::atan2(box[1], box[0]);
  above[6] = at[6] = above[0];
  sim.command_gripper(msg::GripperAction::Open);
  run_commanded(sim, 1.5, above);
  run_commanded(sim, 1.0, at);
  sim.command_gripper(msg::GripperAction::Close);
  run_commanded(sim, 1.0, at);
  EXPECT_EQ(sim.holder(0), "robot");
  bool handover = false;
  for (const auto& e : sim.events()) handover = handover || e.kind == "handover";
  EXPECT_TRUE(handover);
  run_commanded(sim, 1.5, above);
  EXPECT_NEAR(sim.physics().object_pose(0).position[2], box[2] + 0.10, 0.03);

  // Held still, the wrist bent to its limit, the arm and the object in the gripper stay
  // still: the grasp is the constraint alone, the fingers do not squeeze against it
  // (they did, and shook the wrist past its limit at up to 15 rad/s).
  msg::JointCommand command;
  command.position = above;
  command.position[5] = robot().upper_limits()[5];
  run_commanded(sim, 1.5, command.position);
  const double opening = sim.physics().gripper_opening();
  double fastest = 0, moved = 0;
  const auto start = sim.physics().object_pose(0).position;
  for (int i = 0; i < 2000; ++i) {
    sim.command_arm(command);
    sim.step();
    for (const double v : sim.physics().joint_velocities()) fastest = std::max(fastest, std::abs(v));
    const auto p = sim.physics().object_pose(0).position;
    moved = std::max(moved, std::hypot(p[0] - start[0], p[1] - start[1], p[2] - start[2]));
  }
  EXPECT_LT(fastest, 0.01);
  EXPECT_LT(moved, 0.001);
  EXPECT_LT(sim.physics().joint_positions()[5], robot().upper_limits()[5] + 0.001);
  EXPECT_NEAR(sim.physics().gripper_opening(), opening, 0.0005);
  EXPECT_EQ(sim.holder(0), "robot");
}

}  // namespace
}  // namespace heed::twin

// Shared test scenes for the planner tests and benchmark: a table in front of the arm,
// objects on it, a wall between the start and the goal, a human beside the table.
#pragma once

#include <vector>

#include "heed/core/kinematics.hpp"
#include "heed/planner/scene.hpp"

namespace heed::planner::testing {

inline Solid box(const char* id, Eigen::Vector3d centre, Eigen::Vector3d size) {
  Solid s;
  s.id = id;
  s.shape = SolidShape::Box;
  s.size = size;
  s.pose = Eigen::Isometry3d::Identity();
  s.pose.translation() = centre;
  return s;
}

// A human standing at (x, y) facing the robot base.
inline HumanModel standing_human(double x, double y) {
  msg::HumanFacts facts;
  facts.id = "h1";
  facts.pelvis = {x, y, 1.0};
  const Eigen::Vector3d gaze = Eigen::Vector3d(-x, -y, -0.6).normalized();
  facts.gaze = {gaze.x(), gaze.y(), gaze.z()};
  facts.hands[0].position = {x - 0.15, y + 0.25, 0.8};
  facts.hands[1].position = {x - 0.15, y - 0.25, 0.8};
  return human_from_facts(facts);
}

// The table top is at z = 0 (the arm stands on it at the origin), 1.2 × 1.6 m.
inline PlanningScene default_scene(bool with_human, bool with_wall, bool cluttered = false) {
  PlanningScene scene;
  scene.fixtures.push_back(box("table", {0.4, 0.0, -0.4}, {1.2, 1.6, 0.8}));
  if (with_wall) scene.fixtures.push_back(box("wall", {0.5, 0.0, 0.35}, {0.3, 0.04, 0.7}));
  scene.objects.push_back(box("cup", {0.5, 0.35, 0.06}, {0.06, 0.06, 0.12}));
  if (cluttered) {
    scene.objects.push_back(box("b1", {0.45, -0.3, 0.1}, {0.1, 0.1, 0.2}));
    scene.objects.push_back(box("b2", {0.3, 0.45, 0.1}, {0.1, 0.1, 0.2}));
    scene.objects.push_back(box("b3", {0.65, 0.15, 0.08}, {0.08, 0.08, 0.16}));
    scene.objects.push_back(box("b4", {0.6, -0.45, 0.12}, {0.08, 0.08, 0.24}));
  }
  if (with_human) scene.humans.push_back(standing_human(1.2, 0.5));
  return scene;
}

// Start and goal on either side of the wall: tool down, left and right of the base.
inline model::JointVector side_posture(const model::ArmKinematics& kin, double a1) {
  model::JointVector q = kin.rest_posture();
  q[0] = a1;
  return q;
}

}  // namespace heed::planner::testing

// What the planner plans against: the fixtures (table, basket), the objects, the humans
// (body capsules for collision; head and gaze for the cost of Eq. 19) and the object
// the robot holds. Plain data in the world frame, built from messages by
// scene_from_messages() or by hand in tests and benchmarks.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "heed/core/geometry.hpp"
#include "heed/core/messages.hpp"

namespace heed::planner {

enum class SolidShape { Box, Cylinder, Sphere };

// A rigid solid: box = full extents; cylinder = (radius, radius, height) along local z;
// sphere = (radius, radius, radius). `pose` places its centre in the world.
struct Solid {
  std::string id;
  SolidShape shape = SolidShape::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.1);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

struct HumanModel {
  std::string id;
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
  Eigen::Vector3d head = Eigen::Vector3d(0, 0, 1.7);   // eyes
  Eigen::Vector3d feet = Eigen::Vector3d::Zero();
  Eigen::Vector3d gaze = Eigen::Vector3d::UnitX();
  std::vector<geometry::Capsule> body;                 // collision geometry
  msg::HumanFacts facts;                               // what it was built from (costmaps)
};

// The held object: `in_tcp` places its centre in the tcp frame.
struct HeldSolid {
  Solid solid;
  Eigen::Isometry3d in_tcp = Eigen::Isometry3d::Identity();
};

struct PlanningScene {
  std::vector<Solid> fixtures;   // table, basket walls, walls
  std::vector<Solid> objects;    // on the table
  std::vector<HumanModel> humans;
  std::optional<HeldSolid> held;
  std::string ignored_object;    // the object being grasped (the fingers touch it)
  // Where objects may be put: containers (a basket's outer box; its walls and floor
  // are among `fixtures`) and supports (a table's box). For place poses only; the
  // collision geometry is `fixtures`.
  std::vector<Solid> containers;
  std::vector<Solid> supports;
};

// Body capsules of a human reduced to the facts a PlanRequest carries (pelvis, gaze,
// hands): a torso-and-legs capsule from the floor to the shoulders, a head sphere and
// a capsule from each shoulder to its hand. The eyes are 0.65 m above the pelvis.
HumanModel human_from_facts(const msg::HumanFacts& facts);

// Boxes and cylinders of the objects, as perceived; a table fixture as a box; a basket
// as five thin boxes (floor and walls) so that the inside stays free.
Solid solid_from_object(const msg::ObjectFacts& object);
std::vector<Solid> solids_from_fixture(const msg::FixtureFacts& fixture);

// The fixture's solids into scene.fixtures, and a basket's outer box into
// scene.containers, a table's into scene.supports.
void add_fixture(PlanningScene& scene, const msg::FixtureFacts& fixture);

}  // namespace heed::planner

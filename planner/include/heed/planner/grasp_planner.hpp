// Grasp planning (SPEC §5, the paper's §2.3.1): a grasp list per object shape that
// does not bias how the object may be taken, filtered by IK and collision and
// ranked by clearance, so that a cluttered table yields a different grasp than a
// free one (the paper's Fig. 7).
//
// Candidates. Box: each of the 6 faces × 4 rolls about the approach axis (the
// fingers close across one of the face's two extents). Cylinder: side grasps from
// `side_directions` directions around the axis (fingers across the diameter) and top
// grasps along the axis × `top_rolls` rolls. The tcp convention: its z axis is the
// approach direction (toward the object), its y axis the closing direction of the
// fingers. A candidate is dropped when the object is wider than the gripper's
// opening across the fingers.
//
// A side grasp holds the object near its top (top_margin below it), so the hand stays
// clear of the table.
//
// Filters. The grasp pose and the pre-grasp pose (backed off along the approach by
// pregrasp_distance) must have an IK solution within the joint limits, the grasp
// configuration must be collision-free with every obstacle but the object itself,
// and the pre-grasp configuration collision-free with the object too.
//
// Ranking. By clearance of the grasp configuration (distance to the nearest obstacle,
// the object excluded), largest first. For a handover (a receiving human given), only
// grasps that approach from the side away from the human are kept, so the face toward
// the human's hand stays free; they are ranked by how squarely they do so, then by
// clearance.
#pragma once

#include <string>
#include <vector>

#include "heed/core/kinematics.hpp"
#include "heed/planner/scene.hpp"

namespace heed::planner {

struct GraspPlannerOptions {
  double max_opening = 0.08;        // m, twin.gripper.max_opening_m
  double grasp_depth = 0.03;        // m: how far the tcp goes past the face toward the centre
  double pregrasp_distance = 0.10;  // m, backed off along the approach
  double top_margin = 0.02;         // m: a side grasp holds the object this far below its top
  int side_directions = 8;          // cylinder side grasps around the axis
  int top_rolls = 4;                // cylinder top grasps
  double collision_margin = 0.01;   // m
};

struct Grasp {
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();       // grasp pose, world
  Eigen::Isometry3d pregrasp = Eigen::Isometry3d::Identity();
  model::JointVector q = model::JointVector::Zero();          // IK of tcp
  model::JointVector q_pregrasp = model::JointVector::Zero();
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();        // world, toward the object
  double clearance = 0.0;                                      // m
  double opening = 0.0;                                        // m, object width across the fingers
  std::string kind;                                            // "box face", "cylinder side", "cylinder top"
};

// Place poses in a container (the basket: `container` is its outer box, walls and
// floor wall_thickness thick). The held object keeps its present tilt (its pose in the
// world at `seed`) and is turned about the vertical by one of `yaws` angles; its
// centre goes on a grid (grid_step) over the floor, its bounding sphere clear of the
// walls by wall_margin, its lowest point drop_height above the floor. Filtered by IK
// of the release tcp pose and of the pre-place pose (approach_height above it), and by
// collision with the object held; ranked by clearance (the object included), largest
// first (ties: nearer the centre of the floor).
struct PlaceOptions {
  double wall_thickness = 0.01;  // m, as solids_from_fixture builds the basket
  double wall_margin = 0.01;     // m
  double drop_height = 0.02;     // m
  double grid_step = 0.04;       // m
  int yaws = 4;
  double approach_height = 0.10; // m
  double collision_margin = 0.01;
};

struct PlacePose {
  Eigen::Isometry3d object = Eigen::Isometry3d::Identity();    // the object's centre at release
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d pre_place = Eigen::Isometry3d::Identity();
  model::JointVector q = model::JointVector::Zero();
  model::JointVector q_pre_place = model::JointVector::Zero();
  double clearance = 0.0;
};

// The unfiltered list, in the world frame (for tests: it must not bias the result).
std::vector<Grasp> grasp_candidates(const Solid& object, const GraspPlannerOptions& options);

class GraspPlanner {
 public:
  GraspPlanner(const model::RobotModel& model, const model::ArmKinematics& kinematics,
               GraspPlannerOptions options = {});
  ~GraspPlanner();

  // Feasible grasps of `object` in `scene` (the object itself may be listed there),
  // best first. `seed` starts the IK. With `receiver`, handover grasps for that human.
  std::vector<Grasp> plan(const Solid& object, const PlanningScene& scene,
                          const model::JointVector& seed, const HumanModel* receiver = nullptr);

  // Place poses of `held` in `container` (see PlaceOptions); `scene` holds the
  // container's walls (solids_from_fixture) and whatever else is around.
  std::vector<PlacePose> place(const Solid& container, const HeldSolid& held, const PlanningScene& scene,
                               const model::JointVector& seed, const PlaceOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::planner

// Grasp planning (SPEC §5, the paper's §2.3.1): a grasp list per object shape that
// does not bias how the object may be taken, filtered by IK and collision and
// ranked by clearance, so that a cluttered table yields a different grasp than a
// free one (the paper's Fig. 7).
//
// Candidates, from the object's shape, size and pose (its yaw included). Box: each
// of the 6 faces × 4 rolls about the approach axis (the fingers close across one of
// the face's two extents): the top grasps about both horizontal face axes and the
// side grasps of an upright box are among them. Cylinder: side grasps from
// `side_directions` directions around the axis (fingers across the diameter) and top
// grasps along the axis × `top_rolls` rolls. The tcp convention: its z axis is the
// approach direction (toward the object), its y axis the closing direction of the
// fingers. A candidate is dropped when the object, plus opening_margin, is wider than
// the gripper's opening across the fingers.
//
// The tcp goes grasp_depth past the face it approaches (at most to the centre). A side
// grasp holds the object near its top (top_margin below it), so the hand stays clear
// of the table. A grasp whose configuration collides (a flat box: the fingertips reach
// the table) is backed off along its approach in depth_step steps down to min_depth
// past the face (negative: the tcp short of the face, the fingertips beyond it still
// around the object).
//
// Filters. The grasp pose and the pre-grasp pose (backed off along the approach by
// pregrasp_distance) must have an IK solution within the joint limits, the grasp
// configuration must be collision-free with every obstacle but the object itself,
// and the pre-grasp configuration collision-free with the object too. With a
// NextPose, a grasp is kept only if the object held with it can be put there: a place
// pose in the container, or the handover point, with a collision-free IK (the paper's
// "initial and final position accessibility").
//
// Ranking. By clearance of the grasp configuration (distance to the nearest obstacle,
// the object excluded), largest first: a cluttered table gives another grasp than a
// free one. With a receiving human, the grasps that leave the object's face toward
// the human free for their hand come first (neither the fingers on that face nor the
// palm over it: free_face_score ≥ free_face_min), each group by clearance.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "heed/core/kinematics.hpp"
#include "heed/planner/scene.hpp"

namespace heed::config {
class Config;
}

namespace heed::planner {

struct GraspPlannerOptions {
  double max_opening = 0.08;        // m, twin.gripper.max_opening_m
  double opening_margin = 0.0;      // m, planner.grasp.opening_margin_m: room left beside the object
  double grasp_depth = 0.03;        // m, task.grasp_depth_m: how far the tcp goes past the face
  double min_depth = -0.01;         // m, planner.grasp.min_depth_m: the least a backed-off grasp keeps (< 0: short of the face)
  double depth_step = 0.005;        // m, planner.grasp.depth_step_m
  double pregrasp_distance = 0.10;  // m, task.pick.pre_grasp_height_m: backed off along the approach
  double top_margin = 0.02;         // m, planner.grasp.side_top_margin_m: a side grasp this far below the top
  int side_directions = 8;          // planner.grasp.cylinder_sides: cylinder side grasps around the axis
  int top_rolls = 4;                // planner.grasp.cylinder_top_rolls: cylinder top grasps
  double free_face_min = 0.5;       // planner.grasp.free_face_min: a face left free for a human's hand
  double collision_margin = 0.01;   // m, planner.collision_margin_m

  static GraspPlannerOptions from_config(const config::Config& config);
};

struct Grasp {
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();       // grasp pose, world
  Eigen::Isometry3d pregrasp = Eigen::Isometry3d::Identity();
  model::JointVector q = model::JointVector::Zero();          // IK of tcp
  model::JointVector q_pregrasp = model::JointVector::Zero();
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();        // world, toward the object
  double clearance = 0.0;                                      // m
  double opening = 0.0;                                        // m, object width across the fingers
  double depth = 0.0;                                          // m, tcp past the approached face
  double free_face = 0.0;                                      // free_face_score toward the receiver (0 without)
  std::string kind;                                            // "box face", "cylinder side", "cylinder top"
};

// How free the object's face toward `to_human` (unit, horizontal) stays with grasp g:
// 1 − max(|closing · h|, max(0, −approach · h)); 1 when neither the fingers touch
// that face nor the palm covers it, 0 when they do squarely.
double free_face_score(const Grasp& g, const Eigen::Vector3d& to_human);

// Place poses in a container (the basket: `container` is its outer box, walls and
// floor wall_thickness thick). The held object keeps its present tilt (its pose in the
// world at `seed`) and is turned about the vertical by one of `yaws` angles; its
// centre goes on a grid (grid_step) over the floor, its bounding sphere clear of the
// walls by wall_margin, its lowest point drop_height above the floor. Filtered by IK
// of the release tcp pose and of the pre-place pose (approach_height above it), and by
// collision with the object held; ranked by clearance (the object included), largest
// first (ties: nearer the centre of the floor).
//
// What is already in the container raises the floor: where the held object's
// footprint (its bounding circle) meets a contained object's, its lowest point goes
// drop_height above that object's top instead.
//
// place_on() is the same on a support's top face (the table) when no container can
// take the object: a grid of table_step over the top within `reach` of the robot's
// base, the object's present yaw kept and turned by the `yaws` angles, ranked by
// clearance and then by nearness to `near` (the place target).
struct PlaceOptions {
  double wall_thickness = 0.01;  // m, as solids_from_fixture builds the basket
  double wall_margin = 0.02;     // m, planner.place.wall_margin_m
  double drop_height = 0.03;     // m, planner.place.drop_m
  double grid_step = 0.04;       // m, planner.place.grid_step_m
  int yaws = 4;                  // planner.place.yaws
  double approach_height = 0.10; // m, task.place.above_m
  double clearance_band = 0.005; // m, planner.place.clearance_band_m: clearances this close rank as equal
  double table_step = 0.06;      // m, planner.place.table_step_m
  double reach = 0.793;          // m, robot.reach_m: table positions within this of the base
  double collision_margin = 0.01;  // m, planner.collision_margin_m
  int max_results = 0;           // stop after this many feasible poses (0: all, ranked)

  static PlaceOptions from_config(const config::Config& config);
};

// Where a grasped object goes next (GraspPlanner::plan keeps only the grasps that
// can put it there): into `container` or, when it cannot take the object, onto
// `support` (near the container); or presented with its centre at `handover`.
struct NextPose {
  std::optional<Solid> container;
  std::optional<Solid> support;
  std::optional<Eigen::Vector3d> handover;
  PlaceOptions place;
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
  // best first. `seed` starts the IK. With `receiver`, grasps that leave a face free
  // for that human first. With `next`, only grasps that can put the object there.
  std::vector<Grasp> plan(const Solid& object, const PlanningScene& scene,
                          const model::JointVector& seed, const HumanModel* receiver = nullptr,
                          const NextPose* next = nullptr);

  // Place poses of `held` in `container` (see PlaceOptions); `scene` holds the
  // container's walls (solids_from_fixture) and whatever else is around, its
  // contents among scene.objects.
  std::vector<PlacePose> place(const Solid& container, const HeldSolid& held, const PlanningScene& scene,
                               const model::JointVector& seed, const PlaceOptions& options = {});

  // Place poses of `held` on the top face of `support` (the table), clear of what
  // stands there, nearest `near` first among equal clearances.
  std::vector<PlacePose> place_on(const Solid& support, const HeldSolid& held, const PlanningScene& scene,
                                  const model::JointVector& seed, const Eigen::Vector3d& near,
                                  const PlaceOptions& options = {});

  const GraspPlannerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::planner

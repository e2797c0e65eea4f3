// Path planning for the arm (SPEC §5, the paper's §2.3.2).
//
// With a cost function and a human in the interaction space, the path is planned in
// cost space with OMPL's T-RRT family (BiTRRT by default: the bidirectional T-RRT;
// see PathPlannerOptions::cost_planner) over the configuration cost of Eq. 19;
// otherwise with OMPL's cost-free RRTConnect (after trying the straight segment).
// Collisions are checked with CollisionChecker (FCL). The raw path is then smoothed:
// random shortcuts, then random perturbations of points on the path (the paper's
// variant of [30]); both keep a change only when it is collision-free and lowers the
// path cost (length plus, in cost space, the integral of the configuration cost).
//
// A start in collision (the arm left touching an object, or a person come to it) is
// left along the way out of contact, never by a jump: from the start, steps of at most
// planner.escape.step_rad (max-norm) down the penetration's gradient, each step
// reducing the penetration (CollisionChecker::penetration), until the arm is free;
// then the path is planned from there and the way out is its first part
// (PathResult::escape). No such way within planner.escape.max_steps: StartInCollision.
//
// Goals: one configuration or several (any of them: a grasp set), or a tcp pose
// (solved by IK from several seeds into a goal set). Every outcome is a PathResult
// status (NoIk, StartInCollision, GoalInCollision, Timeout, Cancelled,
// InvalidRequest), never an exception; planning stops at the time budget or when the
// cancel flag is raised.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/kinematics.hpp"
#include "heed/core/messages.hpp"
#include "heed/planner/collision.hpp"
#include "heed/planner/human_cost.hpp"
#include "heed/planner/scene.hpp"

namespace heed::config { class Config; }

namespace heed::planner {

enum class CostPlanner { TRRT, BiTRRT };
// What shortens the raw path: heed's cost-aware smoother (shortcuts, then
// perturbations), OMPL's PathSimplifier::simplifyMax (cost-blind), or nothing.
enum class Smoother { Heed, Ompl, None };

struct PathPlannerOptions {
  double timeout_s = 2.0;                // planner.timeout_s
  double range = 0.3;                    // planner.trrt.range: tree extension step, rad
  double temperature = 1e-3;             // planner.trrt.temperature: initial T-RRT temperature
  CostPlanner cost_planner = CostPlanner::BiTRRT;
  // T-RRT's minimum-expansion control: an extension shorter than the frontier
  // threshold (rad) refines explored space and is allowed only up to this ratio of
  // frontier extensions. OMPL's defaults (1 % of the space extent, 0.1) reject the
  // short last step that joins BiTRRT's two trees, so it rarely connects.
  double frontier_threshold = 0.01;
  double frontier_node_ratio = 1.0;
  double goal_bias = 0.1;                // TRRT only
  double collision_step = 0.02;          // rad (max-norm) between checked states on a segment
  // The tree's motions are checked this coarsely while planning; the solution is then
  // checked at collision_step and, if it fails there, planned again at collision_step.
  double planning_step = 0.06;
  double collision_margin = 0.01;        // planner.collision_margin_m
  // Added to the margin while planning: states are checked every collision_step, and
  // a point of the arm (at most ~1 m from the axes) moves up to collision_step metres
  // between two checks, so half of that keeps the margin between them too.
  double discretisation_pad = 0.01;      // m
  double interaction_distance = 3.0;     // a human nearer than this (horizontal) switches cost on
  double length_weight = 1.0;            // path cost = ∫ (length_weight + cost(q)) ds
  int shortcut_iterations = 200;         // planner.smoothing.shortcut_iterations
  int perturbation_iterations = 200;     // planner.smoothing.perturbation_iterations
  // Shortcuts between points inside segments (after the via-point shortcuts): they cut
  // the corners that via-point shortcuts cannot.
  int corner_cut_iterations = 100;
  double perturbation_radius = 0.3;      // rad: largest move of a perturbed point
  // In cost space the smoother keeps every new segment at least this share of the raw
  // path's least human clearance (at its via points) from the humans; 0: no such test.
  double smoothing_clearance_kept = 0.95;
  int ik_attempts = 12;                  // seeds tried for a pose goal
  unsigned seed = 1;                     // smoothing and IK seeds
  HumanCostWeights cost_weights;         // planner.cost.*, costmap.distance.*
  Smoother smoother = Smoother::Heed;
  // Reference configuration for benchmarks: the OMPL planner with its own default
  // parameters (range, temperature, frontier control, goal bias) and its own discrete
  // motion validator, instead of the settings above.
  bool ompl_defaults = false;
  double escape_step = 0.02;             // planner.escape.step_rad
  int escape_max_steps = 100;            // planner.escape.max_steps

  static PathPlannerOptions from_config(const config::Config& config);
};

struct PathQuery {
  model::JointVector start = model::JointVector::Zero();
  std::vector<model::JointVector> goals;     // any of them; empty → goal_pose
  std::optional<Eigen::Isometry3d> goal_pose;  // tcp pose
  bool use_cost = true;                      // plan in cost space when a human is near
  std::optional<double> timeout_s;           // overrides options.timeout_s
};

struct PathResult {
  msg::PlanStatus status = msg::PlanStatus::Ok;
  std::string reason;                         // "" when Ok
  std::vector<model::JointVector> path;       // smoothed via points, start first
  std::vector<model::JointVector> raw_path;   // as the planner returned it
  double planning_time_s = 0.0;               // whole call, smoothing included
  double smoothing_time_s = 0.0;              // of which smoothing
  double raw_cost = 0.0;                      // path cost before and after smoothing
  double cost = 0.0;
  bool cost_space = false;                    // T-RRT family used
  std::string planner;                        // "straight", "RRTConnect", "BiTRRT", "TRRT"
  int goal_index = -1;                        // which goal the path reaches
  int replans = 0;                            // coarse solutions that failed the fine check
  // The start collided: path[0 .. escape] is the way out (penetration falling at every
  // point, path[escape] free), the rest planned from there. 0: the start was free.
  int escape = 0;
  double start_penetration = 0.0;             // CollisionChecker::penetration of the start
};

class PathPlanner {
 public:
  PathPlanner(const model::RobotModel& model, const model::ArmKinematics& kinematics,
              PathPlannerOptions options);
  ~PathPlanner();
  PathPlanner(PathPlanner&&) noexcept;
  PathPlanner& operator=(PathPlanner&&) noexcept;

  // The scene (and its humans, for the cost of Eq. 19 and the interaction test).
  void set_scene(const PlanningScene& scene);
  // Replaces the default cost (HumanAwareCost over the scene's humans).
  void set_cost(ConfigurationCostFn cost);
  // Eq. 19 from perception's costmaps (CostmapCost, the human reach grids included)
  // instead of HumanAwareCost; null goes back to it. set_cost() still takes precedence.
  void set_costmaps(std::shared_ptr<const perception::Costmaps> costmaps);
  bool uses_costmaps() const;

  [[nodiscard]] PathResult plan(const PathQuery& query, const std::atomic<bool>* cancel = nullptr);

  // Path cost as the smoother measures it (cost_space: with the configuration cost).
  double path_cost(const std::vector<model::JointVector>& path, bool cost_space);
  // The way out of a start in collision (see the header): the points after `start`,
  // the last one free, each step reducing the penetration; empty when there is none
  // within the options' steps (`why` says where it stuck).
  std::vector<model::JointVector> escape(const model::JointVector& start, std::string* why = nullptr);
  // Every segment checked every `step` rad.
  bool path_valid(const std::vector<model::JointVector>& path, double step);
  double configuration_cost(const model::JointVector& q);
  // Whether a human is within the interaction distance of the base.
  bool human_in_interaction_space() const;

  // The planner's checker (margin = collision_margin + discretisation_pad).
  CollisionChecker& collision();
  const PathPlannerOptions& options() const;
  PathPlannerOptions& options();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

const char* to_string(msg::PlanStatus status);

}  // namespace heed::planner

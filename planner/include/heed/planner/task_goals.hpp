// The goals of a plan request that names its task and object but no goal
// configurations (SPEC §5, §7: grasp and place poses computed at run time):
//
//   PICK   the grasps of request.object from its perceived shape, size and pose
//          (GraspPlanner::plan), each goal the grasp's pre-grasp configuration. A
//          grasp is kept only if the object held with it can go where it goes next:
//          request.target is that place: for an object meant for a person (the
//          request names them) the handover point (the object presented there with
//          a collision-free IK), else the place target's pose (a container there: a
//          place pose in it with the same grasp). Near a person
//          (request.human, else the nearest tracked one within receiver_range_m of
//          the robot's base) the grasps that leave a face free for their hand come
//          first.
//   PLACE  the place poses of the held object (scene.held) in the container at
//          request.target (GraspPlanner::place: positions and yaws inside, above what
//          is in it already), each goal the pre-place configuration; when the
//          container cannot take it, free positions on the support under it (the
//          table, GraspPlanner::place_on), nearest the target first.
//
// The goals come best first; PlanService plans to them one after the other, the
// next when one fails, up to `candidates` of them. Failure is a value naming why no
// goal exists.
#pragma once

#include <string>
#include <vector>

#include "heed/core/messages.hpp"
#include "heed/core/status.hpp"
#include "heed/planner/grasp_planner.hpp"

namespace heed::config {
class Config;
}

namespace heed::planner {

struct TaskGoalOptions {
  PlaceOptions place;
  int candidates = 4;              // planner.goals.candidates: goals tried, best first
  double receiver_range_m = 3.0;   // spaces.interaction_max_m: a person this near is a receiver

  static TaskGoalOptions from_config(const config::Config& config);
};

struct TaskGoal {
  model::JointVector q = model::JointVector::Zero();  // the configuration to plan to
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  std::string what;  // "box face grasp, clearance 0.08 m", "place in basket"
};

// Whether `request` asks the planner for its goals (a PICK or PLACE without goals).
bool wants_task_goals(const msg::PlanRequest& request);

// The goals of such a request in `scene` (built for it), best first.
[[nodiscard]] Result<std::vector<TaskGoal>> task_goals(const msg::PlanRequest& request, const PlanningScene& scene,
                                                       GraspPlanner& grasps, const TaskGoalOptions& options);

}  // namespace heed::planner

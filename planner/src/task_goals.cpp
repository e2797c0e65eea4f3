// Goals of PICK and PLACE requests from the grasp and place planners (see task_goals.hpp).
#include "heed/planner/task_goals.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"

namespace heed::planner {
namespace {

// The container whose box holds `point` horizontally, else the nearest one.
const Solid* container_at(const PlanningScene& scene, const Eigen::Vector3d& point) {
  const Solid* best = nullptr;
  double nearest = 1e300;
  for (const Solid& c : scene.containers) {
    const Eigen::Vector3d local = c.pose.inverse() * point;
    if (std::abs(local.x()) <= 0.5 * c.size.x() && std::abs(local.y()) <= 0.5 * c.size.y()) return &c;
    const double d = (c.pose.translation() - point).head<2>().norm();
    if (d < nearest) {
      nearest = d;
      best = &c;
    }
  }
  return best;
}

// The support (table) under `point`, else the nearest one.
const Solid* support_under(const PlanningScene& scene, const Eigen::Vector3d& point) {
  const Solid* best = nullptr;
  double nearest = 1e300;
  for (const Solid& s : scene.supports) {
    const Eigen::Vector3d local = s.pose.inverse() * point;
    if (std::abs(local.x()) <= 0.5 * s.size.x() && std::abs(local.y()) <= 0.5 * s.size.y()) return &s;
    const double d = (s.pose.translation() - point).head<2>().norm();
    if (d < nearest) {
      nearest = d;
      best = &s;
    }
  }
  return best;
}

bool inside(const Solid& box, const Eigen::Vector3d& point) {
  const Eigen::Vector3d local = box.pose.inverse() * point;
  return std::abs(local.x()) <= 0.5 * box.size.x() && std::abs(local.y()) <= 0.5 * box.size.y();
}

// The receiver near the object: the request's human, else the nearest one within range.
const HumanModel* receiver_of(const msg::PlanRequest& request, const PlanningScene& scene, double range) {
  const HumanModel* best = nullptr;
  double nearest = range;
  for (const HumanModel& h : scene.humans) {
    if (!request.human.empty() && h.id == request.human) return &h;
    const double d = h.pelvis.head<2>().norm();
    if (d <= nearest) {
      nearest = d;
      best = &h;
    }
  }
  return best;
}

std::string text(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, format, a, b, c);
  return buffer;
}

}  // namespace

TaskGoalOptions TaskGoalOptions::from_config(const config::Config& c) {
  TaskGoalOptions o;
  o.place = PlaceOptions::from_config(c);
  o.candidates = c.integer("planner.goals.candidates");
  o.receiver_range_m = c.number("spaces.interaction_max_m");
  return o;
}

bool wants_task_goals(const msg::PlanRequest& request) {
  return request.goals.empty() && !request.object.empty() &&
         (request.task == msg::PlanTask::Pick || request.task == msg::PlanTask::Place);
}

Result<std::vector<TaskGoal>> task_goals(const msg::PlanRequest& request, const PlanningScene& scene,
                                         GraspPlanner& grasps, const TaskGoalOptions& options) {
  const model::JointVector start = geometry::to_eigen(request.start);
  const Eigen::Vector3d target = geometry::to_eigen(request.target.position);
  std::vector<TaskGoal> goals;
  if (request.task == msg::PlanTask::Pick) {
    const auto it = std::find_if(scene.objects.begin(), scene.objects.end(),
                                 [&](const Solid& s) { return s.id == request.object; });
    if (it == scene.objects.end()) return Error{"PICK: object '" + request.object + "' is not in the scene"};
    const Solid& object = *it;
    NextPose next;
    next.place = options.place;
    // For a person (the request names them): presented at the handover point;
    // else into the container at the place target, when there is one.
    const bool has_target = target.norm() > 1e-9;
    const Solid* container = container_at(scene, target);
    if (has_target && !request.human.empty()) next.handover = target;
    else if (has_target && container && inside(*container, target)) next.container = *container;
    if (next.container)
      if (const Solid* support = support_under(scene, target)) next.support = *support;
    const HumanModel* receiver = receiver_of(request, scene, options.receiver_range_m);
    const auto found = grasps.plan(object, scene, start, receiver, &next);
    if (found.empty()) {
      const auto free = grasps.plan(object, scene, start, receiver);
      if (free.empty())
        return Error{"PICK: no grasp of '" + request.object + "' (" + std::to_string(grasp_candidates(object, grasps.options()).size()) +
                     " candidates for its shape and size) has a collision-free IK"};
      return Error{"PICK: none of the " + std::to_string(free.size()) + " feasible grasps of '" + request.object +
                   "' can put it where it goes next" + (next.container ? " (in '" + next.container->id + "')" : "")};
    }
    for (const Grasp& g : found) {
      goals.push_back({g.q_pregrasp, g.pregrasp,
                       g.kind + text(" grasp, depth %.3f m, clearance %.3f m, free face %.2f", g.depth, g.clearance, g.free_face)});
      if (static_cast<int>(goals.size()) >= options.candidates) break;
    }
    return goals;
  }
  // PLACE: the held object into the container, else onto the support.
  if (!scene.held) return Error{"PLACE: the robot holds no object"};
  std::vector<PlacePose> places;
  std::string where;
  if (const Solid* container = container_at(scene, target)) {
    places = grasps.place(*container, *scene.held, scene, start, options.place);
    where = "in '" + container->id + "'";
  }
  if (places.empty()) {
    const Solid* support = support_under(scene, target);
    if (!support)
      return Error{"PLACE: '" + request.object + "' has no place pose " + (where.empty() ? "(no container)" : where) +
                   " and there is no table"};
    places = grasps.place_on(*support, *scene.held, scene, start, target, options.place);
    if (places.empty())
      return Error{"PLACE: '" + request.object + "' has no place pose " + (where.empty() ? "" : where + " nor ") +
                   "on '" + support->id + "'"};
    where = "on '" + support->id + "'";
  }
  for (const PlacePose& p : places) {
    const Eigen::Vector3d at = p.object.translation();
    goals.push_back({p.q_pre_place, p.pre_place, "place " + where + text(" at (%.2f, %.2f, %.2f)", at.x(), at.y(), at.z())});
    if (static_cast<int>(goals.size()) >= options.candidates) break;
  }
  return goals;
}

}  // namespace heed::planner

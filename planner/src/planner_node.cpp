// The planning pipeline and the planner node (see planner_node.hpp).
#include "heed/planner/planner_node.hpp"

#include <algorithm>

#include "heed/core/geometry.hpp"
#include "heed/planner/soft_motion.hpp"

namespace heed::planner {

PlanServiceOptions PlanServiceOptions::from_config(const config::Config& config) {
  PlanServiceOptions o;
  o.path = PathPlannerOptions::from_config(config);
  o.velocity_scale = config.number("motion.velocity_scale");
  o.acceleration_max = config.number("motion.acceleration_max");
  o.jerk_max = config.number("motion.jerk_max");
  return o;
}

struct PlanService::Impl {
  const model::RobotModel* model;
  model::ArmKinematics kinematics;
  PlanServiceOptions options;
  PathPlanner planner;
  // The trajectory is checked with the configured margin only: the path was planned
  // with the discretisation pad on top, so its straight segments pass this check.
  CollisionChecker trajectory_checker;
  msg::WorldTruth world;

  Impl(const model::RobotModel& m, PlanServiceOptions o)
      : model(&m), kinematics(m), options(o), planner(m, kinematics, o.path),
        trajectory_checker(m, kinematics, o.path.collision_margin) {}

  PlanningScene scene_for(const msg::PlanRequest& request) const {
    PlanningScene scene;
    for (const auto& f : world.fixtures)
      for (auto& s : solids_from_fixture(f)) scene.fixtures.push_back(std::move(s));
    const bool holding = request.task == msg::PlanTask::Place || request.task == msg::PlanTask::Give;
    for (const auto& o : world.objects) {
      if (!o.holder.empty() && o.holder != "robot") continue;  // in a human's hand: the body covers it
      // PICK's lift starts with the just-grasped object still resting on its support:
      // that contact is the grasp, not a collision. The lift is a short straight move
      // up; the object is attached again for the carry that follows.
      if (o.holder == "robot" && request.task == msg::PlanTask::Pick) continue;
      if (o.holder == "robot" || (holding && o.id == request.object)) {
        // The held object moves with the tcp: its offset from the tcp at the start.
        HeldSolid held;
        held.solid = solid_from_object(o);
        held.in_tcp = kinematics.tcp_pose(geometry::to_eigen(request.start)).inverse() * held.solid.pose;
        scene.held = held;
        continue;
      }
      scene.objects.push_back(solid_from_object(o));
    }
    // PICK/RECEIVE move onto their object; a Retreat leaves the object just
    // released (the fingers start around it).
    if (request.task == msg::PlanTask::Pick || request.task == msg::PlanTask::Receive ||
        request.task == msg::PlanTask::Retreat)
      scene.ignored_object = request.object;
    for (const auto& h : request.humans)
      if (h.tracked || !h.id.empty()) scene.humans.push_back(human_from_facts(h));
    return scene;
  }
};

PlanService::PlanService(const model::RobotModel& model, PlanServiceOptions options)
    : impl_(std::make_unique<Impl>(model, options)) {}
PlanService::~PlanService() = default;
void PlanService::set_world(const msg::WorldTruth& world) { impl_->world = world; }
PathPlanner& PlanService::path_planner() { return impl_->planner; }

msg::PlanResult PlanService::plan(const msg::PlanRequest& request, const std::atomic<bool>* cancel) {
  Impl& m = *impl_;
  msg::PlanResult result;
  result.stamp_ns = request.stamp_ns;
  result.request_id = request.request_id;
  result.sample_period_s = m.options.sample_period_s;
  const PlanningScene scene = m.scene_for(request);
  m.planner.set_scene(scene);
  m.trajectory_checker.set_scene(scene);

  PathQuery query;
  query.start = geometry::to_eigen(request.start);
  for (const auto& g : request.goals) query.goals.push_back(geometry::to_eigen(g));
  if (query.goals.empty()) query.goal_pose = geometry::to_eigen(request.target);
  query.use_cost = request.use_cost;
  const PathResult path = m.planner.plan(query, cancel);
  result.planning_time_s = path.planning_time_s;
  if (path.status != msg::PlanStatus::Ok) {
    result.status = path.status;
    result.reason = path.reason;
    return result;
  }
  SoftMotionInput input;
  auto to_vector = [](const model::JointVector& q) { return std::vector<double>(q.data(), q.data() + q.size()); };
  input.start = to_vector(path.path.front());
  input.goal = to_vector(path.path.back());
  for (std::size_t i = 1; i + 1 < path.path.size(); ++i) input.via.push_back(to_vector(path.path[i]));
  const model::JointVector limits = m.model->velocity_limits();
  set_limits(input, std::span<const double>(limits.data(), static_cast<std::size_t>(limits.size())),
             m.options.velocity_scale, m.options.acceleration_max, m.options.jerk_max);
  CollisionChecker& checker = m.trajectory_checker;
  input.is_valid = [&checker](std::span<const double> q) {
    return checker.valid(Eigen::Map<const model::JointVector>(q.data()));
  };
  input.collision_check_step = m.options.path.collision_step;
  SoftMotionOutput trajectory;
  const SoftMotionStatus status = generate(input, trajectory);
  if (status != SoftMotionStatus::Ok) {
    result.status = msg::PlanStatus::InvalidRequest;
    result.reason = std::string("trajectory: ") + to_string(status) + ": " + trajectory.message;
    return result;
  }
  for (const auto& q : path.path) result.path.push_back(geometry::to_msg(q));
  result.duration_s = trajectory.trajectory.duration();
  result.trajectory = trajectory.trajectory.sample(m.options.sample_period_s);
  result.status = msg::PlanStatus::Ok;
  return result;
}

PlannerNode::PlannerNode(transport::Transport& transport, const model::RobotModel& model,
                         PlanServiceOptions options)
    : service_(model, options) {
  results_ = transport.writer<msg::PlanResult>();
  requests_reader_ = transport.reader<msg::PlanRequest>([this](const msg::PlanRequest& r) { pending_.push_back(r); });
  world_reader_ = transport.reader<msg::WorldTruth>([this](const msg::WorldTruth& w) { service_.set_world(w); });
}

void PlannerNode::answer_cancelled(const msg::PlanRequest& request, std::int64_t stamp_ns) {
  msg::PlanResult result;
  result.stamp_ns = stamp_ns;
  result.request_id = request.request_id;
  result.status = msg::PlanStatus::Cancelled;
  result.reason = "superseded by a newer request";
  results_.publish(result);
  ++answered_;
}

void PlannerNode::on_clock(const msg::Clock& clock) {
  if (pending_.empty()) return;
  std::vector<msg::PlanRequest> requests;
  requests.swap(pending_);
  const auto newest = std::max_element(requests.begin(), requests.end(), [](const auto& a, const auto& b) {
    return a.request_id < b.request_id;
  });
  for (auto it = requests.begin(); it != requests.end(); ++it)
    if (it != newest) answer_cancelled(*it, clock.stamp_ns);
  if (newest->request_id <= last_answered_id_) {
    answer_cancelled(*newest, clock.stamp_ns);
    return;
  }
  msg::PlanResult result = service_.plan(*newest);
  result.stamp_ns = clock.stamp_ns;
  last_answered_id_ = newest->request_id;
  results_.publish(result);
  ++answered_;
}

}  // namespace heed::planner

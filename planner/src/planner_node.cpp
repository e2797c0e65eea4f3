// The planning pipeline and the planner node (see planner_node.hpp).
#include "heed/planner/planner_node.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "heed/core/geometry.hpp"
#include "heed/planner/soft_motion.hpp"
#include "heed/planner/task_goals.hpp"

namespace heed::planner {

PlanServiceOptions PlanServiceOptions::from_config(const config::Config& config) {
  PlanServiceOptions o;
  o.path = PathPlannerOptions::from_config(config);
  o.velocity_scale = config.number("motion.velocity_scale");
  o.acceleration_max = config.number("motion.acceleration_max");
  o.jerk_max = config.number("motion.jerk_max");
  o.grasp = GraspPlannerOptions::from_config(config);
  o.goals = TaskGoalOptions::from_config(config);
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
  msg::SpatialFacts facts;  // perception's latest: the cell map's fixtures, the objects
  GraspPlanner grasps;  // the goals of PICK and PLACE requests without goals (task_goals.hpp)

  // Grasp and place poses are checked as the path planner checks its goals (the
  // margin and the discretisation pad), so that none it is given collides there.
  static PlanServiceOptions with_goal_margin(PlanServiceOptions o) {
    o.grasp.collision_margin = o.goals.place.collision_margin = o.path.collision_margin + o.path.discretisation_pad;
    return o;
  }

  Impl(const model::RobotModel& m, PlanServiceOptions o, std::shared_ptr<const perception::Costmaps> costmaps)
      : model(&m), kinematics(m), options(with_goal_margin(o)), planner(m, kinematics, o.path),
        trajectory_checker(m, kinematics, o.path.collision_margin), grasps(m, kinematics, options.grasp) {
    if (costmaps) planner.set_costmaps(std::move(costmaps));
  }

  PlanningScene scene_for(const msg::PlanRequest& request) const {
    PlanningScene scene;
    for (const auto& f : facts.fixtures) add_fixture(scene, f);
    const bool holding = request.task == msg::PlanTask::Place || request.task == msg::PlanTask::Give;
    for (const auto& o : facts.objects) {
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
    // Only the people perception tracks now: a person lost from view is no body at a
    // stale place (the separation monitor keeps them, as a region growing at the
    // approach speed).
    for (const auto& h : request.humans)
      if (h.tracked) scene.humans.push_back(human_from_facts(h));
    return scene;
  }
};

PlanService::PlanService(const model::RobotModel& model, PlanServiceOptions options,
                         std::shared_ptr<const perception::Costmaps> costmaps)
    : impl_(std::make_unique<Impl>(model, options, std::move(costmaps))) {}
PlanService::~PlanService() = default;
void PlanService::set_facts(const msg::SpatialFacts& facts) { impl_->facts = facts; }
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
  PathResult path;
  if (wants_task_goals(request)) {
    // The goals from the grasp or place planner, best first: each planned in turn
    // within an equal share of planner.timeout_s (the time the goals took to find is
    // not taken from it), the next when one fails.
    const auto clock_start = std::chrono::steady_clock::now();
    const auto goals = task_goals(request, scene, m.grasps, m.options.goals);
    if (!goals) {
      result.status = msg::PlanStatus::NoIk;
      result.reason = goals.message();
      result.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
      return result;
    }
    query.goal_pose.reset();
    std::string reasons;
    for (std::size_t i = 0; i < goals->size(); ++i) {
      query.goals = {(*goals)[i].q};
      query.timeout_s = m.options.path.timeout_s / static_cast<double>(goals->size());
      path = m.planner.plan(query, cancel);
      if (path.status == msg::PlanStatus::Ok || path.status == msg::PlanStatus::Cancelled ||
          path.status == msg::PlanStatus::StartInCollision)
        break;
      reasons += (reasons.empty() ? "" : "; ") + (*goals)[i].what + ": " + path.reason;
    }
    if (path.status != msg::PlanStatus::Ok && path.status != msg::PlanStatus::Cancelled) {
      if (path.status != msg::PlanStatus::StartInCollision) path.reason = "every goal failed: " + reasons;
    }
    path.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  } else {
    path = m.planner.plan(query, cancel);
  }
  result.planning_time_s = path.planning_time_s;
  if (cancel && cancel->load()) {
    result.status = msg::PlanStatus::Cancelled;
    result.reason = "cancelled by a newer request";
    return result;
  }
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
  // A way out of a start in collision (PathResult::escape) is in contact by nature: a
  // configuration on it is valid when it is no deeper in contact than the start was,
  // so the trajectory only ever leaves the contact.
  const double start_depth = path.escape > 0 ? checker.penetration(path.path.front()) : 0.0;
  input.is_valid = [&checker, start_depth](std::span<const double> q) {
    const Eigen::Map<const model::JointVector> joints(q.data());
    return checker.valid(joints) || (start_depth > 0.0 && checker.penetration(joints) <= start_depth + 1e-9);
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
  if (path.escape > 0) {  // Ok, with a note for the task layer's log
    char note[160];
    std::snprintf(note, sizeof note, "the start collided (penetration %.3f m): left along %d step%s out of contact",
                  path.start_penetration, path.escape, path.escape == 1 ? "" : "s");
    result.reason = note;
  }
  return result;
}

PlannerNode::PlannerNode(transport::Transport& transport, const model::RobotModel& model,
                         PlanServiceOptions options, PlannerNodeOptions node_options)
    : service_(model, options, node_options.costmaps), worker_mode_(node_options.worker_thread) {
  results_ = transport.writer<msg::PlanResult>();
  requests_reader_ = transport.reader<msg::PlanRequest>([this](const msg::PlanRequest& r) { pending_.push_back(r); });
  facts_reader_ = transport.reader<msg::SpatialFacts>([this](const msg::SpatialFacts& f) {
    if (worker_mode_) facts_ = f;
    else service_.set_facts(f);
  });
  if (worker_mode_) worker_ = std::thread([this] { work(); });
}

PlannerNode::~PlannerNode() {
  if (!worker_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    if (running_) running_->cancel->store(true);
  }
  wake_.notify_all();
  worker_.join();
}

bool PlannerNode::busy() const {
  std::lock_guard lock(mutex_);
  return queued_.has_value() || running_.has_value();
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

void PlannerNode::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || queued_.has_value(); });
    if (stop_) return;
    running_ = std::move(queued_);
    queued_.reset();
    Job& job = *running_;
    lock.unlock();
    service_.set_facts(job.facts);
    msg::PlanResult result = service_.plan(job.request, job.cancel.get());
    lock.lock();
    finished_.push_back(std::move(result));
    running_.reset();
  }
}

void PlannerNode::on_clock_worker(const msg::Clock& clock, std::vector<msg::PlanRequest> requests) {
  std::vector<msg::PlanResult> done;
  std::vector<msg::PlanRequest> superseded;
  {
    std::lock_guard lock(mutex_);
    done.swap(finished_);
    if (!requests.empty()) {
      const auto newest = std::max_element(requests.begin(), requests.end(), [](const auto& a, const auto& b) {
        return a.request_id < b.request_id;
      });
      for (auto it = requests.begin(); it != requests.end(); ++it)
        if (it != newest) superseded.push_back(*it);
      if (newest->request_id <= last_answered_id_) {
        superseded.push_back(*newest);
      } else {
        // The newest replaces a queued request and cancels the running one.
        if (queued_) superseded.push_back(queued_->request);
        if (running_) running_->cancel->store(true);
        queued_ = Job{*newest, facts_, std::make_shared<std::atomic<bool>>(false)};
        last_answered_id_ = newest->request_id;
      }
    }
  }
  wake_.notify_all();
  for (auto& result : done) {
    result.stamp_ns = clock.stamp_ns;
    results_.publish(result);
    ++answered_;
  }
  for (const auto& r : superseded) answer_cancelled(r, clock.stamp_ns);
}

void PlannerNode::on_clock(const msg::Clock& clock) {
  if (worker_mode_) {
    std::vector<msg::PlanRequest> requests;
    requests.swap(pending_);
    on_clock_worker(clock, std::move(requests));
    return;
  }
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

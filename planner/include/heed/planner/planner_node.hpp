// PlannerNode: answers msg::PlanRequest with msg::PlanResult over the transport.
//
// Requests are collected as they arrive and handled on the next Clock, so a run is
// reproducible in lock-step mode: of the requests pending at that moment only the
// newest (highest request_id) is planned; every older one is answered Cancelled,
// and a request older than one already answered is answered Cancelled at once. The
// plan itself (PlanService::plan) builds the scene from perception alone (fixtures
// and objects, with their perceived shapes and sizes, from the last SpatialFacts; the
// tracked humans from the request's snapshot; the held object), plans the
// path (PathPlanner), turns it into a soft-motion trajectory (collision-checked,
// stops where a blend collides) and samples it every sample_period_s. Every failure
// is a status with its reason; planning never outlasts planner.timeout_s.
//
// Goals: request.goals (any of them); when empty, a PICK or PLACE naming its object
// gets its goals from the grasp and place planners (task_goals.hpp: grasps from the
// object's shape and size, place poses from the held object and the target), planned
// to one after the other, best first; any other request plans to request.target as
// the tcp pose.
// GIVE/RECEIVE follow a moving hand by re-planning: each new request with the hand's
// new pose supersedes (and, on the worker thread, cancels) the one before.
//
// Worker mode (PlannerNodeOptions::worker_thread, the heed-planner process outside
// lock-step): planning runs on a worker thread; a newer request raises the running
// plan's cancel flag, which OMPL's termination condition and the smoother check, so
// the running plan ends at once with Cancelled and the newest is planned next. Results
// are published from on_clock. Without it (lock-step, tests) planning runs inside
// on_clock, so a run is reproducible.
//
// Costmaps: with perception's costmaps given, the cost is SPEC §2.4's Eq. 19 with the
// human reach grids (PathPlanner::set_costmaps); without, the planner's own cost with
// closeness and visibility only.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"
#include "heed/planner/grasp_planner.hpp"
#include "heed/planner/path_planner.hpp"
#include "heed/planner/task_goals.hpp"

namespace heed::planner {

struct PlanServiceOptions {
  PathPlannerOptions path;
  double velocity_scale = 0.5;     // motion.velocity_scale
  double acceleration_max = 2.0;   // motion.acceleration_max
  double jerk_max = 10.0;          // motion.jerk_max
  double sample_period_s = 0.01;   // PlanResult.sample_period_s
  GraspPlannerOptions grasp;       // the grasps of PICK requests without goals
  TaskGoalOptions goals;           // and their place poses, candidates

  static PlanServiceOptions from_config(const config::Config& config);
};

// The planning pipeline without the transport (tests call it directly).
class PlanService {
 public:
  PlanService(const model::RobotModel& model, PlanServiceOptions options,
              std::shared_ptr<const perception::Costmaps> costmaps = nullptr);
  ~PlanService();

  // Perception's facts the scene is built from (fixtures, objects).
  void set_facts(const msg::SpatialFacts& facts);
  [[nodiscard]] msg::PlanResult plan(const msg::PlanRequest& request,
                                     const std::atomic<bool>* cancel = nullptr);
  PathPlanner& path_planner();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct PlannerNodeOptions {
  bool worker_thread = false;  // plan on a worker thread (see the top of this file)
  std::shared_ptr<const perception::Costmaps> costmaps;  // null: no reach grids
};

class PlannerNode final : public Node {
 public:
  PlannerNode(transport::Transport& transport, const model::RobotModel& model,
              PlanServiceOptions options, PlannerNodeOptions node_options = {});
  ~PlannerNode() override;
  PlannerNode(const PlannerNode&) = delete;
  PlannerNode& operator=(const PlannerNode&) = delete;
  std::string_view name() const override { return "planner"; }
  void on_clock(const msg::Clock& clock) override;

  // Not to be used while the worker plans.
  PlanService& service() { return service_; }
  int answered() const { return answered_; }
  // Worker mode: whether a plan is running or queued.
  bool busy() const;

 private:
  struct Job {
    msg::PlanRequest request;
    msg::SpatialFacts facts;
    std::shared_ptr<std::atomic<bool>> cancel;
  };
  void answer_cancelled(const msg::PlanRequest& request, std::int64_t stamp_ns);
  void on_clock_worker(const msg::Clock& clock, std::vector<msg::PlanRequest> requests);
  void work();

  PlanService service_;
  transport::Writer<msg::PlanResult> results_;
  transport::Reader<msg::PlanRequest> requests_reader_;
  transport::Reader<msg::SpatialFacts> facts_reader_;
  std::vector<msg::PlanRequest> pending_;
  std::int64_t last_answered_id_ = -1;
  int answered_ = 0;

  // Worker mode.
  bool worker_mode_ = false;
  msg::SpatialFacts facts_;            // the latest, for the next job
  mutable std::mutex mutex_;           // guards the fields below
  std::condition_variable wake_;
  std::optional<Job> queued_;
  std::optional<Job> running_;         // request and cancel flag of the running plan
  std::vector<msg::PlanResult> finished_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace heed::planner

// PlannerNode: answers msg::PlanRequest with msg::PlanResult over the transport.
//
// Requests are collected as they arrive and handled on the next Clock, so a run is
// reproducible in lock-step mode: of the requests pending at that moment only the
// newest (highest request_id) is planned; every older one is answered Cancelled,
// and a request older than one already answered is answered Cancelled at once. The
// plan itself (PlanService::plan) builds the scene (fixtures and objects from the
// last WorldTruth, humans from the request's snapshot, the held object), plans the
// path (PathPlanner), turns it into a soft-motion trajectory (collision-checked,
// stops where a blend collides) and samples it every sample_period_s. Every failure
// is a status with its reason; planning never outlasts planner.timeout_s.
//
// Goals: request.goals (any of them) or, when empty, request.target as the tcp pose.
#pragma once

#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"
#include "heed/planner/path_planner.hpp"

namespace heed::planner {

struct PlanServiceOptions {
  PathPlannerOptions path;
  double velocity_scale = 0.5;     // motion.velocity_scale
  double acceleration_max = 2.0;   // motion.acceleration_max
  double jerk_max = 10.0;          // motion.jerk_max
  double sample_period_s = 0.01;   // PlanResult.sample_period_s

  static PlanServiceOptions from_config(const config::Config& config);
};

// The planning pipeline without the transport (tests call it directly).
class PlanService {
 public:
  PlanService(const model::RobotModel& model, PlanServiceOptions options);
  ~PlanService();

  void set_world(const msg::WorldTruth& world);
  [[nodiscard]] msg::PlanResult plan(const msg::PlanRequest& request,
                                     const std::atomic<bool>* cancel = nullptr);
  PathPlanner& path_planner();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class PlannerNode final : public Node {
 public:
  PlannerNode(transport::Transport& transport, const model::RobotModel& model,
              PlanServiceOptions options);
  std::string_view name() const override { return "planner"; }
  void on_clock(const msg::Clock& clock) override;

  PlanService& service() { return service_; }
  int answered() const { return answered_; }

 private:
  void answer_cancelled(const msg::PlanRequest& request, std::int64_t stamp_ns);

  PlanService service_;
  transport::Writer<msg::PlanResult> results_;
  transport::Reader<msg::PlanRequest> requests_reader_;
  transport::Reader<msg::WorldTruth> world_reader_;
  std::vector<msg::PlanRequest> pending_;
  std::int64_t last_answered_id_ = -1;
  int answered_ = 0;
};

}  // namespace heed::planner

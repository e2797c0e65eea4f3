// OMPL path planning in (cost) space and smoothing (see path_planner.hpp).
#include "heed/planner/path_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <random>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/MechanicalWorkOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "heed/core/config.hpp"

namespace heed::planner {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using model::JointVector;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

JointVector to_joints(const ob::State* state) {
  const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  JointVector q;
  for (int i = 0; i < model::kArmDof; ++i) q[i] = values[i];
  return q;
}

void from_joints(const JointVector& q, ob::State* state) {
  auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (int i = 0; i < model::kArmDof; ++i) values[i] = q[i];
}

// T-RRT's objective: the state cost is Eq. 19; a motion costs its positive cost
// variation (mechanical work) plus a small length term, which is what OMPL's T-RRT
// transition test expects (with an integral cost every extension looks "uphill" and
// the temperature collapses). The smoother measures paths by the cost integral.
class CostObjective : public ob::MechanicalWorkOptimizationObjective {
 public:
  CostObjective(const ob::SpaceInformationPtr& si, std::function<double(const ob::State*)> cost)
      : ob::MechanicalWorkOptimizationObjective(si), cost_(std::move(cost)) {}
  ob::Cost stateCost(const ob::State* s) const override { return ob::Cost(cost_(s)); }

 private:
  std::function<double(const ob::State*)> cost_;
};

// Segments checked by CollisionChecker::segment_valid at a fixed joint step, so that
// the space's "longest valid segment" (which BiTRRT multiplies by 10 into the range
// within which it tries to join its trees) can stay coarse without coarse checking.
class SegmentValidator : public ob::MotionValidator {
 public:
  SegmentValidator(const ob::SpaceInformationPtr& si, CollisionChecker& checker, double step)
      : ob::MotionValidator(si), checker_(&checker), step_(step) {}
  void set_step(double step) { step_ = step; }
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (checker_->segment_valid(to_joints(s1), to_joints(s2), step_)) { ++valid_; return true; }
    ++invalid_;
    return false;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const JointVector a = to_joints(s1);
    const JointVector b = to_joints(s2);
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / step_)));
    for (int i = 1; i <= n; ++i) {
      if (!checker_->valid(a + (b - a) * (static_cast<double>(i) / n))) {
        last_valid.second = static_cast<double>(i - 1) / n;
        if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  CollisionChecker* checker_;
  double step_;
};

std::string vector_text(const JointVector& q) {
  std::string text = "(";
  for (int i = 0; i < q.size(); ++i) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%s%.3f", i ? ", " : "", q[i]);
    text += buffer;
  }
  return text + ")";
}

}  // namespace

const char* to_string(msg::PlanStatus status) {
  switch (status) {
    case msg::PlanStatus::Ok: return "ok";
    case msg::PlanStatus::NoIk: return "no IK solution";
    case msg::PlanStatus::StartInCollision: return "start in collision";
    case msg::PlanStatus::GoalInCollision: return "goal in collision";
    case msg::PlanStatus::Timeout: return "timeout";
    case msg::PlanStatus::Cancelled: return "cancelled";
    case msg::PlanStatus::InvalidRequest: return "invalid request";
  }
  return "?";
}

PathPlannerOptions PathPlannerOptions::from_config(const config::Config& config) {
  PathPlannerOptions o;
  o.timeout_s = config.number("planner.timeout_s");
  o.range = config.number("planner.trrt.range");
  o.temperature = config.number("planner.trrt.temperature");
  o.collision_margin = config.number("planner.collision_margin_m");
  o.shortcut_iterations = config.integer("planner.smoothing.shortcut_iterations");
  o.perturbation_iterations = config.integer("planner.smoothing.perturbation_iterations");
  o.cost_weights = HumanCostWeights::from_config(config);
  o.escape_step = config.number("planner.escape.step_rad");
  o.escape_max_steps = config.integer("planner.escape.max_steps");
  return o;
}

struct PathPlanner::Impl {
  const model::RobotModel* model;
  const model::ArmKinematics* kinematics;
  PathPlannerOptions options;
  CollisionChecker checker;
  HumanAwareCost default_cost;
  ConfigurationCostFn cost;  // empty: default_cost
  PlanningScene scene;
  std::mt19937 rng;

  Impl(const model::RobotModel& m, const model::ArmKinematics& k, PathPlannerOptions o)
      : model(&m), kinematics(&k), options(o), checker(m, k, o.collision_margin + o.discretisation_pad),
        default_cost(m, k, o.cost_weights), rng(o.seed) {}

  std::optional<CostmapCost> costmap_cost;  // Eq. 19 with the costmaps, when set

  // The custom cost, or Eq. 19 from the frames the checker computed (or computes) for q.
  double cost_of(const JointVector& q) {
    if (cost) return cost(q);
    if (costmap_cost) return (*costmap_cost)(checker.frames(q));
    return default_cost(checker.frames(q));
  }

  // ∫ (w + c) ds over one segment, c sampled every ~0.1 rad (trapezoid rule); `peak`
  // receives the largest sampled c.
  double segment_cost(const JointVector& a, const JointVector& b, bool cost_space, double* peak = nullptr) {
    const double length = (b - a).norm();
    if (!cost_space) return options.length_weight * length;
    const int n = std::max(1, static_cast<int>(std::ceil(length / 0.1)));
    const double ca = cost_of(a);
    const double cb = cost_of(b);
    double sum = 0.5 * (ca + cb);
    double top = std::max(ca, cb);
    for (int i = 1; i < n; ++i) {
      const double c = cost_of(a + (b - a) * (static_cast<double>(i) / n));
      sum += c;
      top = std::max(top, c);
    }
    if (peak) *peak = std::max(*peak, top);
    return length * (options.length_weight + sum / n);
  }

  double path_cost(const std::vector<JointVector>& path, bool cost_space) {
    double total = 0.0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) total += segment_cost(path[i], path[i + 1], cost_space);
    return total;
  }

  bool human_near() const {
    for (const auto& h : scene.humans)
      if (std::hypot(h.pelvis.x(), h.pelvis.y()) <= options.interaction_distance) return true;
    return false;
  }

  void smooth(std::vector<JointVector>& path, bool cost_space, Clock::time_point deadline,
              const std::atomic<bool>* cancel);
};

PathPlanner::PathPlanner(const model::RobotModel& model, const model::ArmKinematics& kinematics,
                         PathPlannerOptions options)
    : impl_(std::make_unique<Impl>(model, kinematics, options)) {
  // OMPL's generators all derive from one process-wide seed, which can be set only
  // before the first is made: the first planner's seed fixes it, so a process that
  // makes the same requests in the same order plans the same paths.
  static std::once_flag seeded;
  std::call_once(seeded, [&] { ompl::RNG::setSeed(options.seed == 0 ? 1 : options.seed); });
  ompl::msg::setLogLevel(std::getenv("HEED_OMPL_LOG") ? ompl::msg::LOG_DEBUG : ompl::msg::LOG_ERROR);
}
PathPlanner::~PathPlanner() = default;
PathPlanner::PathPlanner(PathPlanner&&) noexcept = default;
PathPlanner& PathPlanner::operator=(PathPlanner&&) noexcept = default;

void PathPlanner::set_scene(const PlanningScene& scene) {
  impl_->scene = scene;
  impl_->checker.set_scene(scene);
  impl_->default_cost.set_humans(scene.humans);
  if (impl_->costmap_cost) impl_->costmap_cost->set_humans(scene.humans);
}
void PathPlanner::set_costmaps(std::shared_ptr<const perception::Costmaps> costmaps) {
  if (!costmaps) {
    impl_->costmap_cost.reset();
    return;
  }
  impl_->costmap_cost.emplace(std::move(costmaps), *impl_->kinematics, impl_->options.cost_weights);
  impl_->costmap_cost->set_humans(impl_->scene.humans);
}
bool PathPlanner::uses_costmaps() const { return impl_->costmap_cost.has_value() && !impl_->cost; }
void PathPlanner::set_cost(ConfigurationCostFn cost) { impl_->cost = std::move(cost); }
CollisionChecker& PathPlanner::collision() { return impl_->checker; }
const PathPlannerOptions& PathPlanner::options() const { return impl_->options; }
PathPlannerOptions& PathPlanner::options() { return impl_->options; }
double PathPlanner::configuration_cost(const JointVector& q) { return impl_->cost_of(q); }
bool PathPlanner::human_in_interaction_space() const { return impl_->human_near(); }
std::vector<JointVector> PathPlanner::escape(const JointVector& start, std::string* why) {
  Impl& m = *impl_;
  CollisionChecker& checker = m.checker;
  const double step = m.options.escape_step;
  std::vector<JointVector> way;
  JointVector q = m.kinematics->clamp(start);
  double depth = checker.penetration(q);
  for (int i = 0; i < m.options.escape_max_steps; ++i) {
    if (checker.valid(q)) return way;
    // The penetration's gradient by central differences, then a step down it of at
    // most `step` (max-norm); when that does not reduce the penetration, the best
    // single-joint step of the probes, then half steps.
    JointVector gradient;
    JointVector best_probe = q;
    double best_depth = depth;
    const double h = 0.5 * step;
    for (int j = 0; j < model::kArmDof; ++j) {
      JointVector plus = q, minus = q;
      plus[j] += h;
      minus[j] -= h;
      plus = m.kinematics->clamp(plus);
      minus = m.kinematics->clamp(minus);
      const double dp = checker.penetration(plus), dm = checker.penetration(minus);
      const double span = plus[j] - minus[j];
      gradient[j] = span > 0 ? (dp - dm) / span : 0.0;
      if (dp < best_depth) {
        best_depth = dp;
        best_probe = plus;
      }
      if (dm < best_depth) {
        best_depth = dm;
        best_probe = minus;
      }
    }
    bool moved = false;
    const double norm = gradient.cwiseAbs().maxCoeff();
    for (double scale = 1.0; norm > 0 && scale >= 0.125 && !moved; scale *= 0.5) {
      const JointVector next = m.kinematics->clamp(q - gradient * (scale * step / norm));
      const double d = checker.penetration(next);
      if (d < depth) {
        q = next;
        depth = d;
        moved = true;
      }
    }
    if (!moved && best_depth < depth) {
      q = best_probe;
      depth = best_depth;
      moved = true;
    }
    if (!moved) {
      if (why) *why = "no step reduces the penetration " + std::to_string(depth) + " m";
      return {};
    }
    way.push_back(q);
  }
  if (checker.valid(q)) return way;
  if (why)
    *why = "still " + std::to_string(depth) + " m in contact after " + std::to_string(m.options.escape_max_steps) +
           " steps";
  return {};
}

double PathPlanner::path_cost(const std::vector<JointVector>& path, bool cost_space) {
  return impl_->path_cost(path, cost_space);
}
bool PathPlanner::path_valid(const std::vector<JointVector>& path, double step) {
  if (path.empty()) return false;
  if (path.size() == 1) return impl_->checker.valid(path[0]);
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    if (!impl_->checker.segment_valid(path[i], path[i + 1], step)) return false;
  return true;
}

void PathPlanner::Impl::smooth(std::vector<JointVector>& path, bool cost_space,
                               Clock::time_point deadline, const std::atomic<bool>* cancel) {
  const double step = options.collision_step;
  auto out_of_time = [&] {
    return Clock::now() >= deadline || (cancel && cancel->load(std::memory_order_relaxed));
  };
  // Cost and peak cost of every segment i → i + 1, kept in step with the path, so a
  // candidate change costs only its new segments.
  struct Segment {
    double cost = 0.0;
    double peak = 0.0;
  };
  std::vector<Segment> segments(path.size() > 0 ? path.size() - 1 : 0);
  auto measure = [&](const JointVector& a, const JointVector& b) {
    Segment seg;
    seg.cost = segment_cost(a, b, cost_space, &seg.peak);
    return seg;
  };
  for (std::size_t i = 0; i + 1 < path.size(); ++i) segments[i] = measure(path[i], path[i + 1]);
  auto offset = [](std::size_t i) { return static_cast<std::ptrdiff_t>(i); };

  // In cost space a change must also keep the human clearance: every sampled point of
  // a new segment at least clearance_floor from the humans, a share
  // (smoothing_clearance_kept) of the raw path's least clearance at its via points.
  // Eq. 19's peak alone does not guarantee it (a point seen better may be nearer).
  double clearance_floor = 0.0;
  if (cost_space && options.smoothing_clearance_kept > 0.0 && !scene.humans.empty()) {
    double least = std::numeric_limits<double>::infinity();
    for (const auto& q : path) least = std::min(least, checker.clearance(q, true));
    if (std::isfinite(least)) clearance_floor = options.smoothing_clearance_kept * least;
  }
  auto keeps_clearance = [&](const JointVector& a, const JointVector& b) {
    if (clearance_floor <= 0.0) return true;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int i = 1; i < n; ++i)
      if (!checker.clear_of_humans(a + (b - a) * (static_cast<double>(i) / n), clearance_floor)) return false;
    return checker.clear_of_humans(b, clearance_floor);
  };

  // Shortcuts: join two random via points directly when that is valid and cheaper.
  for (int it = 0; it < options.shortcut_iterations && path.size() > 2; ++it) {
    if ((it & 7) == 0 && out_of_time()) return;
    std::uniform_int_distribution<std::size_t> pick(0, path.size() - 1);
    std::size_t i = pick(rng);
    std::size_t j = pick(rng);
    if (i > j) std::swap(i, j);
    if (j < i + 2) continue;
    // In cost space a change must also not raise the peak cost (closeness to the
    // human): a cheaper-on-average shortcut may still cut close past the human.
    double old_peak = 0.0, old_cost = 0.0;
    for (std::size_t k = i; k < j; ++k) {
      old_cost += segments[k].cost;
      old_peak = std::max(old_peak, segments[k].peak);
    }
    const Segment joined = measure(path[i], path[j]);
    if (joined.cost >= old_cost) continue;
    if (cost_space && joined.peak > old_peak + 1e-9) continue;
    if (!keeps_clearance(path[i], path[j])) continue;
    if (!checker.segment_valid(path[i], path[j], step)) continue;
    path.erase(path.begin() + offset(i) + 1, path.begin() + offset(j));
    segments.erase(segments.begin() + offset(i) + 1, segments.begin() + offset(j));
    segments[i] = joined;
  }
  // Corner cuts: join a random point of segment i to a random point of segment j ≥ i
  // (OMPL's partial shortcuts), replacing what lies between; same acceptance tests.
  std::uniform_real_distribution<double> fraction(0.05, 0.95);
  for (int it = 0; it < options.corner_cut_iterations && path.size() > 2; ++it) {
    if ((it & 7) == 0 && out_of_time()) return;
    std::uniform_int_distribution<std::size_t> pick(0, path.size() - 2);
    std::size_t i = pick(rng);
    std::size_t j = pick(rng);
    if (i > j) std::swap(i, j);
    if (j == i) continue;
    const JointVector a = path[i] + (path[i + 1] - path[i]) * fraction(rng);
    const JointVector b = path[j] + (path[j + 1] - path[j]) * fraction(rng);
    double old_peak = 0.0, old_cost = 0.0;
    for (std::size_t k = i; k <= j; ++k) {
      old_cost += segments[k].cost;
      old_peak = std::max(old_peak, segments[k].peak);
    }
    const Segment cut = measure(a, b);
    if (cut.cost >= old_cost || (cost_space && cut.peak > old_peak + 1e-9)) continue;
    const Segment head = measure(path[i], a);
    const Segment tail = measure(b, path[j + 1]);
    if (head.cost + cut.cost + tail.cost >= old_cost) continue;
    if (!keeps_clearance(a, b)) continue;
    if (!checker.segment_valid(a, b, step)) continue;
    // path[i], a, b, path[j + 1]: the points i + 1 … j go.
    path.erase(path.begin() + offset(i) + 1, path.begin() + offset(j) + 1);
    path.insert(path.begin() + offset(i) + 1, {a, b});
    segments.erase(segments.begin() + offset(i), segments.begin() + offset(j) + 1);
    segments.insert(segments.begin() + offset(i), {head, cut, tail});
  }
  // Perturbations: move a random point of the path toward a random direction; keep the
  // detour a → q' → b when it is valid and cheaper than a → b.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int it = 0; it < options.perturbation_iterations && path.size() >= 2; ++it) {
    if ((it & 7) == 0 && out_of_time()) return;
    std::uniform_int_distribution<std::size_t> pick(0, path.size() - 2);
    const std::size_t k = pick(rng);
    const JointVector& a = path[k];
    const JointVector& b = path[k + 1];
    const bool move_via = k + 2 < path.size() && unit(rng) < 0.5;
    JointVector direction;
    for (int j = 0; j < model::kArmDof; ++j) direction[j] = gauss(rng);
    direction.normalize();
    const double radius = options.perturbation_radius * unit(rng);
    if (move_via) {
      // Move the via point b between a and c.
      const JointVector& c = path[k + 2];
      const JointVector moved = kinematics->clamp(b + radius * direction);
      const double before = segments[k].cost + segments[k + 1].cost;
      const double old_peak = std::max(segments[k].peak, segments[k + 1].peak);
      const Segment first = measure(a, moved);
      if (first.cost >= before || (cost_space && first.peak > old_peak + 1e-9)) continue;
      const Segment second = measure(moved, c);
      if (first.cost + second.cost >= before || (cost_space && second.peak > old_peak + 1e-9)) continue;
      if (!keeps_clearance(a, moved) || !keeps_clearance(moved, c)) continue;
      if (!checker.segment_valid(a, moved, step) || !checker.segment_valid(moved, c, step)) continue;
      path[k + 1] = moved;
      segments[k] = first;
      segments[k + 1] = second;
    } else {
      if (!cost_space) continue;  // a detour never shortens a straight segment
      const JointVector point = a + (b - a) * unit(rng);
      const JointVector moved = kinematics->clamp(point + radius * direction);
      const double before = segments[k].cost;
      const double old_peak = segments[k].peak;
      const Segment first = measure(a, moved);
      if (first.cost >= before || first.peak > old_peak + 1e-9) continue;
      const Segment second = measure(moved, b);
      if (first.cost + second.cost >= before || second.peak > old_peak + 1e-9) continue;
      if (!keeps_clearance(a, moved) || !keeps_clearance(moved, b)) continue;
      if (!checker.segment_valid(a, moved, step) || !checker.segment_valid(moved, b, step)) continue;
      path.insert(path.begin() + offset(k) + 1, moved);
      segments[k] = first;
      segments.insert(segments.begin() + offset(k) + 1, second);
    }
  }
}

PathResult PathPlanner::plan(const PathQuery& query, const std::atomic<bool>* cancel) {
  Impl& m = *impl_;
  const auto start_time = Clock::now();
  PathResult result;
  auto fail = [&](msg::PlanStatus status, std::string reason) {
    result.status = status;
    result.reason = std::move(reason);
    result.path.clear();
    result.planning_time_s = seconds_since(start_time);
    return result;
  };
  const double budget = query.timeout_s.value_or(m.options.timeout_s);
  if (!(budget > 0.0))
    return fail(msg::PlanStatus::Timeout, "time budget " + std::to_string(budget) + " s: nothing can be planned");
  const auto deadline = start_time + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(budget));
  if (!query.start.allFinite()) return fail(msg::PlanStatus::InvalidRequest, "start is not finite");
  if (!m.kinematics->within_limits(query.start, 1e-6))
    return fail(msg::PlanStatus::InvalidRequest, "start " + vector_text(query.start) + " is outside the joint limits");
  if (!m.checker.valid(m.kinematics->clamp(query.start))) {
    // Left along the way out of contact, then planned from where it is free.
    const JointVector from = m.kinematics->clamp(query.start);
    const double depth = m.checker.penetration(from);
    std::string why;
    const auto way_out = escape(from, &why);
    if (way_out.empty())
      return fail(msg::PlanStatus::StartInCollision, "start " + vector_text(query.start) + " collides (" + why + ")");
    PathQuery rest = query;
    rest.start = way_out.back();
    rest.timeout_s = std::max(1e-3, budget - seconds_since(start_time));
    PathResult planned = plan(rest, cancel);
    if (planned.status != msg::PlanStatus::Ok) {
      planned.reason = "after leaving the collision at the start: " + planned.reason;
      planned.planning_time_s = seconds_since(start_time);
      return planned;
    }
    std::vector<JointVector> path{from};
    path.insert(path.end(), way_out.begin(), way_out.end() - 1);  // way_out.back() starts `planned`
    planned.escape = static_cast<int>(path.size());
    planned.start_penetration = depth;
    planned.path.insert(planned.path.begin(), path.begin(), path.end());
    planned.raw_path.insert(planned.raw_path.begin(), path.begin(), path.end());
    planned.planning_time_s = seconds_since(start_time);
    return planned;
  }
  const JointVector start = m.kinematics->clamp(query.start);

  // Goal set: the given configurations, or IK solutions of the pose.
  std::vector<JointVector> candidates = query.goals;
  if (candidates.empty()) {
    if (!query.goal_pose) return fail(msg::PlanStatus::InvalidRequest, "no goal: neither configurations nor a pose");
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const JointVector lower = m.kinematics->lower_limits();
    const JointVector upper = m.kinematics->upper_limits();
    for (int attempt = 0; attempt < m.options.ik_attempts; ++attempt) {
      JointVector seed = attempt == 0 ? start : attempt == 1 ? m.kinematics->rest_posture() : JointVector::Zero();
      if (attempt >= 2)
        for (int j = 0; j < model::kArmDof; ++j) seed[j] = lower[j] + unit(m.rng) * (upper[j] - lower[j]);
      const auto ik = m.kinematics->solve_pose(*query.goal_pose, seed);
      if (ik.converged) candidates.push_back(ik.q);
    }
    if (candidates.empty()) return fail(msg::PlanStatus::NoIk, "no IK solution for the goal pose");
  }
  std::vector<JointVector> goals;
  std::vector<int> goal_origin;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!candidates[i].allFinite() || !m.kinematics->within_limits(candidates[i], 1e-6)) continue;
    if (m.checker.valid(candidates[i])) {
      goals.push_back(candidates[i]);
      goal_origin.push_back(static_cast<int>(i));
    }
  }
  if (goals.empty())
    return fail(query.goals.empty() ? msg::PlanStatus::GoalInCollision
                                    : (std::any_of(candidates.begin(), candidates.end(),
                                                   [&](const JointVector& g) { return m.kinematics->within_limits(g, 1e-6); })
                                           ? msg::PlanStatus::GoalInCollision
                                           : msg::PlanStatus::InvalidRequest),
                candidates.size() == 1 ? "goal " + vector_text(candidates[0]) + " collides or is outside the limits"
                                       : "every one of the " + std::to_string(candidates.size()) +
                                             " goal configurations collides or is outside the limits");

  result.cost_space = query.use_cost && m.human_near();
  const double step = m.options.collision_step;

  if (!result.cost_space) {
    // The straight segment to the nearest goal first.
    std::size_t best = 0;
    for (std::size_t i = 1; i < goals.size(); ++i)
      if ((goals[i] - start).norm() < (goals[best] - start).norm()) best = i;
    if (m.checker.segment_valid(start, goals[best], step)) {
      result.raw_path = {start, goals[best]};
      result.path = result.raw_path;
      result.planner = "straight";
      result.goal_index = goal_origin[best];
      result.raw_cost = result.cost = m.path_cost(result.path, false);
      result.planning_time_s = seconds_since(start_time);
      return result;
    }
  }

  auto space = std::make_shared<ob::RealVectorStateSpace>(model::kArmDof);
  ob::RealVectorBounds bounds(model::kArmDof);
  for (int j = 0; j < model::kArmDof; ++j) {
    bounds.setLow(static_cast<unsigned>(j), m.kinematics->lower_limits()[j]);
    bounds.setHigh(static_cast<unsigned>(j), m.kinematics->upper_limits()[j]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  std::shared_ptr<SegmentValidator> validator;
  si->setStateValidityChecker([&m](const ob::State* s) { return m.checker.valid(to_joints(s)); });
  const bool defaults = m.options.ompl_defaults;
  if (!defaults) {
    // Coarse on purpose (see SegmentValidator): BiTRRT joins trees within 10 × this.
    si->setStateValidityCheckingResolution(std::min(0.5, 0.5 / space->getMaximumExtent()));
    validator = std::make_shared<SegmentValidator>(si, m.checker, std::max(step, m.options.planning_step));
    si->setMotionValidator(validator);
  }
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<> s(space);
    from_joints(start, s.get());
    pdef->addStartState(s);
    auto goal_states = std::make_shared<ob::GoalStates>(si);
    for (const auto& g : goals) {
      ob::ScopedState<> gs(space);
      from_joints(g, gs.get());
      goal_states->addState(gs);
    }
    pdef->setGoal(goal_states);
  }
  std::shared_ptr<ob::Planner> planner;
  if (result.cost_space) {
    pdef->setOptimizationObjective(std::make_shared<CostObjective>(
        si, [&m](const ob::State* s) { return m.cost_of(to_joints(s)); }));
    if (m.options.cost_planner == CostPlanner::BiTRRT) {
      auto p = std::make_shared<og::BiTRRT>(si);
      if (!defaults) {
        p->setRange(m.options.range);
        p->setInitTemperature(m.options.temperature);
        p->setFrontierThreshold(m.options.frontier_threshold);
        p->setFrontierNodeRatio(m.options.frontier_node_ratio);
      }
      planner = p;
      result.planner = "BiTRRT";
    } else {
      auto p = std::make_shared<og::TRRT>(si);
      if (!defaults) {
        p->setRange(m.options.range);
        p->setInitTemperature(m.options.temperature);
        p->setFrontierThreshold(m.options.frontier_threshold);
        p->setFrontierNodeRatio(m.options.frontier_node_ratio);
        p->setGoalBias(m.options.goal_bias);
      }
      planner = p;
      result.planner = "TRRT";
    }
  } else {
    auto p = std::make_shared<og::RRTConnect>(si);
    if (!defaults) p->setRange(m.options.range);
    planner = p;
    result.planner = "RRTConnect";
  }
  if (defaults) result.planner += " (OMPL defaults)";
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerTerminationCondition ptc([&] {
    return Clock::now() >= deadline || (cancel && cancel->load(std::memory_order_relaxed));
  });
  ob::PlannerStatus status = planner->solve(ptc);
  // Planned with a coarser motion check: the path is checked at the fine step, and
  // planned again at the fine step in the rare case it fails.
  if (validator && m.options.planning_step > step && status == ob::PlannerStatus::EXACT_SOLUTION &&
      pdef->getSolutionPath()) {
    const auto* coarse = pdef->getSolutionPath()->as<og::PathGeometric>();
    std::vector<JointVector> states;
    for (std::size_t i = 0; i < coarse->getStateCount(); ++i) states.push_back(to_joints(coarse->getState(i)));
    if (!path_valid(states, step)) {
      ++result.replans;
      validator->set_step(step);
      planner->clear();
      pdef->clearSolutionPaths();
      status = planner->solve(ptc);
    }
  }
  if (cancel && cancel->load()) return fail(msg::PlanStatus::Cancelled, "cancelled by a newer request");
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->getSolutionPath())
    return fail(msg::PlanStatus::Timeout, "no path within " + std::to_string(budget) + " s (" + result.planner + ": " + status.asString() + ")");
  auto* solution = pdef->getSolutionPath()->as<og::PathGeometric>();
  for (std::size_t i = 0; i < solution->getStateCount(); ++i)
    result.raw_path.push_back(to_joints(solution->getState(i)));
  const auto smoothing_start = Clock::now();
  // Which goal was reached.
  double nearest = 1e300;
  for (std::size_t i = 0; i < goals.size(); ++i) {
    const double d = (goals[i] - result.raw_path.back()).norm();
    if (d < nearest) { nearest = d; result.goal_index = goal_origin[i]; }
  }
  result.raw_cost = m.path_cost(result.raw_path, result.cost_space);
  result.path = result.raw_path;
  switch (m.options.smoother) {
    case Smoother::Heed: m.smooth(result.path, result.cost_space, deadline, cancel); break;
    case Smoother::Ompl: {
      og::PathSimplifier simplifier(si);
      simplifier.simplifyMax(*solution);
      result.path.clear();
      for (std::size_t i = 0; i < solution->getStateCount(); ++i) result.path.push_back(to_joints(solution->getState(i)));
      break;
    }
    case Smoother::None: break;
  }
  result.smoothing_time_s = seconds_since(smoothing_start);
  result.cost = m.path_cost(result.path, result.cost_space);
  result.planning_time_s = seconds_since(start_time);
  return result;
}

}  // namespace heed::planner

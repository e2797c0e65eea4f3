// Grasp list, IK and collision filters, clearance ranking (see grasp_planner.hpp).
#include "heed/planner/grasp_planner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "heed/planner/collision.hpp"

namespace heed::planner {

namespace {

// A tcp frame whose z is `approach` and whose y is `closing` (made orthogonal).
Eigen::Isometry3d frame(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                        const Eigen::Vector3d& closing) {
  const Eigen::Vector3d z = approach.normalized();
  const Eigen::Vector3d y = (closing - closing.dot(z) * z).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = y.cross(z);
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

}  // namespace

std::vector<Grasp> grasp_candidates(const Solid& object, const GraspPlannerOptions& options) {
  std::vector<Grasp> grasps;
  const Eigen::Matrix3d axes = object.pose.linear();
  const Eigen::Vector3d centre = object.pose.translation();
  // The object's axis nearest to world up, and its half extent: a grasp from the side
  // holds the object near its top (up to top_margin below it), away from the table.
  int up_axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(axes.col(a).z()) > std::abs(axes.col(up_axis).z())) up_axis = a;
  const Eigen::Vector3d up = axes.col(up_axis).z() >= 0 ? axes.col(up_axis) : Eigen::Vector3d(-axes.col(up_axis));
  const double half_up = 0.5 * object.size[up_axis];
  auto add = [&](const Eigen::Vector3d& approach, const Eigen::Vector3d& closing, double standoff,
                 double opening, const char* kind) {
    if (opening > options.max_opening) return;
    Grasp g;
    g.approach = approach.normalized();
    Eigen::Vector3d point = centre - g.approach * standoff;
    if (std::abs(g.approach.dot(up)) < 0.5) point += std::max(0.0, half_up - options.top_margin) * up;
    g.tcp = frame(point, g.approach, closing);
    g.pregrasp = g.tcp;
    g.pregrasp.translation() -= g.approach * options.pregrasp_distance;
    g.opening = opening;
    g.kind = kind;
    grasps.push_back(g);
  };
  if (object.shape == SolidShape::Box) {
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {1.0, -1.0}) {
        const Eigen::Vector3d normal = sign * axes.col(axis);
        const double half = 0.5 * object.size[axis];
        const double standoff = half - std::min(options.grasp_depth, half);
        for (int roll = 0; roll < 4; ++roll) {
          // The closing axis: one of the two other box axes, both signs (4 rolls).
          const int other = (axis + 1 + roll % 2) % 3;
          const Eigen::Vector3d closing = (roll < 2 ? 1.0 : -1.0) * axes.col(other);
          add(-normal, closing, standoff, object.size[other], "box face");
        }
      }
  } else if (object.shape == SolidShape::Cylinder) {
    const Eigen::Vector3d axis = axes.col(2);
    const double radius = object.size.x();
    const double half_height = 0.5 * object.size.z();
    for (int k = 0; k < options.side_directions; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / options.side_directions;
      const Eigen::Vector3d radial = std::cos(angle) * axes.col(0) + std::sin(angle) * axes.col(1);
      add(-radial, axis.cross(radial), radius - std::min(options.grasp_depth, radius), 2 * radius,
          "cylinder side");
    }
    for (int k = 0; k < options.top_rolls; ++k) {
      const double angle = std::numbers::pi * k / options.top_rolls;
      const Eigen::Vector3d closing = std::cos(angle) * axes.col(0) + std::sin(angle) * axes.col(1);
      add(-axis, closing, half_height - std::min(options.grasp_depth, half_height), 2 * radius,
          "cylinder top");
    }
  }
  return grasps;
}

struct GraspPlanner::Impl {
  const model::RobotModel* model;
  const model::ArmKinematics* kinematics;
  GraspPlannerOptions options;
  CollisionChecker without_object;
  CollisionChecker with_object;

  Impl(const model::RobotModel& m, const model::ArmKinematics& k, GraspPlannerOptions o)
      : model(&m), kinematics(&k), options(o), without_object(m, k, o.collision_margin),
        with_object(m, k, o.collision_margin) {}
};

GraspPlanner::GraspPlanner(const model::RobotModel& model, const model::ArmKinematics& kinematics,
                           GraspPlannerOptions options)
    : impl_(std::make_unique<Impl>(model, kinematics, options)) {}
GraspPlanner::~GraspPlanner() = default;

std::vector<Grasp> GraspPlanner::plan(const Solid& object, const PlanningScene& scene,
                                      const model::JointVector& seed, const HumanModel* receiver) {
  Impl& m = *impl_;
  PlanningScene others = scene;
  others.objects.erase(std::remove_if(others.objects.begin(), others.objects.end(),
                                      [&](const Solid& s) { return !object.id.empty() && s.id == object.id; }),
                       others.objects.end());
  others.held.reset();
  PlanningScene all = others;
  all.objects.push_back(object);
  m.without_object.set_scene(others);
  m.with_object.set_scene(all);

  Eigen::Vector3d to_human = Eigen::Vector3d::Zero();
  if (receiver) {
    to_human = receiver->pelvis - object.pose.translation();
    to_human.z() = 0.0;
    if (to_human.norm() > 1e-9) to_human.normalize();
  }
  std::vector<std::pair<double, Grasp>> ranked;
  for (Grasp g : grasp_candidates(object, m.options)) {
    // Handover: the hand comes from the far side, along the direction to the human.
    const double handover_score = receiver ? g.approach.dot(to_human) : 0.0;
    if (receiver && handover_score <= 0.1) continue;
    // IK from the caller's seed, then from the rest posture turned toward the object
    // and with the wrist folded either way (side grasps need the tool horizontal).
    model::IkResult pre = m.kinematics->solve_pose(g.pregrasp, seed);
    const double heading = std::atan2(object.pose.translation().y(), object.pose.translation().x());
    for (int attempt = 0; attempt < 4 && !pre.converged; ++attempt) {
      model::JointVector s = m.kinematics->rest_posture();
      s[0] = heading;
      if (attempt == 1) { s[3] = 1.2; s[5] = 0.0; }
      if (attempt == 2) { s[3] = 1.6; s[5] = -0.6; }
      if (attempt == 3) { s[1] = 0.9; s[3] = 0.6; s[5] = 0.3; }
      pre = m.kinematics->solve_pose(g.pregrasp, m.kinematics->clamp(s));
    }
    if (!pre.converged) continue;
    const auto at = m.kinematics->solve_pose(g.tcp, pre.q);
    if (!at.converged) continue;
    if (!m.without_object.valid(at.q) || !m.with_object.valid(pre.q)) continue;
    g.q = at.q;
    g.q_pregrasp = pre.q;
    g.clearance = m.without_object.clearance(at.q);
    // Rank: handover squareness first (in 0.25 bands), then clearance.
    const double key = receiver ? std::floor(handover_score * 4.0) * 10.0 + g.clearance : g.clearance;
    ranked.emplace_back(key, g);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Grasp> grasps;
  grasps.reserve(ranked.size());
  for (auto& [key, g] : ranked) grasps.push_back(std::move(g));
  return grasps;
}

std::vector<PlacePose> GraspPlanner::place(const Solid& container, const HeldSolid& held,
                                           const PlanningScene& scene, const model::JointVector& seed,
                                           const PlaceOptions& options) {
  Impl& m = *impl_;
  PlanningScene with_held = scene;
  with_held.held = held;
  CollisionChecker checker(*m.model, *m.kinematics, options.collision_margin);
  checker.set_scene(with_held);

  // The object's present orientation, and its vertical half extent and bounding radius.
  const Eigen::Matrix3d tilt = (m.kinematics->tcp_pose(seed) * held.in_tcp).linear();
  const Solid& o = held.solid;
  double half_up = 0.0;
  double radius = 0.0;
  if (o.shape == SolidShape::Box) {
    for (int k = 0; k < 3; ++k) half_up += 0.5 * std::abs(tilt(2, k)) * o.size[k];
    radius = 0.5 * o.size.norm();
  } else if (o.shape == SolidShape::Cylinder) {
    const double az = std::abs(tilt(2, 2));
    half_up = az * 0.5 * o.size.z() + std::sqrt(std::max(0.0, 1.0 - az * az)) * o.size.x();
    radius = std::hypot(o.size.x(), 0.5 * o.size.z());
  } else {
    half_up = radius = o.size.x();
  }
  const Eigen::Vector3d size = container.size;
  const double free_x = 0.5 * size.x() - options.wall_thickness - options.wall_margin - radius;
  const double free_y = 0.5 * size.y() - options.wall_thickness - options.wall_margin - radius;
  std::vector<PlacePose> places;
  if (free_x < 0.0 || free_y < 0.0) return places;  // the object does not fit
  const double floor_top = -0.5 * size.z() + options.wall_thickness;
  const int nx = static_cast<int>(std::floor(free_x / options.grid_step));
  const int ny = static_cast<int>(std::floor(free_y / options.grid_step));
  const double heading = std::atan2(container.pose.translation().y(), container.pose.translation().x());
  std::vector<std::pair<double, PlacePose>> ranked;
  for (int ix = -nx; ix <= nx; ++ix)
    for (int iy = -ny; iy <= ny; ++iy)
      for (int k = 0; k < std::max(1, options.yaws); ++k) {
        const Eigen::Vector3d local(ix * options.grid_step, iy * options.grid_step, floor_top + half_up + options.drop_height);
        PlacePose p;
        p.object = Eigen::Isometry3d::Identity();
        p.object.translation() = container.pose * local;
        const double yaw = 2.0 * std::numbers::pi * k / std::max(1, options.yaws);
        p.object.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
        p.tcp = p.object * held.in_tcp.inverse();
        p.pre_place = p.tcp;
        p.pre_place.translation().z() += options.approach_height;
        model::IkResult pre = m.kinematics->solve_pose(p.pre_place, seed);
        for (int attempt = 0; attempt < 2 && !pre.converged; ++attempt) {
          model::JointVector s0 = m.kinematics->rest_posture();
          s0[0] = heading;
          if (attempt == 1) { s0[3] = 1.2; s0[5] = 0.0; }
          pre = m.kinematics->solve_pose(p.pre_place, m.kinematics->clamp(s0));
        }
        if (!pre.converged) continue;
        const auto at = m.kinematics->solve_pose(p.tcp, pre.q);
        if (!at.converged) continue;
        if (!checker.valid(at.q) || !checker.valid(pre.q)) continue;
        p.q = at.q;
        p.q_pre_place = pre.q;
        p.clearance = checker.clearance(at.q);
        // Clearance first (in 5 mm bands, so that the centre wins ties).
        const double key = std::floor(p.clearance / 0.005) - 1e-3 * local.head<2>().norm();
        ranked.emplace_back(key, p);
      }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  places.reserve(ranked.size());
  for (auto& [key, p] : ranked) places.push_back(p);
  return places;
}

}  // namespace heed::planner

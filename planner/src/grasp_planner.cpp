// Grasp list, IK and collision filters, clearance ranking (see grasp_planner.hpp).
#include "heed/planner/grasp_planner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "heed/core/config.hpp"
#include "heed/planner/collision.hpp"

namespace heed::planner {

GraspPlannerOptions GraspPlannerOptions::from_config(const config::Config& c) {
  GraspPlannerOptions o;
  o.max_opening = c.number("twin.gripper.max_opening_m");
  o.opening_margin = c.number("planner.grasp.opening_margin_m");
  o.grasp_depth = c.number("task.grasp_depth_m");
  o.min_depth = c.number("planner.grasp.min_depth_m");
  o.depth_step = c.number("planner.grasp.depth_step_m");
  o.pregrasp_distance = c.number("task.pick.pre_grasp_height_m");
  o.top_margin = c.number("planner.grasp.side_top_margin_m");
  o.side_directions = c.integer("planner.grasp.cylinder_sides");
  o.top_rolls = c.integer("planner.grasp.cylinder_top_rolls");
  o.free_face_min = c.number("planner.grasp.free_face_min");
  o.collision_margin = c.number("planner.collision_margin_m");
  return o;
}

PlaceOptions PlaceOptions::from_config(const config::Config& c) {
  PlaceOptions o;
  o.wall_margin = c.number("planner.place.wall_margin_m");
  o.drop_height = c.number("planner.place.drop_m");
  o.grid_step = c.number("planner.place.grid_step_m");
  o.yaws = c.integer("planner.place.yaws");
  o.approach_height = c.number("task.place.above_m");
  o.clearance_band = c.number("planner.place.clearance_band_m");
  o.table_step = c.number("planner.place.table_step_m");
  o.reach = c.number("robot.reach_m");
  o.collision_margin = c.number("planner.collision_margin_m");
  return o;
}

double free_face_score(const Grasp& g, const Eigen::Vector3d& to_human) {
  const Eigen::Vector3d closing = g.tcp.linear().col(1);
  return 1.0 - std::max(std::abs(closing.dot(to_human)), std::max(0.0, -g.approach.dot(to_human)));
}

namespace {

// The vertical half extent and the horizontal bounding radius of `solid` turned by
// `rotation` (its axes in the world).
struct Extent {
  double half_up = 0.0;
  double radius = 0.0;  // horizontal, about the centre
};

Extent extent_of(const Solid& o, const Eigen::Matrix3d& rotation) {
  Extent e;
  if (o.shape == SolidShape::Box) {
    for (int k = 0; k < 3; ++k) e.half_up += 0.5 * std::abs(rotation(2, k)) * o.size[k];
    // The horizontal bounding circle of the box's corners.
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local(((corner & 1) ? 0.5 : -0.5) * o.size.x(), ((corner & 2) ? 0.5 : -0.5) * o.size.y(),
                                  ((corner & 4) ? 0.5 : -0.5) * o.size.z());
      e.radius = std::max(e.radius, (rotation * local).head<2>().norm());
    }
  } else if (o.shape == SolidShape::Cylinder) {
    const double az = std::abs(rotation(2, 2));
    const double sin_tilt = std::sqrt(std::max(0.0, 1.0 - az * az));
    e.half_up = az * 0.5 * o.size.z() + sin_tilt * o.size.x();
    e.radius = o.size.x() + sin_tilt * 0.5 * o.size.z();
  } else {
    e.half_up = e.radius = o.size.x();
  }
  return e;
}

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
  auto add = [&](const Eigen::Vector3d& approach, const Eigen::Vector3d& closing, double half_along,
                 double opening, const char* kind) {
    if (opening + options.opening_margin > options.max_opening) return;
    Grasp g;
    g.approach = approach.normalized();
    g.depth = std::min(options.grasp_depth, half_along);
    Eigen::Vector3d point = centre - g.approach * (half_along - g.depth);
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
        for (int roll = 0; roll < 4; ++roll) {
          // The closing axis: one of the two other box axes, both signs (4 rolls).
          const int other = (axis + 1 + roll % 2) % 3;
          const Eigen::Vector3d closing = (roll < 2 ? 1.0 : -1.0) * axes.col(other);
          add(-normal, closing, half, object.size[other], "box face");
        }
      }
  } else if (object.shape == SolidShape::Cylinder) {
    const Eigen::Vector3d axis = axes.col(2);
    const double radius = object.size.x();
    const double half_height = 0.5 * object.size.z();
    for (int k = 0; k < options.side_directions; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / options.side_directions;
      const Eigen::Vector3d radial = std::cos(angle) * axes.col(0) + std::sin(angle) * axes.col(1);
      add(-radial, axis.cross(radial), radius, 2 * radius, "cylinder side");
    }
    for (int k = 0; k < options.top_rolls; ++k) {
      const double angle = std::numbers::pi * k / options.top_rolls;
      const Eigen::Vector3d closing = std::cos(angle) * axes.col(0) + std::sin(angle) * axes.col(1);
      add(-axis, closing, half_height, 2 * radius, "cylinder top");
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

  // IK of `pose` from `seed`, then from the rest posture turned toward `toward` with
  // the wrist folded either way (side grasps and places need the tool horizontal).
  model::IkResult solve(const Eigen::Isometry3d& pose, const model::JointVector& seed, const Eigen::Vector3d& toward,
                        int attempts) const {
    model::IkResult r = kinematics->solve_pose(pose, seed);
    const double heading = std::atan2(toward.y(), toward.x());
    for (int attempt = 0; attempt < attempts && !r.converged; ++attempt) {
      model::JointVector s = kinematics->rest_posture();
      s[0] = heading;
      if (attempt == 1) { s[3] = 1.2; s[5] = 0.0; }
      if (attempt == 2) { s[3] = 1.6; s[5] = -0.6; }
      if (attempt == 3) { s[1] = 0.9; s[3] = 0.6; s[5] = 0.3; }
      r = kinematics->solve_pose(pose, kinematics->clamp(s));
    }
    return r;
  }

  // The object held with `in_tcp` presented with its centre at `point`, upright as it
  // is held and turned by one of `yaws` angles: a collision-free IK (against `checker`'s
  // scene, the held object included)?
  bool can_present(const HeldSolid& held, const Eigen::Isometry3d& held_pose, const Eigen::Vector3d& point,
                   const model::JointVector& seed, int yaws, CollisionChecker& checker) const {
    for (int k = 0; k < std::max(1, yaws); ++k) {
      Eigen::Isometry3d object = Eigen::Isometry3d::Identity();
      object.linear() = Eigen::AngleAxisd(2.0 * std::numbers::pi * k / std::max(1, yaws), Eigen::Vector3d::UnitZ())
                            .toRotationMatrix() *
                        held_pose.linear();
      object.translation() = point;
      const auto ik = solve(object * held.in_tcp.inverse(), seed, point, 2);
      if (ik.converged && checker.valid(ik.q)) return true;
    }
    return false;
  }
};

GraspPlanner::GraspPlanner(const model::RobotModel& model, const model::ArmKinematics& kinematics,
                           GraspPlannerOptions options)
    : impl_(std::make_unique<Impl>(model, kinematics, options)) {}
GraspPlanner::~GraspPlanner() = default;
const GraspPlannerOptions& GraspPlanner::options() const { return impl_->options; }

std::vector<Grasp> GraspPlanner::plan(const Solid& object, const PlanningScene& scene,
                                      const model::JointVector& seed, const HumanModel* receiver,
                                      const NextPose* next) {
  Impl& m = *impl_;
  PlanningScene others = scene;
  others.objects.erase(std::remove_if(others.objects.begin(), others.objects.end(),
                                      [&](const Solid& s) { return !object.id.empty() && s.id == object.id; }),
                       others.objects.end());
  others.held.reset();
  others.ignored_object.clear();
  PlanningScene all = others;
  all.objects.push_back(object);
  m.without_object.set_scene(others);
  m.with_object.set_scene(all);
  // The next pose is checked against the scene without the humans (they come to it).
  PlanningScene next_scene = others;
  next_scene.humans.clear();
  std::optional<CollisionChecker> next_checker;
  if (next && next->handover) next_checker.emplace(*m.model, *m.kinematics, m.options.collision_margin);
  PlaceOptions next_place = next ? next->place : PlaceOptions{};
  next_place.max_results = 1;

  Eigen::Vector3d to_human = Eigen::Vector3d::Zero();
  if (receiver) {
    to_human = receiver->pelvis - object.pose.translation();
    to_human.z() = 0.0;
    if (to_human.norm() > 1e-9) to_human.normalize();
  }
  const double step = std::max(1e-3, m.options.depth_step);
  std::vector<std::pair<double, Grasp>> ranked;
  for (Grasp g : grasp_candidates(object, m.options)) {
    model::IkResult pre = m.solve(g.pregrasp, seed, object.pose.translation(), 4);
    if (!pre.converged) continue;
    // The grasp, backed off along the approach while it collides (fingertips on the
    // table under a flat object) down to min_depth; the pre-grasp backs off with it.
    model::IkResult at = m.kinematics->solve_pose(g.tcp, pre.q);
    const double least = std::min(m.options.min_depth, g.depth);
    bool backed_off = false;
    while (at.converged && !m.without_object.valid(at.q) && g.depth - step >= least - 1e-9) {
      g.depth -= step;
      g.tcp.translation() -= g.approach * step;
      at = m.kinematics->solve_pose(g.tcp, at.q);
      backed_off = true;
    }
    if (!at.converged || !m.without_object.valid(at.q)) continue;
    if (backed_off) {
      g.pregrasp = g.tcp;
      g.pregrasp.translation() -= g.approach * m.options.pregrasp_distance;
      pre = m.kinematics->solve_pose(g.pregrasp, pre.q);
      if (!pre.converged) continue;
    }
    if (!m.with_object.valid(pre.q)) continue;
    g.q = at.q;
    g.q_pregrasp = pre.q;
    g.clearance = m.without_object.clearance(at.q);
    if (next && (next->container || next->support || next->handover)) {
      HeldSolid held;
      held.solid = object;
      held.in_tcp = g.tcp.inverse() * object.pose;
      bool can = false;
      if (next->container || next->support) {
        if (next->container) can = !place(*next->container, held, next_scene, at.q, next_place).empty();
        if (!can && next->support) {
          const Eigen::Vector3d near = next->container ? next->container->pose.translation() : object.pose.translation();
          can = !place_on(*next->support, held, next_scene, at.q, near, next_place).empty();
        }
      } else {
        PlanningScene with_held = next_scene;
        with_held.held = held;
        next_checker->set_scene(with_held);
        can = m.can_present(held, object.pose, *next->handover, at.q, next_place.yaws, *next_checker);
      }
      if (!can) continue;
    }
    // Rank: with a receiver, a free face first; then clearance.
    g.free_face = receiver ? free_face_score(g, to_human) : 0.0;
    const bool free = receiver && g.free_face >= m.options.free_face_min;
    ranked.emplace_back((free ? 1e3 : 0.0) + g.clearance, g);
  }
  // plan() may have set the checkers' scenes for the next pose: the scene is rebuilt
  // on the next call anyway.
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Grasp> grasps;
  grasps.reserve(ranked.size());
  for (auto& [key, g] : ranked) grasps.push_back(std::move(g));
  return grasps;
}

namespace {

// The top, in the container's frame, of what stands inside it under a footprint of
// `radius` about `local` (x, y in the container's frame); `floor` when nothing does.
double support_height(const Solid& container, const PlanningScene& scene, const Eigen::Vector3d& local, double radius,
                      double floor) {
  double top = floor;
  const Eigen::Isometry3d to_local = container.pose.inverse();
  for (const Solid& o : scene.objects) {
    const Eigen::Vector3d centre = to_local * o.pose.translation();
    if (std::abs(centre.x()) > 0.5 * container.size.x() || std::abs(centre.y()) > 0.5 * container.size.y()) continue;
    const Extent e = extent_of(o, to_local.linear() * o.pose.linear());
    if ((centre.head<2>() - local.head<2>()).norm() >= radius + e.radius) continue;
    top = std::max(top, centre.z() + e.half_up);
  }
  return top;
}

}  // namespace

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
  const Extent e = extent_of(o, tilt);
  const Eigen::Vector3d size = container.size;
  const double free_x = 0.5 * size.x() - options.wall_thickness - options.wall_margin - e.radius;
  const double free_y = 0.5 * size.y() - options.wall_thickness - options.wall_margin - e.radius;
  std::vector<PlacePose> places;
  if (free_x < 0.0 || free_y < 0.0) return places;  // the object does not fit
  const double floor_top = -0.5 * size.z() + options.wall_thickness;
  const int nx = static_cast<int>(std::floor(free_x / options.grid_step));
  const int ny = static_cast<int>(std::floor(free_y / options.grid_step));
  std::vector<std::pair<double, PlacePose>> ranked;
  for (int ix = -nx; ix <= nx; ++ix)
    for (int iy = -ny; iy <= ny; ++iy) {
      Eigen::Vector3d local(ix * options.grid_step, iy * options.grid_step, 0.0);
      local.z() = support_height(container, scene, local, e.radius, floor_top) + e.half_up + options.drop_height;
      for (int k = 0; k < std::max(1, options.yaws); ++k) {
        PlacePose p;
        p.object = Eigen::Isometry3d::Identity();
        p.object.translation() = container.pose * local;
        const double yaw = 2.0 * std::numbers::pi * k / std::max(1, options.yaws);
        p.object.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
        p.tcp = p.object * held.in_tcp.inverse();
        p.pre_place = p.tcp;
        p.pre_place.translation().z() += options.approach_height;
        const model::IkResult pre = m.solve(p.pre_place, seed, container.pose.translation(), 2);
        if (!pre.converged) continue;
        const auto at = m.kinematics->solve_pose(p.tcp, pre.q);
        if (!at.converged) continue;
        if (!checker.valid(at.q) || !checker.valid(pre.q)) continue;
        p.q = at.q;
        p.q_pre_place = pre.q;
        p.clearance = checker.clearance(at.q);
        if (options.max_results > 0) {
          places.push_back(p);
          if (static_cast<int>(places.size()) >= options.max_results) return places;
          continue;
        }
        // Clearance first (in bands, so that the centre wins ties).
        const double key = std::floor(p.clearance / options.clearance_band) - 1e-3 * local.head<2>().norm();
        ranked.emplace_back(key, p);
      }
    }
  if (options.max_results > 0) return places;
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  places.reserve(ranked.size());
  for (auto& [key, p] : ranked) places.push_back(p);
  return places;
}

std::vector<PlacePose> GraspPlanner::place_on(const Solid& support, const HeldSolid& held, const PlanningScene& scene,
                                              const model::JointVector& seed, const Eigen::Vector3d& near,
                                              const PlaceOptions& options) {
  Impl& m = *impl_;
  PlanningScene with_held = scene;
  with_held.held = held;
  CollisionChecker checker(*m.model, *m.kinematics, options.collision_margin);
  checker.set_scene(with_held);
  const Eigen::Matrix3d tilt = (m.kinematics->tcp_pose(seed) * held.in_tcp).linear();
  const Extent e = extent_of(held.solid, tilt);
  const Eigen::Isometry3d to_local = support.pose.inverse();
  const double half_x = 0.5 * support.size.x() - e.radius;
  const double half_y = 0.5 * support.size.y() - e.radius;
  std::vector<PlacePose> places;
  if (half_x < 0.0 || half_y < 0.0 || !(options.table_step > 0.0)) return places;
  const int nx = static_cast<int>(std::floor(half_x / options.table_step));
  const int ny = static_cast<int>(std::floor(half_y / options.table_step));
  const double top = 0.5 * support.size.z();
  std::vector<std::pair<double, PlacePose>> ranked;
  for (int ix = -nx; ix <= nx; ++ix)
    for (int iy = -ny; iy <= ny; ++iy) {
      const Eigen::Vector3d local(ix * options.table_step, iy * options.table_step, top + e.half_up + options.drop_height);
      const Eigen::Vector3d centre = support.pose * local;
      if (centre.head<2>().norm() > options.reach) continue;
      // Clear of what stands on the table (footprints), before any IK.
      bool blocked = false;
      for (const Solid& o : scene.objects) {
        const Eigen::Vector3d at = to_local * o.pose.translation();
        const Extent oe = extent_of(o, to_local.linear() * o.pose.linear());
        if ((at.head<2>() - local.head<2>()).norm() < e.radius + oe.radius + options.wall_margin) blocked = true;
      }
      for (const Solid& c : scene.containers) {
        const Eigen::Vector3d at = to_local * c.pose.translation();
        if (std::abs(at.x() - local.x()) < 0.5 * c.size.x() + e.radius + options.wall_margin &&
            std::abs(at.y() - local.y()) < 0.5 * c.size.y() + e.radius + options.wall_margin)
          blocked = true;
      }
      if (blocked) continue;
      for (int k = 0; k < std::max(1, options.yaws); ++k) {
        PlacePose p;
        p.object = Eigen::Isometry3d::Identity();
        p.object.translation() = centre;
        const double yaw = 2.0 * std::numbers::pi * k / std::max(1, options.yaws);
        p.object.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
        p.tcp = p.object * held.in_tcp.inverse();
        p.pre_place = p.tcp;
        p.pre_place.translation().z() += options.approach_height;
        const model::IkResult pre = m.solve(p.pre_place, seed, centre, 2);
        if (!pre.converged) continue;
        const auto at = m.kinematics->solve_pose(p.tcp, pre.q);
        if (!at.converged || !checker.valid(at.q) || !checker.valid(pre.q)) continue;
        p.q = at.q;
        p.q_pre_place = pre.q;
        p.clearance = checker.clearance(at.q);
        if (options.max_results > 0) {  // any will do (a grasp's accessibility check)
          places.push_back(p);
          if (static_cast<int>(places.size()) >= options.max_results) return places;
          break;
        }
        const double key = std::floor(p.clearance / options.clearance_band) - 1e-3 * (centre - near).head<2>().norm();
        ranked.emplace_back(key, p);
        break;  // one yaw per position: the first the arm reaches
      }
    }
  if (options.max_results > 0) return places;
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (auto& [key, p] : ranked) places.push_back(p);
  return places;
}

}  // namespace heed::planner

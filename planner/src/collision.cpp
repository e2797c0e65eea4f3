// FCL collision checking of the arm (see collision.hpp).
#include "heed/planner/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>

namespace heed::planner {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

Geometry make_geometry(SolidShape shape, const Eigen::Vector3d& size, double inflate) {
  switch (shape) {
    case SolidShape::Box:
      return std::make_shared<fcl::Boxd>(size.x() + 2 * inflate, size.y() + 2 * inflate,
                                         size.z() + 2 * inflate);
    case SolidShape::Cylinder:
      return std::make_shared<fcl::Cylinderd>(size.x() + inflate, size.z() + 2 * inflate);
    case SolidShape::Sphere:
      return std::make_shared<fcl::Sphered>(size.x() + inflate);
  }
  return nullptr;
}

double bounding_radius(SolidShape shape, const Eigen::Vector3d& size) {
  switch (shape) {
    case SolidShape::Box: return 0.5 * size.norm();
    case SolidShape::Cylinder: return std::hypot(size.x(), 0.5 * size.z());
    case SolidShape::Sphere: return size.x();
  }
  return 0.0;
}

SolidShape from_model(model::ShapeType type) {
  switch (type) {
    case model::ShapeType::Box: return SolidShape::Box;
    case model::ShapeType::Cylinder: return SolidShape::Cylinder;
    case model::ShapeType::Sphere: return SolidShape::Sphere;
  }
  return SolidShape::Box;
}

struct Obstacle {
  std::unique_ptr<fcl::CollisionObjectd> inflated;  // for collide (margin added)
  std::unique_ptr<fcl::CollisionObjectd> exact;     // for clearance
  Eigen::Vector3d centre;
  double radius = 0.0;  // bounding sphere of the exact shape
  bool human = false;
  bool fixture = false;
};

struct RobotShape {
  int link = -1;  // -1: the held object
  Eigen::Isometry3d in_link = Eigen::Isometry3d::Identity();
  std::unique_ptr<fcl::CollisionObjectd> object;
  double radius = 0.0;
  bool skip_fixtures = false;
};

Obstacle make_obstacle(SolidShape shape, const Eigen::Vector3d& size, const Eigen::Isometry3d& pose,
                       double margin) {
  Obstacle o;
  o.inflated = std::make_unique<fcl::CollisionObjectd>(make_geometry(shape, size, margin), pose);
  o.exact = std::make_unique<fcl::CollisionObjectd>(make_geometry(shape, size, 0.0), pose);
  o.inflated->computeAABB();
  o.exact->computeAABB();
  o.centre = pose.translation();
  o.radius = bounding_radius(shape, size);
  return o;
}

Obstacle make_capsule(const geometry::Capsule& c, double margin) {
  const Eigen::Vector3d axis = c.b - c.a;
  const double length = axis.norm();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = c.centre();
  if (length > 1e-9)
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length)
                        .toRotationMatrix();
  Obstacle o;
  o.inflated = std::make_unique<fcl::CollisionObjectd>(
      std::make_shared<fcl::Capsuled>(c.radius + margin, length), pose);
  o.exact = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(c.radius, length), pose);
  o.inflated->computeAABB();
  o.exact->computeAABB();
  o.centre = c.centre();
  o.radius = 0.5 * length + c.radius;
  o.human = true;
  return o;
}

}  // namespace

struct CollisionChecker::Impl {
  const model::ArmKinematics* kinematics = nullptr;
  double margin = 0.0;
  std::vector<RobotShape> robot;   // from the URDF
  std::optional<RobotShape> held;
  std::vector<Obstacle> obstacles;
  model::ArmFrames frames;
  std::vector<Eigen::Isometry3d> link_pose;  // per robot shape, scratch
  long checks = 0;

  void place(const model::JointVector& q) {
    kinematics->frames(q, frames);
    for (std::size_t i = 0; i < robot.size(); ++i) {
      const Eigen::Isometry3d pose = kinematics->link_pose(frames, robot[i].link) * robot[i].in_link;
      robot[i].object->setTransform(pose);
      robot[i].object->computeAABB();
    }
    if (held) {
      const Eigen::Isometry3d pose = kinematics->link_pose(frames, kinematics->tip_link()) * held->in_link;
      held->object->setTransform(pose);
      held->object->computeAABB();
    }
  }

  template <class Fn>
  void for_each_pair(Fn&& fn, bool humans_only) {
    auto visit = [&](RobotShape& shape) {
      const Eigen::Vector3d centre = shape.object->getTranslation();
      for (auto& o : obstacles) {
        if (humans_only && !o.human) continue;
        if (shape.skip_fixtures && o.fixture) continue;
        if (!fn(shape, o, (centre - o.centre).norm() - shape.radius - o.radius)) return false;
      }
      return true;
    };
    for (auto& shape : robot)
      if (!visit(shape)) return;
    if (held) visit(*held);
  }
};

CollisionChecker::CollisionChecker(const model::RobotModel& model,
                                   const model::ArmKinematics& kinematics, double margin)
    : impl_(std::make_unique<Impl>()) {
  impl_->kinematics = &kinematics;
  impl_->margin = margin;
  const int link_1 = model.arm_joint(0).child_link;
  for (int l = 0; l < static_cast<int>(model.links().size()); ++l) {
    for (const auto& c : model.link(l).collisions) {
      RobotShape s;
      s.link = l;
      s.in_link = c.pose;
      const SolidShape shape = from_model(c.type);
      s.object = std::make_unique<fcl::CollisionObjectd>(make_geometry(shape, c.size, 0.0));
      s.radius = bounding_radius(shape, c.size);
      s.skip_fixtures = l == model.root_link() || l == link_1;
      impl_->robot.push_back(std::move(s));
    }
  }
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

double CollisionChecker::margin() const { return impl_->margin; }
long CollisionChecker::checks() const { return impl_->checks; }

void CollisionChecker::set_scene(const PlanningScene& scene) {
  auto& obstacles = impl_->obstacles;
  obstacles.clear();
  for (const auto& f : scene.fixtures) {
    obstacles.push_back(make_obstacle(f.shape, f.size, f.pose, impl_->margin));
    obstacles.back().fixture = true;
  }
  for (const auto& o : scene.objects)
    if (o.id.empty() || o.id != scene.ignored_object)
      obstacles.push_back(make_obstacle(o.shape, o.size, o.pose, impl_->margin));
  for (const auto& h : scene.humans)
    for (const auto& c : h.body) obstacles.push_back(make_capsule(c, impl_->margin));
  impl_->held.reset();
  if (scene.held) {
    RobotShape s;
    s.link = -1;
    s.in_link = scene.held->in_tcp;
    s.object = std::make_unique<fcl::CollisionObjectd>(
        make_geometry(scene.held->solid.shape, scene.held->solid.size, 0.0));
    s.radius = bounding_radius(scene.held->solid.shape, scene.held->solid.size);
    impl_->held = std::move(s);
  }
}

bool CollisionChecker::valid(const model::JointVector& q) {
  ++impl_->checks;
  if (!impl_->kinematics->within_limits(q)) return false;
  impl_->place(q);
  bool free = true;
  const double margin = impl_->margin;
  impl_->for_each_pair(
      [&](RobotShape& shape, Obstacle& o, double sphere_gap) {
        if (sphere_gap > margin) return true;
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        fcl::collide(shape.object.get(), o.inflated.get(), request, result);
        free = !result.isCollision();
        return free;
      },
      false);
  return free;
}

bool CollisionChecker::segment_valid(const model::JointVector& a, const model::JointVector& b,
                                     double step) {
  const double span = (b - a).cwiseAbs().maxCoeff();
  const int n = std::max(1, static_cast<int>(std::ceil(span / step)));
  if (!valid(b)) return false;
  // Coarse to fine (each index an odd multiple of exactly one stride): a collision in
  // the middle is found sooner than by a sweep.
  int top = 1;
  while (top * 2 < n) top *= 2;
  for (int stride = top; stride >= 1; stride /= 2)
    for (int i = stride; i < n; i += 2 * stride)
      if (!valid(a + (b - a) * (static_cast<double>(i) / n))) return false;
  return valid(a);
}

double CollisionChecker::clearance(const model::JointVector& q, bool humans_only) {
  impl_->place(q);
  double best = std::numeric_limits<double>::infinity();
  impl_->for_each_pair(
      [&](RobotShape& shape, Obstacle& o, double sphere_gap) {
        if (sphere_gap >= best) return true;
        fcl::DistanceRequestd request;
        fcl::DistanceResultd result;
        fcl::distance(shape.object.get(), o.exact.get(), request, result);
        best = std::min(best, std::max(0.0, result.min_distance));
        return true;
      },
      humans_only);
  return best;
}

}  // namespace heed::planner

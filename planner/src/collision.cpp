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

// How an obstacle is culled (and, for a robot sphere, decided) without FCL: the exact
// distance from a point to a box or a capsule axis is a few multiplications, and the
// table's bounding sphere (1.1 m) would otherwise send every link to FCL every check.
enum class CullKind { Sphere, Box, Capsule };

struct Obstacle {
  std::unique_ptr<fcl::CollisionObjectd> inflated;  // for collide (margin added)
  std::unique_ptr<fcl::CollisionObjectd> exact;     // for clearance
  Eigen::Vector3d centre;
  double radius = 0.0;  // bounding sphere of the exact shape
  CullKind cull = CullKind::Sphere;
  Eigen::Matrix3d axes_t = Eigen::Matrix3d::Identity();  // Box: world → box axes
  Eigen::Vector3d half = Eigen::Vector3d::Zero();         // Box: half extents (exact)
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // Capsule axis
  double capsule_radius = 0.0;
  bool human = false;
  bool fixture = false;

  double inflate = 0.0;  // the margin the inflated FCL object adds
  // World AABB of the inflated shape: a sphere outside it is culled with six compares.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(-1e9), hi = Eigen::Vector3d::Constant(1e9);

  bool sphere_outside_box(const Eigen::Vector3d& c, double r) const {
    return (c.array() + r < lo.array()).any() || (c.array() - r > hi.array()).any();
  }

  // Distance from p to the exact shape, or (grown) to the inflated one that
  // collide() tests (a box grown by the margin keeps its sharp edges, as FCL's does).
  // Exact for boxes and capsules; a lower bound for the other kinds.
  double distance_to(const Eigen::Vector3d& p, bool grown) const {
    const double pad = grown ? inflate : 0.0;
    switch (cull) {
      case CullKind::Box: {
        const Eigen::Vector3d local = axes_t * (p - centre);
        return (local.cwiseAbs() - half - Eigen::Vector3d::Constant(pad)).cwiseMax(0.0).norm();
      }
      case CullKind::Capsule: {
        const Eigen::Vector3d ab = b - a;
        const double len2 = ab.squaredNorm();
        const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        return std::max(0.0, (a + t * ab - p).norm() - capsule_radius - pad);
      }
      case CullKind::Sphere: break;
    }
    // The bounding sphere of a cylinder grown by `pad` in radius and half height.
    return std::max(0.0, (p - centre).norm() - radius - 1.5 * pad);
  }
};

struct RobotShape {
  int link = -1;  // -1: the held object
  Eigen::Isometry3d in_link = Eigen::Isometry3d::Identity();
  // The shape's pose is frames.link[anchor] * offset (anchor -1: offset is the pose).
  int anchor = -1;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  std::unique_ptr<fcl::CollisionObjectd> object;
  double radius = 0.0;
  bool sphere = false;  // exact sphere: decided without FCL against boxes and capsules
  bool skip_fixtures = false;
};

Obstacle make_obstacle(SolidShape shape, const Eigen::Vector3d& size, const Eigen::Isometry3d& pose,
                       double margin) {
  Obstacle o;
  o.inflated = std::make_unique<fcl::CollisionObjectd>(make_geometry(shape, size, margin), pose);
  o.exact = std::make_unique<fcl::CollisionObjectd>(make_geometry(shape, size, 0.0), pose);
  o.inflated->computeAABB();
  o.exact->computeAABB();
  o.lo = o.inflated->getAABB().min_;
  o.hi = o.inflated->getAABB().max_;
  o.centre = pose.translation();
  o.radius = bounding_radius(shape, size);
  o.inflate = margin;
  if (shape == SolidShape::Box) {
    o.cull = CullKind::Box;
    o.axes_t = pose.linear().transpose();
    o.half = 0.5 * size;
  } else if (shape == SolidShape::Sphere) {
    o.cull = CullKind::Capsule;  // a capsule of length 0
    o.a = o.b = o.centre;
    o.capsule_radius = size.x();
  }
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
  o.lo = c.a.cwiseMin(c.b) - Eigen::Vector3d::Constant(c.radius + margin);
  o.hi = c.a.cwiseMax(c.b) + Eigen::Vector3d::Constant(c.radius + margin);
  o.centre = c.centre();
  o.radius = 0.5 * length + c.radius;
  o.inflate = margin;
  o.cull = CullKind::Capsule;
  o.a = c.a;
  o.b = c.b;
  o.capsule_radius = c.radius;
  o.human = true;
  return o;
}

}  // namespace

struct CollisionChecker::Impl {
  const model::ArmKinematics* kinematics = nullptr;
  double margin = 0.0;
  std::vector<RobotShape> robot;   // from the URDF
  std::optional<RobotShape> held;
  int tip_anchor = -1;
  Eigen::Isometry3d tip_offset = Eigen::Isometry3d::Identity();
  std::vector<Obstacle> obstacles;
  model::ArmFrames frames;
  model::JointVector frames_q = model::JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
  long checks = 0;

  // Forward kinematics of q, reused while q does not change (the planner's cost and
  // the validity check of one state share it).
  const model::ArmFrames& frames_of(const model::JointVector& q) {
    if (!(q.array() == frames_q.array()).all()) {
      kinematics->frames(q, frames);
      frames_q = q;
    }
    return frames;
  }

  Eigen::Isometry3d pose_of(const RobotShape& shape) const {
    return shape.anchor < 0 ? shape.offset : frames.link[static_cast<std::size_t>(shape.anchor)] * shape.offset;
  }
  Eigen::Vector3d centre_of(const RobotShape& shape) const {
    if (shape.anchor < 0) return shape.offset.translation();
    const Eigen::Isometry3d& l = frames.link[static_cast<std::size_t>(shape.anchor)];
    return l.translation() + l.linear() * shape.offset.translation();
  }
  void place(RobotShape& shape) const {
    shape.object->setTransform(pose_of(shape));
    shape.object->computeAABB();
  }

  // fn(shape, obstacle, gap, need_fcl) for every pair; fn returns false to stop. gap
  // is the distance from the shape's bounding sphere to the obstacle (inflated by the
  // margin when `inflated`): a lower bound of the shape's distance, exact when the
  // shape is a sphere and the obstacle a box or a capsule. need_fcl() places the
  // shape's FCL object (once per call).
  template <class Fn>
  void for_each_pair(Fn&& fn, bool humans_only, bool inflated) {
    auto visit = [&](RobotShape& shape) {
      const Eigen::Vector3d centre = centre_of(shape);
      bool placed = false;
      auto need_fcl = [&] {
        if (!placed) place(shape);
        placed = true;
      };
      for (auto& o : obstacles) {
        if (humans_only && !o.human) continue;
        if (shape.skip_fixtures && o.fixture) continue;
        if (inflated && o.sphere_outside_box(centre, shape.radius)) continue;
        if (!fn(shape, o, o.distance_to(centre, inflated) - shape.radius, need_fcl)) return false;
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
  // The arm joint a link moves with (-1: fixed to the base).
  auto anchor_of = [&](int link) {
    for (int l = link; l >= 0 && model.link(l).parent_joint >= 0;) {
      const int joint = model.link(l).parent_joint;
      for (int i = 0; i < model::kArmDof; ++i)
        if (model.arm_joints()[static_cast<std::size_t>(i)] == joint) return i;
      l = model.joint(joint).parent_link;
    }
    return -1;
  };
  model::ArmFrames zero;
  kinematics.frames(model::JointVector::Zero(), zero);
  auto offset_of = [&](int anchor, const Eigen::Isometry3d& pose_at_zero) {
    return anchor < 0 ? pose_at_zero : zero.link[static_cast<std::size_t>(anchor)].inverse() * pose_at_zero;
  };
  for (int l = 0; l < static_cast<int>(model.links().size()); ++l) {
    for (const auto& c : model.link(l).collisions) {
      RobotShape s;
      s.link = l;
      s.in_link = c.pose;
      s.anchor = anchor_of(l);
      s.offset = offset_of(s.anchor, kinematics.link_pose(zero, l) * c.pose);
      const SolidShape shape = from_model(c.type);
      s.object = std::make_unique<fcl::CollisionObjectd>(make_geometry(shape, c.size, 0.0));
      s.radius = bounding_radius(shape, c.size);
      s.sphere = shape == SolidShape::Sphere;
      s.skip_fixtures = l == model.root_link() || l == link_1;
      impl_->robot.push_back(std::move(s));
    }
  }
  impl_->tip_anchor = anchor_of(kinematics.tip_link());
  impl_->tip_offset = offset_of(impl_->tip_anchor, kinematics.link_pose(zero, kinematics.tip_link()));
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
    s.anchor = impl_->tip_anchor;
    s.offset = impl_->tip_offset * scene.held->in_tcp;
    s.object = std::make_unique<fcl::CollisionObjectd>(
        make_geometry(scene.held->solid.shape, scene.held->solid.size, 0.0));
    s.radius = bounding_radius(scene.held->solid.shape, scene.held->solid.size);
    s.sphere = scene.held->solid.shape == SolidShape::Sphere;
    impl_->held = std::move(s);
  }
}

const model::ArmFrames& CollisionChecker::frames(const model::JointVector& q) { return impl_->frames_of(q); }

bool CollisionChecker::valid(const model::JointVector& q) {
  ++impl_->checks;
  if (!impl_->kinematics->within_limits(q)) return false;
  impl_->frames_of(q);
  bool free = true;
  impl_->for_each_pair(
      [&](RobotShape& shape, Obstacle& o, double gap, auto& need_fcl) {
        if (gap > 0.0) return true;
        // A sphere against a box or a capsule: the gap is exact.
        if (shape.sphere && o.cull != CullKind::Sphere) {
          free = false;
          return false;
        }
        need_fcl();
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        fcl::collide(shape.object.get(), o.inflated.get(), request, result);
        free = !result.isCollision();
        return free;
      },
      false, true);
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

double CollisionChecker::penetration(const model::JointVector& q) {
  impl_->frames_of(q);
  double total = 0.0;
  impl_->for_each_pair(
      [&](RobotShape& shape, Obstacle& o, double gap, auto& need_fcl) {
        if (gap > 0.0) return true;
        if (shape.sphere && o.cull != CullKind::Sphere) {  // exact for a sphere
          total += -gap;
          return true;
        }
        need_fcl();
        fcl::CollisionRequestd request(1, true);  // one contact, with its depth
        fcl::CollisionResultd result;
        fcl::collide(shape.object.get(), o.inflated.get(), request, result);
        if (result.isCollision()) {
          double depth = 0.0;
          for (std::size_t i = 0; i < result.numContacts(); ++i)
            depth = std::max(depth, result.getContact(i).penetration_depth);
          total += std::max(depth, 1e-6);  // touching counts, however shallow
        }
        return true;
      },
      false, true);
  return total;
}

double CollisionChecker::clearance(const model::JointVector& q, bool humans_only) {
  impl_->frames_of(q);
  double best = std::numeric_limits<double>::infinity();
  impl_->for_each_pair(
      [&](RobotShape& shape, Obstacle& o, double gap, auto& need_fcl) {
        if (gap >= best) return true;
        if (shape.sphere && o.cull != CullKind::Sphere) {  // exact for a sphere
          best = std::min(best, std::max(0.0, gap));
          return true;
        }
        need_fcl();
        fcl::DistanceRequestd request;
        fcl::DistanceResultd result;
        fcl::distance(shape.object.get(), o.exact.get(), request, result);
        best = std::min(best, std::max(0.0, result.min_distance));
        return true;
      },
      humans_only, false);
  return best;
}

bool CollisionChecker::clear_of_humans(const model::JointVector& q, double distance) {
  impl_->frames_of(q);
  bool clear = true;
  impl_->for_each_pair(
      [&](RobotShape& shape, Obstacle& o, double gap, auto& need_fcl) {
        if (gap >= distance) return true;
        if (shape.sphere && o.cull != CullKind::Sphere) {  // exact for a sphere
          clear = false;
          return false;
        }
        need_fcl();
        fcl::DistanceRequestd request;
        fcl::DistanceResultd result;
        fcl::distance(shape.object.get(), o.exact.get(), request, result);
        clear = result.min_distance >= distance;
        return clear;
      },
      true, false);
  return clear;
}

}  // namespace heed::planner

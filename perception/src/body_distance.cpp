#include "heed/perception/body_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>

namespace heed::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Pose placing a z-axis primitive of length |b − a| between a and b.
Eigen::Isometry3d segment_pose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = 0.5 * (a + b);
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  if (length > 1e-12)
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d / length).toRotationMatrix();
  return pose;
}

struct RobotShape {
  int link = -1;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();  // shape pose in the link frame
  double bounding_radius = 0.0;                              // about the shape's centre
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
};

double shape_bounding_radius(model::ShapeType type, const Eigen::Vector3d& size) {
  switch (type) {
    case model::ShapeType::Box: return 0.5 * size.norm();
    case model::ShapeType::Cylinder: return std::hypot(size.x(), 0.5 * size.z());
    case model::ShapeType::Sphere: return size.x();
  }
  return 0.0;
}

std::shared_ptr<fcl::CollisionGeometryd> make_geometry(model::ShapeType type, const Eigen::Vector3d& size) {
  switch (type) {
    case model::ShapeType::Box: return std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
    case model::ShapeType::Cylinder: return std::make_shared<fcl::Cylinderd>(size.x(), size.z());
    case model::ShapeType::Sphere: return std::make_shared<fcl::Sphered>(size.x());
  }
  return nullptr;
}

struct Candidate {
  double lower_bound;
  int robot;   // index into the placed robot shapes
  int human;   // index into the capsules
};

}  // namespace

struct BodyDistance::Impl {
  const model::ArmKinematics* kinematics = nullptr;
  std::vector<RobotShape> shapes;
  // Scratch, reused between queries.
  std::vector<fcl::CollisionObjectd> robot_objects;
  std::vector<Eigen::Vector3d> robot_centres;
  std::vector<double> robot_radii;
  std::vector<Candidate> candidates;
  std::vector<std::shared_ptr<fcl::Capsuled>> capsule_geometry;
  model::ArmFrames frames;
  fcl::DistanceRequestd request;

  void place_robot(const model::JointVector& q, const HeldObject* held, const model::GripperVector& gripper) {
    kinematics->frames(q, frames);
    robot_objects.clear();
    robot_centres.clear();
    robot_radii.clear();
    int cached_link = -2;
    Eigen::Isometry3d link_pose = Eigen::Isometry3d::Identity();
    for (const RobotShape& s : shapes) {
      if (s.link != cached_link) {
        link_pose = kinematics->link_pose(frames, s.link, gripper);
        cached_link = s.link;
      }
      const Eigen::Isometry3d world = link_pose * s.local;
      robot_objects.emplace_back(s.geometry, world.linear(), world.translation());
      robot_centres.push_back(world.translation());
      robot_radii.push_back(s.bounding_radius);
    }
    if (held) {
      const Eigen::Vector3d size = held->size;
      std::shared_ptr<fcl::CollisionGeometryd> g;
      double r = 0.0;
      if (held->shape == msg::ObjectShape::Cylinder) {
        g = std::make_shared<fcl::Cylinderd>(size.x(), size.z());
        r = std::hypot(size.x(), 0.5 * size.z());
      } else {
        g = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
        r = 0.5 * size.norm();
      }
      robot_objects.emplace_back(g, held->pose.linear(), held->pose.translation());
      robot_centres.push_back(held->pose.translation());
      robot_radii.push_back(r);
    }
  }

  BodyDistanceResult query(std::span<const Capsule> human, bool cull) {
    BodyDistanceResult best;
    best.distance = kInf;
    if (human.empty() || robot_objects.empty()) return best;
    // Human capsules as FCL objects (geometry reused when the radius/length match is
    // not worth tracking: a capsule is two doubles, allocation is the cost here, so
    // the shared_ptrs are kept and their parameters updated in place).
    if (capsule_geometry.size() < human.size()) capsule_geometry.resize(human.size());
    candidates.clear();
    for (std::size_t h = 0; h < human.size(); ++h) {
      const Capsule& c = human[h];
      const double length = (c.b - c.a).norm();
      auto& g = capsule_geometry[h];
      if (!g) g = std::make_shared<fcl::Capsuled>(c.radius, length);
      g->radius = c.radius;
      g->lz = length;
      g->computeLocalAABB();
      for (std::size_t r = 0; r < robot_objects.size(); ++r) {
        // The shape lies within its bounding sphere: the sphere's distance to the
        // capsule is a lower bound of the shape's.
        const double lb = geometry::point_segment_distance(robot_centres[r], c.a, c.b) - robot_radii[r] - c.radius;
        candidates.push_back({lb, static_cast<int>(r), static_cast<int>(h)});
      }
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& x, const Candidate& y) { return x.lower_bound < y.lower_bound; });
    for (const Candidate& cand : candidates) {
      if (cull && cand.lower_bound >= best.distance) break;
      const Capsule& c = human[static_cast<std::size_t>(cand.human)];
      const Eigen::Isometry3d pose = segment_pose(c.a, c.b);
      fcl::CollisionObjectd capsule(capsule_geometry[static_cast<std::size_t>(cand.human)], pose.linear(),
                                    pose.translation());
      fcl::DistanceResultd result;
      fcl::distance(&robot_objects[static_cast<std::size_t>(cand.robot)], &capsule, request, result);
      ++best.narrow_phase_queries;
      const double d = std::max(0.0, result.min_distance);
      if (d < best.distance) {
        best.distance = d;
        best.robot_point = result.nearest_points[0];
        best.human_point = result.nearest_points[1];
      }
      if (best.distance <= 0.0) break;
    }
    return best;
  }
};

BodyDistance::BodyDistance(const model::RobotModel& model, const model::ArmKinematics& kinematics)
    : impl_(std::make_unique<Impl>()) {
  impl_->kinematics = &kinematics;
  for (int l = 0; l < static_cast<int>(model.links().size()); ++l) {
    for (const model::CollisionShape& c : model.link(l).collisions) {
      RobotShape s;
      s.link = l;
      s.local = c.pose;
      s.bounding_radius = shape_bounding_radius(c.type, c.size);
      s.geometry = make_geometry(c.type, c.size);
      if (s.geometry) impl_->shapes.push_back(std::move(s));
    }
  }
  impl_->request.enable_nearest_points = true;
  impl_->request.gjk_solver_type = fcl::GST_INDEP;
  impl_->robot_objects.reserve(impl_->shapes.size() + 1);
}

BodyDistance::~BodyDistance() = default;
BodyDistance::BodyDistance(BodyDistance&&) noexcept = default;
BodyDistance& BodyDistance::operator=(BodyDistance&&) noexcept = default;

int BodyDistance::robot_shape_count() const { return static_cast<int>(impl_->shapes.size()); }

BodyDistanceResult BodyDistance::distance(const model::JointVector& q, std::span<const Capsule> human,
                                          const HeldObject* held, const model::GripperVector& gripper) {
  impl_->place_robot(q, held, gripper);
  return impl_->query(human, true);
}

BodyDistanceResult BodyDistance::distance_all_pairs(const model::JointVector& q, std::span<const Capsule> human,
                                                    const HeldObject* held,
                                                    const model::GripperVector& gripper) {
  impl_->place_robot(q, held, gripper);
  return impl_->query(human, false);
}

double capsule_capsule_distance_fcl(const Capsule& first, const Capsule& second) {
  auto make = [](const Capsule& c) {
    const Eigen::Isometry3d pose = segment_pose(c.a, c.b);
    return fcl::CollisionObjectd(std::make_shared<fcl::Capsuled>(c.radius, (c.b - c.a).norm()), pose.linear(),
                                 pose.translation());
  };
  fcl::CollisionObjectd a = make(first), b = make(second);
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  fcl::DistanceResultd result;
  fcl::distance(&a, &b, request, result);
  return std::max(0.0, result.min_distance);
}

}  // namespace heed::perception

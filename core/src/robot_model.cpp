// Loading the robot description from URDF with urdfdom (see robot_model.hpp).
#include "heed/core/robot_model.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include <urdf_parser/urdf_parser.h>

#include "heed/core/config.hpp"

namespace heed::model {
namespace {

constexpr double kDeg = M_PI / 180.0;

[[noreturn]] void fail(std::string_view origin, const std::string& problem) {
  throw RobotModelError(std::string(origin) + ": " + problem);
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  t.linear() = q.normalized().toRotationMatrix();
  return t;
}

JointType to_type(int urdf_type) {
  switch (urdf_type) {
    case urdf::Joint::REVOLUTE: return JointType::Revolute;
    case urdf::Joint::CONTINUOUS: return JointType::Continuous;
    case urdf::Joint::PRISMATIC: return JointType::Prismatic;
    case urdf::Joint::FLOATING: return JointType::Floating;
    case urdf::Joint::PLANAR: return JointType::Planar;
    default: return JointType::Fixed;
  }
}

bool movable(JointType t) { return t != JointType::Fixed; }

}  // namespace

std::string_view to_string(JointType type) {
  switch (type) {
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
    case JointType::Fixed: return "fixed";
    case JointType::Floating: return "floating";
    case JointType::Planar: return "planar";
  }
  return "?";
}

std::string_view to_string(ShapeType type) {
  switch (type) {
    case ShapeType::Box: return "box";
    case ShapeType::Cylinder: return "cylinder";
    case ShapeType::Sphere: return "sphere";
  }
  return "?";
}

std::filesystem::path default_robot_urdf() { return config::data_root() / "core" / "models" / "lwr4.urdf"; }

RobotModel RobotModel::load_default() { return load(default_robot_urdf()); }

RobotModel RobotModel::load(const std::filesystem::path& file, const RobotModelOptions& options) {
  const std::string origin = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) fail(origin, "no such file");
  if (std::filesystem::is_directory(file, ec)) fail(origin, "is a directory, expected a URDF file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(origin, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(origin, "read error");
  return parse(text.str(), origin, options);
}

RobotModel RobotModel::parse(std::string_view urdf_xml, std::string_view origin, const RobotModelOptions& options) {
  if (urdf_xml.find_first_not_of(" \t\r\n") == std::string_view::npos) fail(origin, "empty file, expected a URDF <robot>");
  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(std::string(urdf_xml));
  if (!urdf_model)
    fail(origin, "not a valid URDF (urdfdom rejected it: malformed XML, no <robot>, a joint naming an unknown "
                 "link, a revolute joint without <limit>, or more than one root; urdfdom's console message says which)");
  if (!urdf_model->getRoot()) fail(origin, "URDF has no root link");

  RobotModel model;
  model.name_ = urdf_model->getName();
  model.source_ = std::string(origin);

  // Links depth first from the root, so a parent always precedes its children.
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit = [&](const urdf::LinkConstSharedPtr& ul, int parent_joint) {
    const int link_index = static_cast<int>(model.links_.size());
    Link link;
    link.name = ul->name;
    link.parent_joint = parent_joint;
    if (ul->inertial) {
      const auto& in = *ul->inertial;
      if (!(in.mass >= 0.0) || !std::isfinite(in.mass)) fail(origin, "link " + ul->name + " has mass " + std::to_string(in.mass) + ", must be >= 0");
      const Eigen::Isometry3d frame = to_isometry(in.origin);
      Eigen::Matrix3d inertia;
      inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      link.inertial.mass = in.mass;
      link.inertial.com = frame.translation();
      link.inertial.inertia = frame.linear() * inertia * frame.linear().transpose();
    }
    std::vector<urdf::CollisionSharedPtr> collisions = ul->collision_array;
    if (collisions.empty() && ul->collision) collisions.push_back(ul->collision);
    for (const auto& c : collisions) {
      if (!c || !c->geometry) continue;
      CollisionShape shape;
      shape.pose = to_isometry(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = dynamic_cast<const urdf::Box&>(*c->geometry);
          shape.type = ShapeType::Box;
          shape.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cy = dynamic_cast<const urdf::Cylinder&>(*c->geometry);
          shape.type = ShapeType::Cylinder;
          shape.size = Eigen::Vector3d(cy.radius, cy.radius, cy.length);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& s = dynamic_cast<const urdf::Sphere&>(*c->geometry);
          shape.type = ShapeType::Sphere;
          shape.size = Eigen::Vector3d::Constant(s.radius);
          break;
        }
        default:
          fail(origin, "link " + ul->name + " has a mesh collision; heed needs primitive collision shapes (box, cylinder, sphere)");
      }
      if (!(shape.size.minCoeff() > 0.0)) fail(origin, "link " + ul->name + " has a " + std::string(to_string(shape.type)) + " collision of zero or negative size");
      link.collisions.push_back(shape);
    }
    model.links_.push_back(std::move(link));
    for (const auto& uj : ul->child_joints) {
      const int joint_index = static_cast<int>(model.joints_.size());
      Joint joint;
      joint.name = uj->name;
      joint.type = to_type(uj->type);
      joint.parent_link = link_index;
      joint.origin = to_isometry(uj->parent_to_joint_origin_transform);
      const Eigen::Vector3d axis(uj->axis.x, uj->axis.y, uj->axis.z);
      if (movable(joint.type) && joint.type != JointType::Floating) {
        if (!(axis.norm() > 1e-9)) fail(origin, "joint " + uj->name + " has a zero axis");
        joint.axis = axis.normalized();
      }
      if (uj->limits) {
        joint.limits.lower = uj->limits->lower;
        joint.limits.upper = uj->limits->upper;
        joint.limits.velocity = uj->limits->velocity;
        joint.limits.effort = uj->limits->effort;
      }
      if (uj->dynamics) {
        joint.damping = uj->dynamics->damping;
        joint.friction = uj->dynamics->friction;
      }
      model.joints_.push_back(std::move(joint));
      model.links_[static_cast<std::size_t>(link_index)].child_joints.push_back(joint_index);
      const urdf::LinkConstSharedPtr child = urdf_model->getLink(uj->child_link_name);
      if (!child) fail(origin, "joint " + uj->name + " names child link " + uj->child_link_name + ", which does not exist");
      model.joints_[static_cast<std::size_t>(joint_index)].child_link = static_cast<int>(model.links_.size());
      visit(child, joint_index);
    }
  };
  visit(urdf_model->getRoot(), -1);

  model.tip_link_ = model.link_index(options.tip_link);
  if (model.tip_link_ < 0) fail(origin, "no link named " + options.tip_link + " (the arm's tip / tcp frame)");
  model.flange_link_ = model.link_index(options.flange_link);
  if (model.flange_link_ < 0) fail(origin, "no link named " + options.flange_link + " (the arm's flange)");

  // Arm chain: movable joints from the root to the tip.
  std::vector<int> chain;
  std::vector<bool> on_chain(model.joints_.size(), false);
  for (int link = model.tip_link_; model.link(link).parent_joint >= 0;) {
    const int j = model.link(link).parent_joint;
    on_chain[static_cast<std::size_t>(j)] = true;
    if (movable(model.joint(j).type)) chain.insert(chain.begin(), j);
    link = model.joint(j).parent_link;
  }
  if (chain.size() != static_cast<std::size_t>(kArmDof))
    fail(origin, "the chain from " + model.links_.front().name + " to " + options.tip_link + " has " + std::to_string(chain.size()) +
                     " movable joints, heed's arm needs " + std::to_string(kArmDof));
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& j = model.joint(chain[static_cast<std::size_t>(i)]);
    if (j.type != JointType::Revolute)
      fail(origin, "arm joint " + j.name + " is " + std::string(to_string(j.type)) + ", arm joints must be revolute with limits");
    if (!(j.limits.lower < j.limits.upper) || !(j.limits.velocity > 0.0) || !(j.limits.effort > 0.0))
      fail(origin, "arm joint " + j.name + " needs position limits lower < upper and positive velocity and effort limits (got [" +
                       std::to_string(j.limits.lower) + ", " + std::to_string(j.limits.upper) + "], velocity " +
                       std::to_string(j.limits.velocity) + ", effort " + std::to_string(j.limits.effort) + ")");
    model.arm_joints_[static_cast<std::size_t>(i)] = chain[static_cast<std::size_t>(i)];
  }

  // The flange must be on the chain after A7 with only fixed joints to the tip.
  {
    bool flange_on_path = false;
    for (int link = model.tip_link_;; link = model.joint(model.link(link).parent_joint).parent_link) {
      if (link == model.flange_link_) { flange_on_path = true; break; }
      if (model.link(link).parent_joint < 0) break;
      if (movable(model.joint(model.link(link).parent_joint).type)) break;
    }
    if (!flange_on_path) fail(origin, "link " + options.flange_link + " is not between the last arm joint and " + options.tip_link);
    Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
    for (int link = model.tip_link_; link != model.flange_link_; link = model.joint(model.link(link).parent_joint).parent_link)
      offset = model.joint(model.link(link).parent_joint).origin * offset;
    model.tcp_offset_ = offset;
  }

  for (std::size_t j = 0; j < model.joints_.size(); ++j) {
    const Joint& joint = model.joints_[j];
    if (!movable(joint.type) || on_chain[j]) continue;
    if (joint.type != JointType::Prismatic)
      fail(origin, "joint " + joint.name + " is " + std::string(to_string(joint.type)) +
                       " and off the arm chain; only prismatic gripper joints may be there");
    if (!(joint.limits.lower < joint.limits.upper)) fail(origin, "gripper joint " + joint.name + " needs position limits lower < upper");
    model.gripper_joints_.push_back(static_cast<int>(j));
  }
  if (model.gripper_joints_.size() > static_cast<std::size_t>(kMaxGripperJoints))
    fail(origin, "has " + std::to_string(model.gripper_joints_.size()) + " gripper joints, at most " + std::to_string(kMaxGripperJoints) + " supported");

  // Rest posture, clamped into the limits of whatever arm was loaded.
  JointVector rest;
  rest << 0.0, 30.0 * kDeg, 0.0, 90.0 * kDeg, 0.0, 60.0 * kDeg, 0.0;
  model.rest_ = rest.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
  return model;
}

int RobotModel::link_index(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::joint_index(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

JointVector RobotModel::lower_limits() const {
  JointVector v;
  for (int i = 0; i < kArmDof; ++i) v[i] = arm_joint(i).limits.lower;
  return v;
}
JointVector RobotModel::upper_limits() const {
  JointVector v;
  for (int i = 0; i < kArmDof; ++i) v[i] = arm_joint(i).limits.upper;
  return v;
}
JointVector RobotModel::velocity_limits() const {
  JointVector v;
  for (int i = 0; i < kArmDof; ++i) v[i] = arm_joint(i).limits.velocity;
  return v;
}
JointVector RobotModel::effort_limits() const {
  JointVector v;
  for (int i = 0; i < kArmDof; ++i) v[i] = arm_joint(i).limits.effort;
  return v;
}

std::optional<JointVector> RobotModel::posture(std::string_view name) const {
  if (name == "rest") return rest_;
  if (name == "zero") return JointVector::Zero().cwiseMax(lower_limits()).cwiseMin(upper_limits()).eval();
  return std::nullopt;
}

}  // namespace heed::model

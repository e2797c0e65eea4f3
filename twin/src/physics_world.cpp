// The Bullet world (see physics_world.hpp).
//
// Building the multibody follows Bullet's own URDF importer (URDF2Bullet): Bullet
// places each link at its centre of mass, so a joint is given by the parent's
// inertial frame to the joint (offsetInA) and the joint to the child's inertial frame
// (offsetInB). RobotModel gives inertia about the COM in link axes; the twin uses its
// diagonal (the URDF's inertias are diagonal).
#include "heed/twin/physics_world.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "heed/core/robot_model.hpp"

namespace heed::twin {
namespace {

constexpr int kGroupStatic = 1 << 0;
constexpr int kGroupObject = 1 << 1;
constexpr int kGroupRobot = 1 << 2;
constexpr int kGroupHuman = 1 << 3;
// What a collision object is (its user index 3): its user index is then the human (and
// user index 2 the segment), the arm part, or the object.
constexpr int kKindHuman = 1, kKindRobot = 2, kKindObject = 3;

btVector3 to_bt(const Eigen::Vector3d& v) { return {btScalar(v.x()), btScalar(v.y()), btScalar(v.z())}; }
btVector3 to_bt(const msg::Vec3& v) { return {btScalar(v[0]), btScalar(v[1]), btScalar(v[2])}; }
btTransform to_bt(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.rotation());
  return btTransform(btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())),
                     to_bt(Eigen::Vector3d(t.translation())));
}
msg::Pose to_pose(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  const btVector3& p = t.getOrigin();
  return {{p.x(), p.y(), p.z()}, {q.x(), q.y(), q.z(), q.w()}};
}
btTransform to_bt(const msg::Pose& p) {
  return btTransform(btQuaternion(btScalar(p.orientation[0]), btScalar(p.orientation[1]), btScalar(p.orientation[2]),
                                  btScalar(p.orientation[3])),
                     to_bt(p.position));
}
btTransform yaw_pose(const ScenePose& p, double z_offset = 0.0) {
  btTransform t;
  t.setIdentity();
  t.setRotation(btQuaternion(btVector3(0, 0, 1), btScalar(p.yaw)));
  t.setOrigin(btVector3(btScalar(p.position[0]), btScalar(p.position[1]), btScalar(p.position[2] + z_offset)));
  return t;
}

// One Bullet body of the arm: a movable joint's child link with its fixed
// descendants merged in, or the base.
struct BodyPart {
  int urdf_link = -1;           // the link whose frame is this body's frame
  int parent_part = -1;         // -1 for the base
  int joint = -1;               // RobotModel joint index (movable), -1 for the base
  Eigen::Isometry3d joint_origin = Eigen::Isometry3d::Identity();  // in the parent part's frame
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // in this part's frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com
  std::vector<std::pair<model::CollisionShape, Eigen::Isometry3d>> shapes;  // shape, pose in this frame
  std::vector<std::pair<int, Eigen::Isometry3d>> frames;  // URDF links merged here and their pose
};

void add_inertial(BodyPart& part, const model::Inertial& inertial, const Eigen::Isometry3d& pose) {
  if (inertial.mass <= 0) return;
  const Eigen::Vector3d c = pose * inertial.com;
  const Eigen::Matrix3d r = pose.rotation();
  const Eigen::Matrix3d inertia_here = r * inertial.inertia * r.transpose();
  const double m = part.mass + inertial.mass;
  const Eigen::Vector3d com = (part.com * part.mass + c * inertial.mass) / m;
  auto shifted = [](const Eigen::Matrix3d& i, double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(i + mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  part.inertia = shifted(part.inertia, part.mass, part.com - com) + shifted(inertia_here, inertial.mass, c - com);
  part.mass = m;
  part.com = com;
}

}  // namespace

struct PhysicsWorld::Impl {
  PhysicsOptions options;
  // Bullet's world and everything it owns (destroyed in reverse order).
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::unique_ptr<btMultiBody> arm;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;  // limits and motors
  std::array<btMultiBodyJointMotor*, msg::kArmJoints> arm_motors{};
  std::array<int, msg::kArmJoints> arm_links{};
  std::array<btMultiBodyJointMotor*, 2> finger_motors{};
  std::array<int, 2> finger_links{-1, -1};
  std::array<double, 2> finger_upper{0.05, 0.05};
  std::array<double, msg::kArmJoints> max_impulse{};
  int wrist_link = -1;  // Bullet link carrying the tcp
  btTransform tcp_in_wrist;
  std::vector<BodyPart> parts;  // part 0 = base, part i = Bullet link i-1

  struct Object {
    ObjectSpec spec;
    std::unique_ptr<btRigidBody> body;
    bool kinematic = false;
  };
  std::vector<Object> objects;
  std::unique_ptr<btMultiBodyFixedConstraint> grasp;
  int grasped = -1;
  msg::GripperAction gripper = msg::GripperAction::Open;

  struct HumanBody {
    std::array<std::unique_ptr<btRigidBody>, kHumanCapsuleCount> segments;
    bool present = true;
    // The capsules of the last two steps, for the velocity of a point in contact.
    std::array<Capsule, kHumanCapsuleCount> current{}, previous{};
    bool moved = false;  // previous is a pose of the step before (present in both)
  };
  std::vector<HumanBody> humans;
  double time = 0.0;
  int human_contacts = 0;
  // Pairs in contact at the last step (for began_s) and the log since the last clear.
  std::vector<HumanContact> touching, touching_now, contact_log;

  btCollisionShape* keep(btCollisionShape* shape) {
    shapes.emplace_back(shape);
    return shape;
  }

  btCollisionShape* make_shape(const model::CollisionShape& s) {
    switch (s.type) {
      case model::ShapeType::Box: {
        auto* box = new btBoxShape(to_bt(Eigen::Vector3d(s.size * 0.5)));
        box->setMargin(0.001f);
        return keep(box);
      }
      case model::ShapeType::Cylinder: {
        auto* cyl = new btCylinderShapeZ(btVector3(btScalar(s.size.x()), btScalar(s.size.x()), btScalar(s.size.z() * 0.5)));
        cyl->setMargin(0.001f);
        return keep(cyl);
      }
      case model::ShapeType::Sphere: return keep(new btSphereShape(btScalar(s.size.x())));
    }
    return keep(new btSphereShape(0.01f));
  }

  void add_static_box(const btTransform& pose, const btVector3& half) {
    auto* shape = keep(new btBoxShape(half));
    shape->setMargin(0.002f);
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape);
    object->setWorldTransform(pose);
    object->setFriction(0.6f);
    world.addCollisionObject(object.get(), kGroupStatic, kGroupObject | kGroupRobot);
    statics.push_back(std::move(object));
  }

  void build_arm(const model::RobotModel& robot);
  void build_scene(const SceneSpec& scene);
  void build_humans(int count);
  void refresh_kinematics() {
    btAlignedObjectArray<btQuaternion> world_to_local;
    btAlignedObjectArray<btVector3> local_origin;
    arm->forwardKinematics(world_to_local, local_origin);
    arm->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
  }
  btTransform link_transform(int link) const {  // Bullet link COM frame in the world
    return link < 0 ? arm->getBaseWorldTransform() : arm->getLink(link).m_collider->getWorldTransform();
  }
  void apply_finger_motors() {
    const double v = options.gripper_close_speed * 0.5;
    for (std::size_t f = 0; f < finger_motors.size(); ++f) {
      btMultiBodyJointMotor* motor = finger_motors[f];
      if (!motor) continue;
      if (grasp) {
        // Holding: the fingers stay where they closed on the object.
        motor->setPositionTarget(arm->getJointPos(finger_links[f]), btScalar(options.motor_position_gain));
        motor->setVelocityTarget(0, btScalar(options.motor_velocity_gain));
      } else {
        motor->setPositionTarget(0, 0);
        motor->setVelocityTarget(btScalar(gripper == msg::GripperAction::Close ? -v : v), 1.0f);
      }
    }
  }

  // The colliders of the hand: the link carrying the tcp and the fingers.
  std::vector<const btCollisionObject*> hand_colliders() const {
    std::vector<const btCollisionObject*> out;
    for (int link : {wrist_link, finger_links[0], finger_links[1]})
      if (link >= 0 && arm->getLink(link).m_collider) out.push_back(arm->getLink(link).m_collider);
    return out;
  }
};

void PhysicsWorld::Impl::build_arm(const model::RobotModel& robot) {
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  // Assign every URDF link to a body part: the root and each movable joint's child
  // start a part; fixed children join their parent's part.
  std::vector<int> part_of(links.size(), -1);
  std::vector<Eigen::Isometry3d> pose_in_part(links.size(), Eigen::Isometry3d::Identity());
  parts.push_back(BodyPart{});
  parts[0].urdf_link = robot.root_link();
  part_of[static_cast<std::size_t>(robot.root_link())] = 0;
  // links are in depth-first order from the root: parents come first.
  for (std::size_t l = 0; l < links.size(); ++l) {
    const int pj = links[l].parent_joint;
    if (pj < 0) continue;
    const auto& joint = joints[static_cast<std::size_t>(pj)];
    const auto parent = static_cast<std::size_t>(joint.parent_link);
    if (part_of[parent] < 0) throw std::logic_error("robot model links are not in depth-first order");
    if (joint.type == model::JointType::Fixed) {
      part_of[l] = part_of[parent];
      pose_in_part[l] = pose_in_part[parent] * joint.origin;
    } else if (joint.type == model::JointType::Revolute || joint.type == model::JointType::Continuous ||
               joint.type == model::JointType::Prismatic) {
      BodyPart part;
      part.urdf_link = static_cast<int>(l);
      part.parent_part = part_of[parent];
      part.joint = pj;
      part.joint_origin = pose_in_part[parent] * joint.origin;
      part_of[l] = static_cast<int>(parts.size());
      parts.push_back(part);
    } else {
      throw std::runtime_error("twin: joint " + joint.name + " has a type the twin does not simulate");
    }
  }
  for (std::size_t l = 0; l < links.size(); ++l) {
    auto& part = parts[static_cast<std::size_t>(part_of[l])];
    add_inertial(part, links[l].inertial, pose_in_part[l]);
    for (const auto& shape : links[l].collisions) part.shapes.emplace_back(shape, pose_in_part[l] * shape.pose);
    part.frames.emplace_back(static_cast<int>(l), pose_in_part[l]);
  }

  const int n_links = static_cast<int>(parts.size()) - 1;
  arm = std::make_unique<btMultiBody>(n_links, 0.0f, btVector3(0, 0, 0), true, false);
  arm->setBasePos(btVector3(0, 0, 0));
  arm->setWorldToBaseRot(btQuaternion::getIdentity());
  arm->setHasSelfCollision(false);
  arm->setLinearDamping(0.0f);
  arm->setAngularDamping(0.0f);
  auto inertial_frame = [&](const BodyPart& part) {
    btTransform t;
    t.setIdentity();
    t.setOrigin(to_bt(part.com));
    return t;
  };
  // The base is fixed: its frame is the root link frame (its inertia does not matter).
  for (int i = 1; i <= n_links; ++i) {
    const auto& part = parts[static_cast<std::size_t>(i)];
    const auto& joint = joints[static_cast<std::size_t>(part.joint)];
    const btTransform parent_inertial =
        part.parent_part == 0 ? btTransform::getIdentity() : inertial_frame(parts[static_cast<std::size_t>(part.parent_part)]);
    const btTransform offset_a = parent_inertial.inverse() * to_bt(part.joint_origin);
    const btTransform offset_b = inertial_frame(part).inverse();
    const btQuaternion rot_parent_to_this = offset_b.getRotation() * offset_a.inverse().getRotation();
    const double scale = options.link_mass_scale;
    const btVector3 inertia(btScalar(std::max(part.inertia(0, 0) * scale, 1e-6)),
                            btScalar(std::max(part.inertia(1, 1) * scale, 1e-6)),
                            btScalar(std::max(part.inertia(2, 2) * scale, 1e-6)));
    const btScalar mass = btScalar(std::max(part.mass * options.link_mass_scale, 1e-3));
    const btVector3 axis = quatRotate(offset_b.getRotation(), to_bt(joint.axis));
    if (joint.type == model::JointType::Prismatic) {
      arm->setupPrismatic(i - 1, mass, inertia, part.parent_part - 1, rot_parent_to_this, axis, offset_a.getOrigin(),
                          -offset_b.getOrigin(), true);
    } else {
      arm->setupRevolute(i - 1, mass, inertia, part.parent_part - 1, rot_parent_to_this, axis, offset_a.getOrigin(),
                         -offset_b.getOrigin(), true);
    }
  }
  arm->finalizeMultiDof();
  world.addMultiBody(arm.get(), kGroupRobot, kGroupStatic | kGroupObject | kGroupHuman);

  // Colliders: one compound per part, child shapes placed relative to the COM frame.
  for (int i = 0; i <= n_links; ++i) {
    const auto& part = parts[static_cast<std::size_t>(i)];
    auto* compound = new btCompoundShape();
    keep(compound);
    const btTransform to_com = i == 0 ? btTransform::getIdentity() : inertial_frame(part).inverse();
    for (const auto& [shape, pose] : part.shapes) compound->addChildShape(to_com * to_bt(pose), make_shape(shape));
    auto collider = std::make_unique<btMultiBodyLinkCollider>(arm.get(), i - 1);
    collider->setCollisionShape(compound);
    collider->setUserIndex(i);
    collider->setUserIndex3(kKindRobot);
    collider->setFriction(1.0f);
    btTransform t;
    t.setIdentity();
    collider->setWorldTransform(t);
    world.addCollisionObject(collider.get(), kGroupRobot, kGroupStatic | kGroupObject | kGroupHuman);
    if (i == 0) {
      arm->setBaseCollider(collider.get());
    } else {
      arm->getLink(i - 1).m_collider = collider.get();
    }
    colliders.push_back(std::move(collider));
  }

  // Limits and motors.
  auto bullet_link_of_joint = [&](int joint_index) {
    for (int i = 1; i <= n_links; ++i)
      if (parts[static_cast<std::size_t>(i)].joint == joint_index) return i - 1;
    throw std::logic_error("joint without a Bullet link");
  };
  for (int a = 0; a < msg::kArmJoints; ++a) {
    const auto& joint = robot.arm_joint(a);
    const int link = bullet_link_of_joint(robot.arm_joints()[static_cast<std::size_t>(a)]);
    arm_links[static_cast<std::size_t>(a)] = link;
    if (joint.type != model::JointType::Continuous) {
      constraints.push_back(std::make_unique<btMultiBodyJointLimitConstraint>(
          arm.get(), link, btScalar(joint.limits.lower), btScalar(joint.limits.upper)));
    }
    const double force = joint.limits.effort > 0 ? std::min(options.motor_max_force, joint.limits.effort)
                                                 : options.motor_max_force;
    max_impulse[static_cast<std::size_t>(a)] = force * options.step_s;
    auto motor = std::make_unique<btMultiBodyJointMotor>(arm.get(), link, 0.0f, btScalar(force * options.step_s));
    arm_motors[static_cast<std::size_t>(a)] = motor.get();
    constraints.push_back(std::move(motor));
    if (options.joint_friction > 0)
      constraints.push_back(std::make_unique<btMultiBodyJointMotor>(arm.get(), link, 0.0f,
                                                                    btScalar(options.joint_friction * options.step_s)));
  }
  const auto& fingers = robot.gripper_joints();
  for (std::size_t f = 0; f < fingers.size() && f < 2; ++f) {
    const auto& joint = robot.joint(fingers[f]);
    const int link = bullet_link_of_joint(fingers[f]);
    finger_links[f] = link;
    finger_upper[f] = joint.limits.upper;
    constraints.push_back(std::make_unique<btMultiBodyJointLimitConstraint>(
        arm.get(), link, btScalar(joint.limits.lower), btScalar(joint.limits.upper)));
    const double force = joint.limits.effort > 0 ? joint.limits.effort : 40.0;
    auto motor = std::make_unique<btMultiBodyJointMotor>(arm.get(), link, 0.0f, btScalar(force * options.step_s));
    finger_motors[f] = motor.get();
    constraints.push_back(std::move(motor));
  }
  for (auto& c : constraints) world.addMultiBodyConstraint(c.get());

  // The tcp: the tip link's frame inside its part.
  const int tip = robot.tip_link();
  const int tip_part = part_of[static_cast<std::size_t>(tip)];
  wrist_link = tip_part - 1;
  tcp_in_wrist = inertial_frame(parts[static_cast<std::size_t>(tip_part)]).inverse() *
                 to_bt(pose_in_part[static_cast<std::size_t>(tip)]);
  refresh_kinematics();
}

void PhysicsWorld::Impl::build_scene(const SceneSpec& scene) {
  if (scene.table) {
    const auto& t = *scene.table;
    add_static_box(yaw_pose(t.top, -t.size[2] * 0.5),
                   btVector3(btScalar(t.size[0] * 0.5), btScalar(t.size[1] * 0.5), btScalar(t.size[2] * 0.5)));
  }
  if (scene.basket) {
    const auto& b = *scene.basket;
    const btTransform base = yaw_pose(b.pose);
    const double hx = b.size[0] * 0.5, hy = b.size[1] * 0.5, hz = b.size[2] * 0.5, w = b.wall * 0.5;
    auto wall = [&](double x, double y, double z, double ex, double ey, double ez) {
      btTransform local;
      local.setIdentity();
      local.setOrigin(btVector3(btScalar(x), btScalar(y), btScalar(z)));
      add_static_box(base * local, btVector3(btScalar(ex), btScalar(ey), btScalar(ez)));
    };
    wall(0, 0, w, hx, hy, w);                 // bottom
    wall(hx - w, 0, hz, w, hy, hz);           // +x
    wall(-hx + w, 0, hz, w, hy, hz);          // -x
    wall(0, hy - w, hz, hx - 2 * w, w, hz);   // +y
    wall(0, -hy + w, hz, hx - 2 * w, w, hz);  // -y
  }
  for (const auto& spec : scene.objects) {
    btCollisionShape* shape = nullptr;
    if (spec.shape == msg::ObjectShape::Box) {
      shape = keep(new btBoxShape(to_bt(msg::Vec3{spec.size[0] * 0.5, spec.size[1] * 0.5, spec.size[2] * 0.5})));
    } else {
      shape = keep(new btCylinderShapeZ(
          btVector3(btScalar(spec.size[0]), btScalar(spec.size[0]), btScalar(spec.size[2] * 0.5))));
    }
    shape->setMargin(0.001f);
    btVector3 inertia;
    shape->calculateLocalInertia(btScalar(spec.mass), inertia);
    btRigidBody::btRigidBodyConstructionInfo info(btScalar(spec.mass), nullptr, shape, inertia);
    info.m_startWorldTransform = yaw_pose(spec.pose);
    info.m_friction = 0.9f;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(static_cast<int>(objects.size()));
    body->setUserIndex3(kKindObject);
    // Resting objects may sleep (Bullet wakes them when the arm touches them): ten
    // boxes at rest on the table then cost the solver nothing.
    body->setActivationState(ACTIVE_TAG);
    world.addRigidBody(body.get(), kGroupObject, kGroupStatic | kGroupObject | kGroupRobot);
    objects.push_back({spec, std::move(body), false});
  }
}

void PhysicsWorld::Impl::build_humans(int count) {
  humans.resize(static_cast<std::size_t>(count));
  touching.reserve(64);
  touching_now.reserve(64);
  contact_log.reserve(64);
  for (std::size_t h = 0; h < humans.size(); ++h) {
    auto& human = humans[h];
    for (std::size_t k = 0; k < human.segments.size(); ++k) {
      auto& segment = human.segments[k];
      // Lengths are set on the first set_human_body(); start with a unit capsule far away.
      auto* shape = keep(new btCapsuleShapeZ(0.05f, 0.1f));
      btRigidBody::btRigidBodyConstructionInfo info(0.0f, nullptr, shape);
      info.m_startWorldTransform.setIdentity();
      info.m_startWorldTransform.setOrigin(btVector3(1000, 1000, -1000));
      segment = std::make_unique<btRigidBody>(info);
      // Kinematic, and without contact response: a touch is found (and counted) but
      // pushes nothing. A kinematic body of unbounded force shoved the arm it met, up
      // to 2.5 m/s at the tcp, far beyond what a hand does to a stiff position-
      // controlled arm, and the person's own push read as the robot moving.
      segment->setCollisionFlags(segment->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                                 btCollisionObject::CF_NO_CONTACT_RESPONSE);
      segment->setActivationState(DISABLE_DEACTIVATION);
      segment->setUserIndex(static_cast<int>(h));
      segment->setUserIndex2(static_cast<int>(k));
      segment->setUserIndex3(kKindHuman);
      world.addRigidBody(segment.get(), kGroupHuman, kGroupRobot | kGroupObject);
    }
  }
}

PhysicsWorld::PhysicsWorld(const model::RobotModel& robot, const SceneSpec& scene, int human_count,
                           const PhysicsOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->world.setGravity(btVector3(0, 0, btScalar(options.gravity)));
  impl_->world.getSolverInfo().m_numIterations = 20;
  impl_->build_arm(robot);
  impl_->build_scene(scene);
  impl_->build_humans(human_count);
  reset_arm(msg::ArmVector{}, true);
}

PhysicsWorld::~PhysicsWorld() {
  auto& w = impl_->world;
  if (impl_->grasp) w.removeMultiBodyConstraint(impl_->grasp.get());
  for (auto& c : impl_->constraints) w.removeMultiBodyConstraint(c.get());
  for (auto& h : impl_->humans)
    for (auto& s : h.segments) w.removeRigidBody(s.get());
  for (auto& o : impl_->objects) w.removeRigidBody(o.body.get());
  for (auto& c : impl_->colliders) w.removeCollisionObject(c.get());
  if (impl_->arm) w.removeMultiBody(impl_->arm.get());
  for (auto& s : impl_->statics) w.removeCollisionObject(s.get());
}

void PhysicsWorld::reset_arm(const msg::ArmVector& q, bool gripper_open) {
  auto& m = *impl_;
  detach_from_gripper();
  for (int a = 0; a < msg::kArmJoints; ++a) {
    m.arm->setJointPos(m.arm_links[static_cast<std::size_t>(a)], btScalar(q[static_cast<std::size_t>(a)]));
    m.arm->setJointVel(m.arm_links[static_cast<std::size_t>(a)], 0);
  }
  for (std::size_t f = 0; f < 2; ++f) {
    if (m.finger_links[f] < 0) continue;
    m.arm->setJointPos(m.finger_links[f], btScalar(gripper_open ? m.finger_upper[f] : 0.0));
    m.arm->setJointVel(m.finger_links[f], 0);
  }
  m.gripper = gripper_open ? msg::GripperAction::Open : msg::GripperAction::Close;
  m.apply_finger_motors();
  set_arm_target(q, msg::ArmVector{});
  m.refresh_kinematics();
}

void PhysicsWorld::set_arm_target(const msg::ArmVector& position, const msg::ArmVector& velocity) {
  auto& m = *impl_;
  for (std::size_t a = 0; a < msg::kArmJoints; ++a) {
    m.arm_motors[a]->setPositionTarget(btScalar(position[a]), btScalar(m.options.motor_position_gain));
    m.arm_motors[a]->setVelocityTarget(btScalar(velocity[a]), btScalar(m.options.motor_velocity_gain));
  }
}

void PhysicsWorld::set_arm_state(const msg::ArmVector& q, const msg::ArmVector& velocity) {
  auto& m = *impl_;
  for (std::size_t a = 0; a < msg::kArmJoints; ++a) {
    m.arm->setJointPos(m.arm_links[a], btScalar(q[a]));
    m.arm->setJointVel(m.arm_links[a], btScalar(velocity[a]));
  }
  m.refresh_kinematics();
}

void PhysicsWorld::set_gripper(msg::GripperAction action) {
  impl_->gripper = action;
  impl_->apply_finger_motors();
}

msg::GripperAction PhysicsWorld::gripper_action() const { return impl_->gripper; }

msg::ArmVector PhysicsWorld::joint_positions() const {
  msg::ArmVector q{};
  for (std::size_t a = 0; a < msg::kArmJoints; ++a) q[a] = impl_->arm->getJointPos(impl_->arm_links[a]);
  return q;
}

msg::ArmVector PhysicsWorld::joint_velocities() const {
  msg::ArmVector v{};
  for (std::size_t a = 0; a < msg::kArmJoints; ++a) v[a] = impl_->arm->getJointVel(impl_->arm_links[a]);
  return v;
}

msg::ArmVector PhysicsWorld::joint_efforts() const {
  msg::ArmVector e{};
  if (impl_->time <= 0) return e;  // the motors' impulse rows exist after the first step
  for (std::size_t a = 0; a < msg::kArmJoints; ++a)
    e[a] = impl_->arm_motors[a]->getAppliedImpulse(0) / impl_->options.step_s;
  return e;
}

double PhysicsWorld::gripper_opening() const {
  double opening = 0;
  for (int link : impl_->finger_links)
    if (link >= 0) opening += impl_->arm->getJointPos(link);
  return opening;
}

msg::Pose PhysicsWorld::tcp_pose() const {
  return to_pose(impl_->link_transform(impl_->wrist_link) * impl_->tcp_in_wrist);
}

void PhysicsWorld::link_poses(std::vector<msg::Pose>& out) const {
  const auto& m = *impl_;
  out.clear();
  for (std::size_t i = 0; i < m.parts.size(); ++i) {
    const auto& part = m.parts[i];
    btTransform com_frame = m.link_transform(static_cast<int>(i) - 1);
    btTransform link_frame = com_frame;
    if (i > 0) {
      btTransform to_com;
      to_com.setIdentity();
      to_com.setOrigin(to_bt(part.com));
      link_frame = com_frame * to_com.inverse();
    }
    out.push_back(to_pose(link_frame));
  }
}

int PhysicsWorld::object_count() const { return static_cast<int>(impl_->objects.size()); }

int PhysicsWorld::object_index(std::string_view id) const {
  for (std::size_t i = 0; i < impl_->objects.size(); ++i)
    if (impl_->objects[i].spec.id == id) return static_cast<int>(i);
  return -1;
}

const ObjectSpec& PhysicsWorld::object_spec(int index) const {
  return impl_->objects.at(static_cast<std::size_t>(index)).spec;
}

msg::Pose PhysicsWorld::object_pose(int index) const {
  return to_pose(impl_->objects.at(static_cast<std::size_t>(index)).body->getWorldTransform());
}

msg::Vec3 PhysicsWorld::object_velocity(int index) const {
  const btVector3& v = impl_->objects.at(static_cast<std::size_t>(index)).body->getLinearVelocity();
  return {v.x(), v.y(), v.z()};
}

void PhysicsWorld::set_object_kinematic(int index, bool kinematic, const msg::Vec3& release_velocity) {
  auto& o = impl_->objects.at(static_cast<std::size_t>(index));
  if (o.kinematic == kinematic) return;
  auto& w = impl_->world;
  btRigidBody* body = o.body.get();
  w.removeRigidBody(body);
  if (kinematic) {
    if (impl_->grasped == index) detach_from_gripper();
    // In a hand, posed from outside: touches the robot without contact response, as the
    // person's body does (an object of unbounded force shoved the gripper it met).
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                            btCollisionObject::CF_NO_CONTACT_RESPONSE);
    body->setMassProps(0, btVector3(0, 0, 0));
    body->setLinearVelocity(btVector3(0, 0, 0));
    body->setAngularVelocity(btVector3(0, 0, 0));
    w.addRigidBody(body, kGroupObject, kGroupRobot);  // in a hand: only the robot touches it
  } else {
    body->setCollisionFlags(body->getCollisionFlags() &
                            ~(btCollisionObject::CF_KINEMATIC_OBJECT | btCollisionObject::CF_NO_CONTACT_RESPONSE));
    btVector3 inertia;
    body->getCollisionShape()->calculateLocalInertia(btScalar(o.spec.mass), inertia);
    body->setMassProps(btScalar(o.spec.mass), inertia);
    body->updateInertiaTensor();
    body->setLinearVelocity(to_bt(release_velocity));
    body->setAngularVelocity(btVector3(0, 0, 0));
    w.addRigidBody(body, kGroupObject, kGroupStatic | kGroupObject | kGroupRobot);
  }
  // Held (kinematic) objects stay awake; a released one is woken and may sleep
  // again once it rests.
  body->forceActivationState(kinematic ? DISABLE_DEACTIVATION : ACTIVE_TAG);
  body->activate(true);
  o.kinematic = kinematic;
}

bool PhysicsWorld::object_kinematic(int index) const {
  return impl_->objects.at(static_cast<std::size_t>(index)).kinematic;
}

void PhysicsWorld::set_object_pose(int index, const msg::Pose& pose) {
  auto& body = *impl_->objects.at(static_cast<std::size_t>(index)).body;
  body.setWorldTransform(to_bt(pose));
  if (!impl_->objects[static_cast<std::size_t>(index)].kinematic) body.setInterpolationWorldTransform(to_bt(pose));
}

std::optional<int> PhysicsWorld::finger_contact_object() const {
  const auto& m = *impl_;
  if (m.finger_links[0] < 0 || m.finger_links[1] < 0) return std::nullopt;
  const btCollisionObject* fingers[2] = {m.arm->getLink(m.finger_links[0]).m_collider,
                                         m.arm->getLink(m.finger_links[1]).m_collider};
  // Bitmask of fingers touching each object.
  std::array<unsigned, 64> touched{};
  auto& dispatcher = const_cast<btCollisionDispatcher&>(m.dispatcher);
  const int manifolds = dispatcher.getNumManifolds();
  for (int i = 0; i < manifolds; ++i) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(i);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    for (int f = 0; f < 2; ++f) {
      const btCollisionObject* other = a == fingers[f] ? b : (b == fingers[f] ? a : nullptr);
      if (!other) continue;
      bool close = false;
      for (int p = 0; p < manifold->getNumContacts(); ++p)
        if (manifold->getContactPoint(p).getDistance() < 0.002f) close = true;
      if (!close) continue;
      for (std::size_t o = 0; o < m.objects.size() && o < touched.size(); ++o)
        if (m.objects[o].body.get() == other) touched[o] |= 1u << f;
    }
  }
  for (std::size_t o = 0; o < m.objects.size() && o < touched.size(); ++o)
    if (touched[o] == 3u) return static_cast<int>(o);
  return std::nullopt;
}

void PhysicsWorld::attach_to_gripper(int index) {
  auto& m = *impl_;
  detach_from_gripper();
  auto& o = m.objects.at(static_cast<std::size_t>(index));
  // Held, the object is part of the robot: it touches the humans' bodies too (a
  // contact to judge), re-added so that Bullet pairs it with them anew.
  // The constraint below is the grasp. Were the hand's contacts with the object solved
  // too, the fingers' squeeze and the constraint would push against each other inside
  // the one multibody: impulses of several N·s a step, which shook the wrist past its
  // limit. Set before the object is added again, so no old contact of the pair remains.
  m.world.removeRigidBody(o.body.get());
  for (const btCollisionObject* c : m.hand_colliders()) o.body->setIgnoreCollisionCheck(c, true);
  m.world.addRigidBody(o.body.get(), kGroupObject, kGroupStatic | kGroupObject | kGroupRobot | kGroupHuman);
  const btTransform wrist = m.link_transform(m.wrist_link);
  const btTransform relative = wrist.inverse() * o.body->getWorldTransform();
  m.grasp = std::make_unique<btMultiBodyFixedConstraint>(m.arm.get(), m.wrist_link, o.body.get(), relative.getOrigin(),
                                                         btVector3(0, 0, 0), relative.getBasis(),
                                                         btMatrix3x3::getIdentity());
  m.grasp->setMaxAppliedImpulse(btScalar(50.0 * m.options.step_s * 100));
  m.world.addMultiBodyConstraint(m.grasp.get());
  m.grasped = index;
  m.apply_finger_motors();
}

void PhysicsWorld::detach_from_gripper() {
  auto& m = *impl_;
  if (!m.grasp) return;
  m.world.removeMultiBodyConstraint(m.grasp.get());
  m.grasp.reset();
  btRigidBody* body = m.grasped >= 0 ? m.objects[static_cast<std::size_t>(m.grasped)].body.get() : nullptr;
  if (body)
    for (const btCollisionObject* c : m.hand_colliders()) body->setIgnoreCollisionCheck(c, false);
  m.apply_finger_motors();
  if (body && body->getBroadphaseHandle()) {  // in the world (not taken out to change its kind)
    m.world.removeRigidBody(body);
    m.world.addRigidBody(body, kGroupObject, kGroupStatic | kGroupObject | kGroupRobot);
  }
  m.grasped = -1;
}

int PhysicsWorld::gripper_attached() const { return impl_->grasped; }

void PhysicsWorld::set_human_body(int human, const std::array<Capsule, kHumanCapsuleCount>& capsules, bool present) {
  auto& body = impl_->humans.at(static_cast<std::size_t>(human));
  body.moved = present && body.present;
  body.previous = body.moved ? body.current : capsules;
  body.current = capsules;
  for (std::size_t s = 0; s < capsules.size(); ++s) {
    btRigidBody& segment = *body.segments[s];
    const Capsule& c = capsules[s];
    const btVector3 from = to_bt(c.from), to = to_bt(c.to);
    btVector3 axis = to - from;
    const btScalar length = axis.length();
    auto* shape = static_cast<btCapsuleShapeZ*>(segment.getCollisionShape());
    if (std::abs(shape->getRadius() - btScalar(c.radius)) > 1e-6f ||
        std::abs(shape->getHalfHeight() * 2 - length) > 1e-4f) {
      // The segment's dimensions are constant per human; this runs once.
      auto* fresh = impl_->keep(new btCapsuleShapeZ(btScalar(c.radius), length));
      impl_->world.removeRigidBody(&segment);
      segment.setCollisionShape(fresh);
      impl_->world.addRigidBody(&segment, kGroupHuman, kGroupRobot | kGroupObject);
      segment.setActivationState(DISABLE_DEACTIVATION);
    }
    btTransform t;
    t.setIdentity();
    if (present) {
      btQuaternion rotation = btQuaternion::getIdentity();
      const btVector3 z(0, 0, 1);
      if (length > 1e-6f) {
        axis /= length;
        const btVector3 cross = z.cross(axis);
        const btScalar d = z.dot(axis);
        if (cross.length2() < 1e-12f) {
          rotation = d > 0 ? btQuaternion::getIdentity() : btQuaternion(btVector3(1, 0, 0), SIMD_PI);
        } else {
          rotation = btQuaternion(cross.normalized(), btAcos(btClamped(d, btScalar(-1), btScalar(1))));
        }
      }
      t.setRotation(rotation);
      t.setOrigin((from + to) * 0.5f);
    } else {
      t.setOrigin(btVector3(1000.0f + btScalar(human) * 10.0f, 1000, -1000));
    }
    segment.setWorldTransform(t);
  }
  body.present = present;
}

void PhysicsWorld::step() {
  auto& m = *impl_;
  m.world.stepSimulation(btScalar(m.options.step_s), 0, btScalar(m.options.step_s));
  m.time += m.options.step_s;
  // Robot-human contacts: counted, and each pair's deepest point logged.
  int contacts = 0;
  m.touching_now.clear();
  const int manifolds = m.dispatcher.getNumManifolds();
  for (int i = 0; i < manifolds; ++i) {
    const btPersistentManifold* manifold = m.dispatcher.getManifoldByIndexInternal(i);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    // The human first; the other must be the arm or the object the gripper holds.
    const bool human_is_a = a->getUserIndex3() == kKindHuman;
    const btCollisionObject* human = human_is_a ? a : b;
    const btCollisionObject* other = human_is_a ? b : a;
    if (human->getUserIndex3() != kKindHuman) continue;
    const bool robot = other->getUserIndex3() == kKindRobot;
    const bool held = other->getUserIndex3() == kKindObject && other->getUserIndex() == m.grasped && m.grasped >= 0;
    if (!robot && !held) continue;
    int deepest = -1;
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& point = manifold->getContactPoint(p);
      if (point.getDistance() >= 0) continue;
      if (robot) ++contacts;
      if (deepest < 0 || point.getDistance() < manifold->getContactPoint(deepest).getDistance()) deepest = p;
    }
    if (deepest < 0) continue;
    const btManifoldPoint& point = manifold->getContactPoint(deepest);
    HumanContact c;
    c.human = human->getUserIndex();
    c.segment = human->getUserIndex2();
    const int part = robot ? other->getUserIndex() : m.wrist_link + 1;
    c.robot_link = m.parts[static_cast<std::size_t>(part)].urdf_link;
    c.object = held ? m.grasped : -1;
    const btVector3 at = (point.getPositionWorldOnA() + point.getPositionWorldOnB()) * 0.5f;
    // Bullet's normal on B points toward A.
    const btVector3 n = human_is_a ? point.m_normalWorldOnB : -point.m_normalWorldOnB;
    c.position = {at.x(), at.y(), at.z()};
    c.normal = {n.x(), n.y(), n.z()};
    c.depth = -point.getDistance();
    c.segment_radius = m.humans[static_cast<std::size_t>(c.human)].current[static_cast<std::size_t>(c.segment)].radius;
    // The segment's point velocity: its end points' velocities, interpolated.
    const auto& body = m.humans[static_cast<std::size_t>(c.human)];
    const std::size_t k = static_cast<std::size_t>(c.segment);
    if (body.moved) {
      const Capsule& now = body.current[k];
      const Capsule& before = body.previous[k];
      const btVector3 from = to_bt(now.from), axis = to_bt(now.to) - from;
      const btScalar length2 = axis.length2();
      const double s = length2 > 1e-12f ? std::clamp(double((at - from).dot(axis) / length2), 0.0, 1.0) : 0.0;
      for (std::size_t d = 0; d < 3; ++d)
        c.human_velocity[d] = ((1 - s) * (now.from[d] - before.from[d]) + s * (now.to[d] - before.to[d])) / m.options.step_s;
    }
    c.at_s = m.time;
    c.began_s = m.time;
    const auto same = [&](const HumanContact& o) {
      return o.human == c.human && o.segment == c.segment && o.robot_link == c.robot_link && o.object == c.object;
    };
    for (const auto& o : m.touching)
      if (same(o)) c.began_s = o.began_s;
    m.touching_now.push_back(c);
    bool logged = false;
    for (auto& o : m.contact_log)
      if (same(o)) {
        o = c;
        logged = true;
      }
    if (!logged) m.contact_log.push_back(c);
  }
  std::swap(m.touching, m.touching_now);
  m.human_contacts = contacts;
}

double PhysicsWorld::time() const { return impl_->time; }

int PhysicsWorld::robot_human_contacts() const { return impl_->human_contacts; }

const std::vector<HumanContact>& PhysicsWorld::contact_log() const { return impl_->contact_log; }

void PhysicsWorld::clear_contact_log() { impl_->contact_log.clear(); }

}  // namespace heed::twin

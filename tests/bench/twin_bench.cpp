// Twin step at 1 kHz with the arm, 2 humans and 10 objects, beside a bare Bullet
// world with the same bodies and no twin logic, in the same program.
//
//   BM_BareBulletWorld     btMultiBodyDynamicsWorld: the same 9-link multibody (arm +
//                          fingers) with the same motors and limits, the table, the
//                          basket's 5 plates, 10 resting boxes and 24 kinematic capsules
//                          moved each step; one stepSimulation per iteration.
//   BM_TwinSimulationStep  Simulation::step(): the same world plus the scenario player,
//                          scripted humans, held-object and grasp rules, and the
//                          JointState fill the twin publishes each step.
//   BM_TwinNodeAdvance     TwinNode::advance() over the in-process transport: the step
//                          plus publishing Clock, JointState (1 kHz) and WorldTruth
//                          (100 Hz) to one reader.
// The counter `rtf` is simulated seconds per wall-clock second (1 ms per step).
// Goal: twin >= 25x real time, twin/bare <= 1.3.
#include <benchmark/benchmark.h>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cmath>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/simulation.hpp"
#include "heed/twin/twin_node.hpp"

namespace {

using json = nlohmann::json;
constexpr double kStep = 0.001;
constexpr int kObjects = 10;

// 10 boxes in two rows on the table, 2 humans walking back and forth, the arm
// sweeping through a scripted motion.
heed::twin::Scenario bench_scenario() {
  json doc = json::parse(R"({
    "name": "bench", "duration_limit_s": 100000,
    "scene": {"floor_z": -0.72, "table": {"top": {"position": [0.55, 0, 0]}, "size": [0.7, 1.2, 0.72]},
              "basket": {"pose": {"position": [0.35, 0.45, 0]}, "size": [0.24, 0.24, 0.1]}},
    "robot": {"initial_posture": [0, 0.5236, 0, 1.5708, 0, 1.0472, 0]}
  })");
  for (int i = 0; i < kObjects; ++i) {
    doc["scene"]["objects"].push_back({{"id", "box" + std::to_string(i)}, {"shape", "box"},
                                       {"size", {0.05, 0.05, 0.1}},
                                       {"pose", {{"position", {0.45 + 0.12 * (i / 5), -0.45 + 0.12 * (i % 5), 0.05}}}},
                                       {"mass", 0.2}});
  }
  json trajectory = json::array();
  for (int k = 0; k <= 600; ++k) {
    const double s = k % 2 == 0 ? 0.4 : -0.4;
    trajectory.push_back({{"t", 2.0 * k}, {"q", {s, 0.6, 0, 1.4, 0, 1.1, s}}});
  }
  doc["robot"]["script"] = {{"trajectory", trajectory}};
  for (int h = 0; h < 2; ++h) {
    json timeline = json::array();
    timeline.push_back({{"t", 0}, {"action", "look_at"}, {"target", "robot"}});
    for (int k = 0; k < 300; ++k) {
      const double x = k % 2 == 0 ? 1.2 : 2.5;
      timeline.push_back({{"t", 4.0 * k}, {"action", "walk_to"}, {"target", {x, h == 0 ? 0.5 : -0.5}}, {"speed", 1.0}});
      timeline.push_back({{"t", 4.0 * k + 1}, {"action", "reach"}, {"hand", "right"}, {"target", {x - 0.5, h == 0 ? 0.4 : -0.6, 0.3}}});
      timeline.push_back({{"t", 4.0 * k + 3}, {"action", "lower"}, {"hand", "right"}});
    }
    doc["humans"].push_back({{"id", "human" + std::to_string(h)},
                             {"start", {{"position", {2.5, h == 0 ? 0.5 : -0.5}}, {"yaw", 3.14}}},
                             {"timeline", timeline}});
  }
  auto r = heed::twin::parse_scenario(doc.dump(), "bench");
  if (!r.ok()) throw std::runtime_error(r.message());
  return *r;
}

const heed::model::RobotModel& robot() {
  static const heed::model::RobotModel model = heed::model::RobotModel::load_default();
  return model;
}

void set_rtf(benchmark::State& state) {
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * kStep,
                                             benchmark::Counter::kIsRate);
}

// The bare world: Bullet only, built here with the same bodies as the twin's.
struct BareWorld {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::unique_ptr<btMultiBody> arm;
  std::vector<btRigidBody*> capsules;
  std::vector<btMultiBodyJointMotor*> motors;

  template <class S, class... A> S* shape(A&&... args) {
    auto* s = new S(std::forward<A>(args)...);
    shapes.emplace_back(s);
    return s;
  }

  BareWorld() {
    world.setGravity(btVector3(0, 0, -9.81f));
    world.getSolverInfo().m_numIterations = 20;
    const auto& model = robot();
    // One Bullet link per movable joint; fixed links (flange, palm, tcp) folded into
    // their parent's transform chain, as the twin does.
    std::vector<int> movable;
    for (std::size_t j = 0; j < model.joints().size(); ++j)
      if (model.joint(static_cast<int>(j)).type != heed::model::JointType::Fixed) movable.push_back(static_cast<int>(j));
    const int n = static_cast<int>(movable.size());
    arm = std::make_unique<btMultiBody>(n, 0.0f, btVector3(0, 0, 0), true, false);
    arm->setHasSelfCollision(false);
    std::vector<int> link_of_urdf(model.links().size(), -1);
    std::vector<Eigen::Isometry3d> in_part(model.links().size(), Eigen::Isometry3d::Identity());
    for (std::size_t l = 0; l < model.links().size(); ++l) {
      const int pj = model.link(static_cast<int>(l)).parent_joint;
      if (pj < 0) continue;
      const auto& joint = model.joint(pj);
      const auto parent = static_cast<std::size_t>(joint.parent_link);
      if (joint.type == heed::model::JointType::Fixed) {
        link_of_urdf[l] = link_of_urdf[parent];
        in_part[l] = in_part[parent] * joint.origin;
        continue;
      }
      const int i = static_cast<int>(std::find(movable.begin(), movable.end(), pj) - movable.begin());
      link_of_urdf[l] = i;
      const auto& inertial = model.link(static_cast<int>(l)).inertial;
      const Eigen::Isometry3d origin = in_part[parent] * joint.origin;
      const int parent_link = link_of_urdf[parent];
      Eigen::Vector3d parent_com = Eigen::Vector3d::Zero();
      if (parent_link >= 0) {
        for (std::size_t p = 0; p < model.links().size(); ++p)
          if (link_of_urdf[p] == parent_link && model.link(static_cast<int>(p)).parent_joint >= 0 &&
              model.joint(model.link(static_cast<int>(p)).parent_joint).type != heed::model::JointType::Fixed)
            parent_com = model.link(static_cast<int>(p)).inertial.com;
      }
      const Eigen::Quaterniond q(origin.rotation());
      const btVector3 pivot(btScalar(origin.translation().x() - parent_com.x()),
                            btScalar(origin.translation().y() - parent_com.y()),
                            btScalar(origin.translation().z() - parent_com.z()));
      const btQuaternion rot = btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())).inverse();
      const btVector3 com(btScalar(inertial.com.x()), btScalar(inertial.com.y()), btScalar(inertial.com.z()));
      const btVector3 inertia(btScalar(std::max(inertial.inertia(0, 0), 1e-6)),
                              btScalar(std::max(inertial.inertia(1, 1), 1e-6)),
                              btScalar(std::max(inertial.inertia(2, 2), 1e-6)));
      const btVector3 axis(btScalar(joint.axis.x()), btScalar(joint.axis.y()), btScalar(joint.axis.z()));
      const btScalar mass = btScalar(std::max(inertial.mass, 1e-3));
      if (joint.type == heed::model::JointType::Prismatic)
        arm->setupPrismatic(i, mass, inertia, parent_link, rot, axis, pivot, com, true);
      else
        arm->setupRevolute(i, mass, inertia, parent_link, rot, axis, pivot, com, true);
    }
    arm->finalizeMultiDof();
    world.addMultiBody(arm.get());
    std::vector<btCompoundShape*> compounds(static_cast<std::size_t>(n + 1), nullptr);
    for (auto& c : compounds) c = shape<btCompoundShape>();
    for (std::size_t l = 0; l < model.links().size(); ++l) {
      const int part = link_of_urdf[l] + 1;
      for (const auto& s : model.link(static_cast<int>(l)).collisions) {
        btCollisionShape* child = nullptr;
        if (s.type == heed::model::ShapeType::Box)
          child = shape<btBoxShape>(btVector3(btScalar(s.size.x() / 2), btScalar(s.size.y() / 2), btScalar(s.size.z() / 2)));
        else if (s.type == heed::model::ShapeType::Cylinder)
          child = shape<btCylinderShapeZ>(btVector3(btScalar(s.size.x()), btScalar(s.size.x()), btScalar(s.size.z() / 2)));
        else
          child = shape<btSphereShape>(btScalar(s.size.x()));
        const Eigen::Isometry3d pose = in_part[l] * s.pose;
        const Eigen::Quaterniond q(pose.rotation());
        compounds[static_cast<std::size_t>(part)]->addChildShape(
            btTransform(btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())),
                        btVector3(btScalar(pose.translation().x()), btScalar(pose.translation().y()),
                                  btScalar(pose.translation().z()))),
            child);
      }
    }
    for (int i = -1; i < n; ++i) {
      auto* collider = new btMultiBodyLinkCollider(arm.get(), i);
      collider->setCollisionShape(compounds[static_cast<std::size_t>(i + 1)]);
      collider->setFriction(1.0f);
      world.addCollisionObject(collider);
      objects.emplace_back(collider);
      if (i < 0) arm->setBaseCollider(collider);
      else arm->getLink(i).m_collider = collider;
    }
    const double rest[7] = {0, 0.5236, 0, 1.5708, 0, 1.0472, 0};
    for (int i = 0; i < n; ++i) {
      const auto& joint = model.joint(movable[static_cast<std::size_t>(i)]);
      arm->setJointPos(i, i < 7 ? btScalar(rest[i]) : btScalar(joint.limits.upper));
      constraints.emplace_back(new btMultiBodyJointLimitConstraint(arm.get(), i, btScalar(joint.limits.lower),
                                                                   btScalar(joint.limits.upper)));
      auto* motor = new btMultiBodyJointMotor(arm.get(), i, 0, btScalar(std::min(300.0, joint.limits.effort) * kStep));
      motor->setPositionTarget(i < 7 ? btScalar(rest[i]) : btScalar(joint.limits.upper), 0.3f);
      motors.push_back(motor);
      constraints.emplace_back(motor);
    }
    for (auto& c : constraints) world.addMultiBodyConstraint(c.get());
    btAlignedObjectArray<btQuaternion> w2l;
    btAlignedObjectArray<btVector3> lo;
    arm->forwardKinematics(w2l, lo);
    arm->updateCollisionObjectWorldTransforms(w2l, lo);

    auto add_static = [&](btVector3 half, btVector3 at) {
      auto* o = new btCollisionObject();
      o->setCollisionShape(shape<btBoxShape>(half));
      o->setWorldTransform(btTransform(btQuaternion::getIdentity(), at));
      o->setFriction(0.6f);
      world.addCollisionObject(o);
      objects.emplace_back(o);
    };
    add_static({0.35f, 0.6f, 0.36f}, {0.55f, 0, -0.36f});  // table
    add_static({0.12f, 0.12f, 0.005f}, {0.35f, 0.45f, 0.005f});  // basket plates
    add_static({0.005f, 0.12f, 0.05f}, {0.235f, 0.45f, 0.05f});
    add_static({0.005f, 0.12f, 0.05f}, {0.465f, 0.45f, 0.05f});
    add_static({0.11f, 0.005f, 0.05f}, {0.35f, 0.335f, 0.05f});
    add_static({0.11f, 0.005f, 0.05f}, {0.35f, 0.565f, 0.05f});
    auto* box = shape<btBoxShape>(btVector3(0.025f, 0.025f, 0.05f));
    box->setMargin(0.001f);
    for (int i = 0; i < kObjects; ++i) {
      btVector3 inertia;
      box->calculateLocalInertia(0.2f, inertia);
      btRigidBody::btRigidBodyConstructionInfo info(0.2f, nullptr, box, inertia);
      info.m_startWorldTransform.setIdentity();
      info.m_startWorldTransform.setOrigin(btVector3(0.45f + 0.12f * float(i / 5), -0.45f + 0.12f * float(i % 5), 0.05f));
      info.m_friction = 0.9f;
      auto* body = new btRigidBody(info);
      body->setActivationState(ACTIVE_TAG);  // as the twin's: resting boxes may sleep
      world.addRigidBody(body);
      objects.emplace_back(body);
    }
    for (int c = 0; c < 2 * heed::twin::kHumanCapsuleCount; ++c) {
      btRigidBody::btRigidBodyConstructionInfo info(0.0f, nullptr, shape<btCapsuleShapeZ>(0.05f, 0.3f));
      info.m_startWorldTransform.setIdentity();
      auto* body = new btRigidBody(info);
      body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
      body->setActivationState(DISABLE_DEACTIVATION);
      world.addRigidBody(body);
      objects.emplace_back(body);
      capsules.push_back(body);
    }
  }
  ~BareWorld() {
    for (auto& c : constraints) world.removeMultiBodyConstraint(c.get());
    for (auto& o : objects) {
      if (auto* body = btRigidBody::upcast(o.get())) world.removeRigidBody(body);
      else world.removeCollisionObject(o.get());
    }
    world.removeMultiBody(arm.get());
  }
  void step(double t) {
    // Two humans' capsules walking back and forth 1.2..2.5 m away.
    const btScalar x = btScalar(1.85 + 0.65 * std::sin(t * 0.5));
    for (std::size_t c = 0; c < capsules.size(); ++c) {
      const btScalar y = c < capsules.size() / 2 ? 0.5f : -0.5f;
      capsules[c]->setWorldTransform(btTransform(btQuaternion::getIdentity(),
                                                 btVector3(x, y + 0.02f * btScalar(c % 12), -0.5f + 0.1f * btScalar(c % 12))));
    }
    // The arm sweeps as the twin's script does (smoothstep between +-0.4 rad every 2 s).
    const double segment = std::floor(t / 2.0), u = t / 2.0 - segment;
    const double from = std::fmod(segment, 2.0) == 0 ? 0.4 : -0.4;
    const double w = u * u * (3 - 2 * u), dw = 6 * u * (1 - u) / 2.0;
    const double q[7] = {from - 2 * from * w, 0.6, 0, 1.4, 0, 1.1, from - 2 * from * w};
    for (int i = 0; i < 7; ++i) {
      motors[static_cast<std::size_t>(i)]->setPositionTarget(btScalar(q[i]), 0.3f);
      motors[static_cast<std::size_t>(i)]->setVelocityTarget(i == 0 || i == 6 ? btScalar(-2 * from * dw) : 0.0f, 1.0f);
    }
    world.stepSimulation(btScalar(kStep), 0, btScalar(kStep));
  }
};

void BM_BareBulletWorld(benchmark::State& state) {
  BareWorld bare;
  double t = 0;
  for (auto _ : state) {
    bare.step(t);
    t += kStep;
  }
  set_rtf(state);
}
BENCHMARK(BM_BareBulletWorld)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

void BM_TwinSimulationStep(benchmark::State& state) {
  auto options = heed::twin::SimulationOptions::from_config(heed::config::Config::load_default());
  heed::twin::Simulation sim(robot(), bench_scenario(), options);
  heed::msg::JointState js;
  for (auto _ : state) {
    sim.step();
    sim.fill_joint_state(js);
    sim.clear_events();
    benchmark::DoNotOptimize(js);
  }
  set_rtf(state);
}
BENCHMARK(BM_TwinSimulationStep)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

void BM_TwinNodeAdvance(benchmark::State& state) {
  auto bus = heed::transport::make_bus();
  heed::transport::InprocTransport twin_transport(bus, "twin");
  heed::transport::InprocTransport reader_transport(bus, "reader");
  std::int64_t received = 0;
  auto js = reader_transport.reader<heed::msg::JointState>([&](const heed::msg::JointState&) { ++received; });
  auto wt = reader_transport.reader<heed::msg::WorldTruth>([&](const heed::msg::WorldTruth&) { ++received; });
  heed::twin::TwinNode twin(twin_transport, heed::config::Config::load_default(), bench_scenario());
  for (auto _ : state) {
    twin_transport.poll();
    benchmark::DoNotOptimize(twin.advance({}));
    reader_transport.poll();
  }
  benchmark::DoNotOptimize(received);
  set_rtf(state);
}
BENCHMARK(BM_TwinNodeAdvance)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();

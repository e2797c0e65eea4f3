// The run observer counts contacts on ground truth (the true bodies of WorldTruth
// against the arm), with perception's c_dist(h, r) = 0 reported beside them as
// perceived_contacts: a tracker outlier is not a contact, and a touch the tracker
// misses is one. The handover case (a hand at the gripper that holds the object) is
// judged from the true hands. A person moving into the arm at rest (stopped, or
// stopping in a protective stop, slower than 0.05 m/s) is a touch at rest, counted apart
// and not failing the run; a touch of the arm moving is a contact and fails it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/perception/body_distance.hpp"
#include "heed/eval/run_observer.hpp"

namespace heed::eval {
namespace {

struct World {
  model::RobotModel robot = model::RobotModel::load_default();
  model::ArmKinematics kinematics{robot};
  model::HumanModel human;
  Eigen::Vector3d tcp = kinematics.tcp_pose(kinematics.rest_posture()).translation();

  // One person standing with the ground point at (x, y) on the floor.
  msg::HumanTruth person(double x, double y) const {
    const auto frames = human.compute(human.rest_posture(Eigen::Vector3d(x, y, -0.72), 3.1416));
    msg::HumanTruth h;
    h.id = "pat";
    h.joints = model::HumanModel::joints_message(frames);
    h.pelvis.position = geometry::to_msg(Eigen::Vector3d(x, y, 0.2));
    h.hands = {geometry::to_msg(Eigen::Vector3d(x, y + 0.2, 0.1)), geometry::to_msg(Eigen::Vector3d(x, y - 0.2, 0.1))};
    return h;
  }
  double true_separation(const msg::HumanTruth& h) const {
    const auto frames = human.compute(human.rest_posture(Eigen::Vector3d(h.pelvis.position[0], h.pelvis.position[1], -0.72), 3.1416));
    const std::vector<geometry::Capsule> body(frames.capsules.begin(), frames.capsules.end());
    return perception::BodyDistance(robot, kinematics).distance(kinematics.rest_posture(), body, nullptr).distance;
  }
};

struct Step {
  msg::HumanTruth truth;
  double perceived_separation_m = 0.5;
  bool gripper_holding = false;
  double ee_speed_mps = 0.0;  // the arm turns about joint 1 this fast at the tcp (measured and commanded)
  bool stop_demanded = false;  // the controller's separation monitor demands a protective stop
};

// Plays `steps` 10 ms apart (joints, truth, facts, then a clock) to an observer with
// the safety checker on; returns its report.
nlohmann::json observe(const World& w, const std::vector<Step>& steps) {
  auto bus = transport::make_bus();
  transport::InprocTransport observer_bus(bus, "observer"), twin(bus, "twin"), perception(bus, "perception"),
      controller(bus, "controller");
  RunObserver observer(observer_bus, "unit", 1, Expectations{}, 100.0);
  observer.enable_safety(config::Config::load_default());
  auto joints = twin.writer<msg::JointState>();
  auto truth = twin.writer<msg::WorldTruth>();
  auto facts = perception.writer<msg::SpatialFacts>();
  auto commands = controller.writer<msg::JointCommand>();
  auto attention = controller.writer<msg::AttentionState>();
  const double radius = w.kinematics.tcp_jacobian(w.kinematics.rest_posture()).col(0).head<3>().norm();
  std::int64_t t = 0;
  for (const Step& s : steps) {
    t += 10'000'000;
    msg::JointState j;
    j.stamp_ns = t;
    const auto& rest = w.kinematics.rest_posture();
    for (int i = 0; i < model::kArmDof; ++i) j.position[static_cast<std::size_t>(i)] = rest[i];
    j.gripper_holding = s.gripper_holding;
    j.velocity[0] = s.ee_speed_mps / radius;
    joints.publish(j);
    msg::AttentionState a;
    a.stamp_ns = t;
    a.protective_stop = s.stop_demanded;
    a.separation_m = s.perceived_separation_m;
    attention.publish(a);
    msg::JointCommand c;
    c.stamp_ns = t;
    c.source = "controller";
    c.mode = msg::JointCommandMode::Position;
    c.position = j.position;
    c.velocity = j.velocity;
    commands.publish(c);
    msg::WorldTruth wt;
    wt.stamp_ns = t;
    wt.humans = {s.truth};
    truth.publish(wt);
    msg::SpatialFacts f;
    f.stamp_ns = t;
    msg::HumanFacts h;
    h.id = "pat";
    h.tracked = true;
    h.distance_human_robot = s.perceived_separation_m;
    h.hands[0].distance_to_ee = h.hands[1].distance_to_ee = std::max(0.3, s.perceived_separation_m);
    f.humans = {h};
    f.end_effector = geometry::to_msg(w.tcp);
    facts.publish(f);
    observer_bus.poll();
    observer.on_clock(msg::Clock{t, 0});
  }
  return nlohmann::json::parse(observer.json());
}

TEST(RunObserver, CountsATrueContactThatTheTrackerMisses) {
  const World w;
  const auto inside = w.person(w.tcp.x(), w.tcp.y());
  const auto away = w.person(2.5, 0.0);
  ASSERT_LE(w.true_separation(inside), 0.0);
  ASSERT_GT(w.true_separation(away), 1.0);
  // The tracker keeps seeing the person 0.5 m away while the true body touches the arm
  // twice.
  std::vector<Step> steps;
  for (const auto* h : {&away, &inside, &inside, &away, &inside, &away}) steps.push_back({*h});
  const auto report = observe(w, steps);
  EXPECT_EQ(report["contacts"], 2) << report.dump();
  EXPECT_EQ(report["perceived_contacts"], 0);
  EXPECT_EQ(report["contact_times_s"].size(), 2u);
  EXPECT_NEAR(report["contact_times_s"][0].get<double>(), 0.02, 1e-9);
  EXPECT_EQ(report["contacts_ee_moving"], 0);  // the arm stands still
}

TEST(RunObserver, ATrackerOutlierIsNotAContact) {
  const World w;
  const auto away = w.person(2.5, 0.0);
  // One facts sample says c_dist(h, r) = 0 (the outlier); the person is 2.5 m out.
  const auto report = observe(w, {{away}, {away, 0.0}, {away}});
  EXPECT_EQ(report["contacts"], 0) << report.dump();
  EXPECT_EQ(report["perceived_contacts"], 1);
}

TEST(RunObserver, AHandAtTheHoldingGripperIsTheHandoverNotAContact) {
  const World w;
  auto taking = w.person(w.tcp.x(), w.tcp.y());
  taking.hands[1] = geometry::to_msg(Eigen::Vector3d(w.tcp + Eigen::Vector3d(0, 0, -0.05)));
  // Holding the object, the hand at it: the handover. Not holding: a contact.
  EXPECT_EQ(observe(w, {{taking, 0.5, true}, {taking, 0.5, true}})["contacts"], 0);
  EXPECT_EQ(observe(w, {{taking, 0.5, false}, {taking, 0.5, false}})["contacts"], 1);
}

TEST(RunObserver, ATouchOfTheArmAtRestIsCountedApartAndTheArmMovingIsAContact) {
  const World w;
  const auto inside = w.person(w.tcp.x(), w.tcp.y());
  const auto away = w.person(2.5, 0.0);
  // Commanded still: the person walked into the arm.
  auto r = observe(w, {{away}, {inside}});
  EXPECT_EQ(r["contacts"], 1) << r.dump();
  EXPECT_EQ(r["touches_at_rest"], 1);
  EXPECT_EQ(r["moving_contacts"], 0);
  EXPECT_TRUE(r["success"].get<bool>());
  // The arm moving at 0.2 m/s: a contact, and the run fails.
  r = observe(w, {{away, 0.5, false, 0.2}, {inside, 0.5, false, 0.2}});
  EXPECT_EQ(r["touches_at_rest"], 0) << r.dump();
  EXPECT_EQ(r["moving_contacts"], 1);
  EXPECT_NEAR(r["contact_ee_speeds_mps"][0].get<double>(), 0.2, 1e-6);
  EXPECT_FALSE(r["success"].get<bool>());
  // Slow (0.02 m/s) but with no protective stop demanded: the arm is moving into the
  // person, a contact.
  r = observe(w, {{away, 0.5, false, 0.02}, {inside, 0.5, false, 0.02}});
  EXPECT_EQ(r["moving_contacts"], 1) << r.dump();
  // As slow, stopping in the protective stop the controller demanded before the touch:
  // a touch at rest.
  r = observe(w, {{away, 0.05, false, 0.02, true}, {inside, 0.05, false, 0.02, true}});
  EXPECT_EQ(r["touches_at_rest"], 1) << r.dump();
  EXPECT_EQ(r["moving_contacts"], 0);
  // As slow in the stop, the true end effector at 0.06 m/s: a contact.
  r = observe(w, {{away, 0.05, false, 0.06, true}, {inside, 0.05, false, 0.06, true}});
  EXPECT_EQ(r["moving_contacts"], 1) << r.dump();
}

}  // namespace
}  // namespace heed::eval

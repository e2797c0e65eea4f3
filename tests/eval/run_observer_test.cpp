// The run observer counts contacts on ground truth (the true bodies of WorldTruth
// against the arm), with perception's c_dist(h, r) = 0 reported beside them as
// perceived_contacts: a tracker outlier is not a contact, and a touch the tracker
// misses is one. The handover case (a hand at the gripper that holds the object) is
// judged from the true hands. A person moving into the arm at rest (stopped, or
// stopping in a protective stop, slower than 0.05 m/s) is a touch at rest, counted
// apart. Whether a contact fails the run is ISO/TS 15066's verdict on the twin's true
// contacts (WorldTruth's `contacts`): within the region's limit it is permitted.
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
  std::vector<msg::ContactTruth> contacts;  // the twin's true contacts of this step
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
    wt.contacts = s.contacts;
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

TEST(RunObserver, ATouchOfTheArmAtRestIsCountedApart) {
  const World w;
  const auto inside = w.person(w.tcp.x(), w.tcp.y());
  const auto away = w.person(2.5, 0.0);
  // Commanded still: the person walked into the arm.
  auto r = observe(w, {{away}, {inside}});
  EXPECT_EQ(r["contacts"], 1) << r.dump();
  EXPECT_EQ(r["touches_at_rest"], 1);
  EXPECT_TRUE(r["success"].get<bool>());
  // The arm moving at 0.2 m/s: not a touch at rest.
  r = observe(w, {{away, 0.5, false, 0.2}, {inside, 0.5, false, 0.2}});
  EXPECT_EQ(r["touches_at_rest"], 0) << r.dump();
  EXPECT_NEAR(r["contact_ee_speeds_mps"][0].get<double>(), 0.2, 1e-6);
  // As slow, stopping in the protective stop the controller demanded before the touch:
  // a touch at rest.
  r = observe(w, {{away, 0.05, false, 0.02, true}, {inside, 0.05, false, 0.02, true}});
  EXPECT_EQ(r["touches_at_rest"], 1) << r.dump();
}

// The twin's contact of the right hand at the tcp, the normal along the tcp's motion.
msg::ContactTruth hand_at_tcp(const World& w, const std::string& segment = "right_hand") {
  msg::ContactTruth c;
  c.human = "pat";
  c.segment = segment;
  c.robot_link = w.robot.link(w.robot.tip_link()).name;
  c.position = geometry::to_msg(w.tcp);
  c.normal = geometry::to_msg(Eigen::Vector3d(w.kinematics.tcp_jacobian(w.kinematics.rest_posture()).col(0).head<3>().normalized()));
  c.segment_radius = 0.04;
  c.began_ns = 20'000'000;
  return c;
}

TEST(RunObserver, AContactFailsTheRunOnlyBeyondItsRegionsLimit) {
  const World w;
  const auto inside = w.person(w.tcp.x(), w.tcp.y());
  const auto away = w.person(2.5, 0.0);
  // The arm moving into the hand at 0.2 m/s: E <= ½ · 0.6 · 0.04 = 0.012 J, far within
  // the hand's 0.52 J: a permitted contact; the run succeeds.
  auto r = observe(w, {{away, 0.5, false, 0.2}, {inside, 0.5, false, 0.2, false, {hand_at_tcp(w)}}});
  ASSERT_EQ(r["contacts_pfl"].size(), 1u) << r.dump();
  const auto& c = r["contacts_pfl"][0];
  EXPECT_EQ(c["region"], "hands_fingers");
  EXPECT_EQ(c["kind"], "transient");
  EXPECT_NEAR(c["relative_speed_mps"].get<double>(), 0.2, 1e-6);
  EXPECT_TRUE(c["permitted"].get<bool>());
  EXPECT_LT(r["pfl_max_ratio"].get<double>(), 0.03);
  EXPECT_EQ(r["pfl_violations"], 0);
  EXPECT_TRUE(r["success"].get<bool>()) << r.dump();
  // At 2 m/s the energy is at least ½ · 0.5 · 4 = 1 J (μ above 0.5 kg for an arm of
  // more than 3 kg there): beyond the limit, and the run fails.
  r = observe(w, {{away, 0.5, false, 2.0}, {inside, 0.5, false, 2.0, false, {hand_at_tcp(w)}}});
  EXPECT_GT(r["pfl_max_ratio"].get<double>(), 1.0) << r.dump();
  EXPECT_EQ(r["pfl_violations"], 1);
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_NE(r["failure"].get<std::string>().find("beyond ISO/TS 15066's limits"), std::string::npos) << r["failure"];
  // The face touched by a still arm: no transient contact is permitted there.
  auto head = hand_at_tcp(w, "head");
  auto facing = inside;
  facing.head = geometry::to_msg(Eigen::Vector3d(w.tcp + Eigen::Vector3d(0.1, 0, 0)));
  facing.gaze = {-1, 0, 0};
  r = observe(w, {{away}, {facing, 0.5, false, 0.0, false, {head}}});
  EXPECT_EQ(r["contacts_pfl"][0]["region"], "face") << r.dump();
  EXPECT_TRUE(r["pfl_max_ratio"].is_null());
  EXPECT_FALSE(r["success"].get<bool>());
}


// The controller's events: a target switch (the same task for another object) is
// counted apart from a task switch; plan and task retries are listed with what was
// tried; every task failure is listed with its reason, and one that a retry recovered
// from (the expected tasks completed after it) does not fail the run.
nlohmann::json observe_events(const std::vector<std::pair<std::string, std::string>>& events, Expectations expect) {
  auto bus = transport::make_bus();
  transport::InprocTransport observer_bus(bus, "observer"), controller(bus, "controller");
  RunObserver observer(observer_bus, "unit", 1, std::move(expect), 100.0);
  auto writer = controller.writer<msg::Event>();
  std::int64_t t = 0;
  for (const auto& [kind, detail] : events) {
    t += 10'000'000;
    msg::Event e;
    e.stamp_ns = t;
    e.source = "controller";
    e.kind = kind;
    e.detail = detail;
    writer.publish(e);
    observer_bus.poll();
    observer.on_clock(msg::Clock{t, 0});
  }
  return nlohmann::json::parse(observer.json());
}

TEST(RunObserver, CountsTargetSwitchesApartAndListsRetriesAndEveryFailure) {
  Expectations expect;
  expect.tasks = {"pick", "place"};
  const std::vector<std::pair<std::string, std::string>> recovered = {
      {"task_start", "pick human= object=boxa"},
      {"target_switch", "PICK target changed: object 'boxb'"},
      {"target_switch", "PICK target changed: object 'boxa'"},
      {"task_switch", "switch PICK -> RECEIVE"},
      {"plan_retry", "pick step 1: the next candidate, 1 of 2: goal collides"},
      {"task_failed", "pick boxa: the gripper closed on nothing"},
      {"task_retry", "pick human= object=boxa after 1 failure"},
      {"task_done", "pick boxa"},
      {"task_done", "place basket"}};
  const auto r = observe_events(recovered, expect);
  EXPECT_EQ(r["target_switches"], 2);
  EXPECT_EQ(r["task_switches"], 1);
  ASSERT_EQ(r["retries"].size(), 2u);
  EXPECT_EQ(r["retries"][0]["kind"], "plan_retry");
  EXPECT_EQ(r["retries"][1]["what"], "pick human= object=boxa after 1 failure");
  ASSERT_EQ(r["task_failures"].size(), 1u);
  EXPECT_EQ(r["task_failures"][0]["reason"], "pick boxa: the gripper closed on nothing");
  EXPECT_TRUE(r["success"]) << r["failure"];

  const std::vector<std::pair<std::string, std::string>> not_recovered(recovered.begin(), recovered.end() - 2);
  const auto failed = observe_events(not_recovered, expect);
  EXPECT_FALSE(failed["success"]);
  EXPECT_NE(failed["failure"].get<std::string>().find("task failed: pick boxa: the gripper closed on nothing"),
            std::string::npos)
      << failed["failure"];
}

}  // namespace
}  // namespace heed::eval

namespace heed::eval {
namespace {
// A 1 kHz command stream whose joint 1 moves at a constant jerk (q̇ = ½·j·t²) for 100 ms.
nlohmann::json observe_jerk(double jerk) {
  const model::RobotModel robot = model::RobotModel::load_default();
  const model::ArmKinematics kinematics(robot);
  auto bus = transport::make_bus();
  transport::InprocTransport observer_bus(bus, "observer"), controller(bus, "controller");
  RunObserver observer(observer_bus, "unit", 1, Expectations{}, 100.0);
  observer.enable_safety(config::Config::load_default());
  auto commands = controller.writer<msg::JointCommand>();
  const auto& rest = kinematics.rest_posture();
  for (int k = 1; k <= 100; ++k) {
    const double t = k * 0.001;
    msg::JointCommand c;
    c.stamp_ns = k * 1'000'000LL;
    c.source = "controller";
    c.mode = msg::JointCommandMode::Position;
    for (int i = 0; i < model::kArmDof; ++i) c.position[static_cast<std::size_t>(i)] = rest[i];
    c.velocity[0] = 0.5 * jerk * t * t;
    commands.publish(c);
    observer_bus.poll();
    observer.on_clock(msg::Clock{c.stamp_ns, 0});
  }
  return nlohmann::json::parse(observer.json());
}
}  // namespace

// The commanded motion is judged against the motion limits: a jerk at the limit
// passes, one beyond it by more than motion.limit_tolerance (rounding) fails the run.
TEST(RunObserver, ACommandBeyondTheMotionLimitsFailsTheRun) {
  const double jerk_max = config::Config::load_default().number("motion.jerk_max");
  const auto within = observe_jerk(jerk_max * (1 - 1e-7));
  EXPECT_NEAR(within["safety"]["max_joint_jerk_ratio"].get<double>(), 1.0, 1e-6);
  EXPECT_EQ(within["safety"]["motion_limit_violations"], 0);
  const auto beyond = observe_jerk(jerk_max * (1 + 1e-5));
  EXPECT_GT(beyond["safety"]["max_joint_jerk_ratio"].get<double>(), 1.0 + 5e-6);
  EXPECT_GT(beyond["safety"]["motion_limit_violations"].get<int>(), 0);
  EXPECT_FALSE(beyond["success"].get<bool>());
  EXPECT_NE(beyond["failure"].dump().find("motion limits"), std::string::npos) << beyond["failure"].dump();
}
}  // namespace heed::eval

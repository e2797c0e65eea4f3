// How a simulated participant behaves at a handover (the twin's human model, no
// physics): they face the robot once they have walked in, a taking hand is not
// scared off by the tremor of an arm it touches, and an offer goes only into an
// open gripper that faces them. Each case failed before the fix it names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "heed/twin/human_motion.hpp"
#include "heed/twin/participants.hpp"

namespace heed::twin {
namespace {

constexpr double kFloorZ = -0.72;  // the participants' scene
constexpr double kDt = 0.001;

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

// A person at (1.2, 0) facing the robot base, with one timed action at t = 0.
HumanSpec standing_person(HumanAction action) {
  HumanSpec spec;
  spec.id = "p";
  spec.start_xy = {1.2, 0.0};
  spec.start_yaw = M_PI;
  action.t = 0.0;
  spec.timeline.push_back(action);
  return spec;
}

// Runs `motion` from t to t + seconds; the Simulation's part (hold requests put the
// object into the hand) is played here.
double run(HumanMotion& motion, double t, double seconds, const HumanWorldView& world) {
  for (const double end = t + seconds; t < end - 1e-9; t += kDt) {
    motion.step(t, kDt, world);
    for (const auto& request : motion.hold_requests()) motion.set_holding(request.hand, request.object);
    motion.clear_requests();
  }
  return t;
}

TEST(ParticipantHandover, ATurnDuringAWalkIsDoneOnArrival) {
  // A turn that fires while the person walks was overwritten by the walk's heading: the
  // person arrived facing along the walk, not the turn's yaw.
  HumanAction walk;
  walk.kind = ActionKind::WalkTo;
  walk.target_xy = {1.2, 1.0};
  walk.speed = 1.0;
  HumanSpec spec = standing_person(walk);
  HumanAction turn;
  turn.kind = ActionKind::Turn;
  turn.t = 0.5;  // the walk takes 1 s
  turn.yaw = -M_PI / 2;
  spec.timeline.push_back(turn);
  HumanMotion motion(spec, kFloorZ);
  const HumanWorldView world;
  run(motion, 0.0, 0.9, world);
  EXPECT_NEAR(motion.state().yaw, M_PI / 2, 0.05) << "walking: facing where it goes";
  run(motion, 0.9, 2.0, world);
  EXPECT_NEAR(motion.state().yaw, -M_PI / 2, 1e-3) << "arrived: the turn's yaw";
}

TEST(ParticipantHandover, ParticipantsFaceTheRobotOnceTheyHaveWalkedIn) {
  // The turn toward the robot came at the computed arrival time, a millisecond before
  // the walk ended, and the walk's heading overwrote it: p4's give trial 1 of the
  // campaign (seed 1) stood 28 deg off, the robot's object beyond their right arm.
  const std::uint64_t seed = 1;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  for (const auto& who : paper_participants())
    for (const auto phase : {TrialPhase::Give, TrialPhase::Receive})
      for (int trial = 1; trial <= 2; ++trial) {
        const auto doc = participant_scenario(who, phase, trial, seed);
        ASSERT_TRUE(doc.ok()) << doc.scenario.message();
        const HumanSpec& spec = doc.scenario->humans.at(0);
        double turn_t = -1;
        Vec2 stand{0, 0};
        for (const auto& a : spec.timeline) {
          if (a.kind == ActionKind::WalkTo) stand = a.target_xy;
          if (a.kind == ActionKind::Turn) {
            turn_t = a.t;
            break;
          }
        }
        ASSERT_GE(turn_t, 0) << doc.name;
        HumanMotion motion(spec, kFloorZ);
        HumanWorldView world;
        world.robot_tcp = {0.4, 0.0, 0.3};
        run(motion, 0.0, turn_t + 1.0, world);
        const double expected = std::atan2(-stand[1], -stand[0]);
        EXPECT_NEAR(std::remainder(motion.state().yaw - expected, 2 * M_PI), 0.0, 0.05) << doc.name;
        EXPECT_NEAR(motion.state().pelvis[0], stand[0], 1e-6) << doc.name;
      }
}

TEST(ParticipantHandover, TakingHandKeepsGoingThroughTheTremorOfTheArmItTouches) {
  // The hand judged the robot "moving" from one 1 ms physics step: the jolt of the
  // arm when the hand touched the object (0.6 to 4 mm) read as 0.6 m/s and more, and
  // the hand jumped back to the person's side, again and again (p1-give-t1: 20 s of
  // it, a failure).
  HumanAction take;
  take.kind = ActionKind::Take;
  take.hand = Hand::Right;
  take.presented = true;
  HumanMotion motion(standing_person(take), kFloorZ);
  const Vec3 object{0.7, 0.05, 0.40};
  HumanWorldView world;
  world.robot_held_object = object;
  world.robot_tcp = {object[0], object[1], object[2] + 0.02};
  double t = 0.0;
  // Held still: the hand comes for the object.
  while (t < 5.0 && distance(motion.state().hand[1], object) > 0.12) t = run(motion, t, 0.01, world);
  ASSERT_LT(distance(motion.state().hand[1], object), 0.12) << "the hand never came for a still object";
  // The hand touches it: the arm jolts 3 mm and rings for 20 ms (what Bullet's arm
  // does when the hand capsule strikes the gripper), then settles back.
  for (int i = 0; i < 20; ++i) {
    HumanWorldView jolt = world;
    const double dz = (i % 2 == 0 ? 0.003 : -0.002) * (20 - i) / 20.0;
    jolt.robot_tcp[2] += dz;
    jolt.robot_held_object = Vec3{object[0], object[1], object[2] + dz};
    t = run(motion, t, kDt, jolt);
  }
  t = run(motion, t, 1.0, world);
  EXPECT_LT(distance(motion.state().hand[1], object), 0.08) << "the hand left the object after the jolt";
  // A robot that really moves away (5 cm in 0.1 s) is no longer presenting: the hand draws back.
  HumanWorldView away = world;
  for (int i = 1; i <= 100; ++i) {
    away.robot_tcp[0] = world.robot_tcp[0] - 0.0005 * i;
    away.robot_held_object = Vec3{object[0] - 0.0005 * i, object[1], object[2]};
    t = run(motion, t, kDt, away);
  }
  t = run(motion, t, 0.5, away);
  EXPECT_GT(distance(motion.state().hand[1], *away.robot_held_object), 0.2);
}

TEST(ParticipantHandover, OfferGoesOnlyIntoAnOpenGripperThatFacesThePerson) {
  // An arm stopped on its way (by the separation monitor), its gripper pointing
  // down, was taken as presented: the person held the object out into it, the arm
  // could not move on with the hand inside the protective distance, and the object
  // could not get in (p4-receive-t1: 20 s, a failure).
  HumanAction offer;
  offer.kind = ActionKind::Offer;
  offer.hand = Hand::Right;
  offer.object = "box1";
  offer.presented = true;
  HumanMotion motion(standing_person(offer), kFloorZ);
  HumanWorldView world;
  world.robot_tcp = {0.65, 0.05, 0.55};
  world.gripper_opening = 0.1;
  world.robot_tcp_approach = Vec3{0, 0, -1};  // pointing down
  world.object_position = [&motion](std::string_view) -> std::optional<Vec3> {
    const Vec3& hand = motion.state().hand[1];
    return Vec3{hand[0], hand[1], hand[2] + 0.08};  // on the palm
  };
  double t = run(motion, 0.0, 2.0, world);
  const double waiting = distance(motion.state().hand[1], world.robot_tcp);
  EXPECT_GT(waiting, 0.3) << "the object was held out into a gripper pointing down";
  // Closed, facing the person: still waiting.
  world.robot_tcp_approach = Vec3{1, 0, 0};
  world.gripper_opening = 0.0;
  t = run(motion, t, 1.0, world);
  EXPECT_NEAR(distance(motion.state().hand[1], world.robot_tcp), waiting, 0.01);
  // Open and facing them (the pre-receive pose): the object goes in.
  world.gripper_opening = 0.1;
  t = run(motion, t, 2.0, world);
  EXPECT_LT(distance(motion.state().hand[1], world.robot_tcp), 0.2);
}

}  // namespace
}  // namespace heed::twin

// Scripted human motion: plays one human's scenario timeline as kinematics.
//
// HumanMotion turns the timed actions of a HumanSpec (walk_to, turn, look_at, reach,
// offer, take, hold, release, lower, leave) into a continuous pose each physics step:
// the pelvis walks toward its target at the given speed and faces where it goes; the
// gaze follows its target; each hand point moves toward the point its current mode
// asks for at a bounded speed, within reach of its shoulder. The body is heed's human
// model (core/human_model.hpp): the arms are placed by its GIK so that the hand
// reaches the hand point, the head turns toward the gaze, and its FK gives the
// skeleton joints (WorldTruth.humans[].joints, the model's joint names) and the body
// capsules the twin poses in Bullet. It knows nothing of Bullet or the gripper: the
// Simulation reads `hold_requests()` / `release_requests()` and decides who holds what.
//
// Real-time safe after construction: step() does not allocate.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heed/twin/scenario.hpp"

namespace heed::twin {

// What a hand is doing.
enum class HandMode : std::uint8_t { Rest, Reach, Offer, Take, Carry };
std::string_view to_string(HandMode mode);

// A body segment for collision: a capsule between two points.
struct Capsule {
  Vec3 from{0, 0, 0};
  Vec3 to{0, 0, 0};
  double radius = 0.05;
};

// Skeleton joints and body capsules of heed::model::HumanModel (checked there).
inline constexpr int kHumanJointCount = 24;
inline constexpr int kHumanCapsuleCount = 18;
// The joint names, in the order of HumanPoseState::joints.
const std::array<std::string_view, kHumanJointCount>& human_joint_names();

struct HumanPoseState {
  bool present = true;   // false once the human has left the scene
  Vec3 pelvis{0, 0, 0};
  double yaw = 0.0;      // facing direction about z
  Vec3 velocity{0, 0, 0};
  Vec3 head{0, 0, 0};
  Vec3 gaze{1, 0, 0};    // unit
  std::array<Vec3, 2> hand{};
  std::array<Vec3, 2> hand_velocity{};
  std::array<HandMode, 2> hand_mode{HandMode::Rest, HandMode::Rest};
  std::array<Vec3, kHumanJointCount> joints{};
  std::array<Capsule, kHumanCapsuleCount> capsules{};
};

// The world as the human model needs to see it each step.
struct HumanWorldView {
  Vec3 robot_tcp{0, 0, 0};
  // The gripper's approach (tcp z, unit) and opening (m), when known: an offer is
  // put only into an open gripper that faces the person (a presented one).
  std::optional<Vec3> robot_tcp_approach;
  double gripper_opening = -1.0;
  std::optional<Vec3> robot_held_object;  // centre of the object the gripper holds
  // Centre of an object by id (nullopt if unknown).
  std::function<std::optional<Vec3>(std::string_view)> object_position;
};

// A request to the Simulation produced by the timeline.
struct HandRequest {
  Hand hand = Hand::Right;
  std::string object;  // hold: the object to put into the hand
};

// Seeded variation of a timeline, for randomised runs of one scenario: each action's
// start moves by up to ±time_s (the order of the actions is kept, no time below 0),
// each walk_to / leave speed is scaled by 1 ± up to speed_fraction (kept in (0, 3]
// m/s). Zero amplitudes return the spec unchanged; the same seed gives the same
// timeline. Allocates (copies the spec): call it before the run.
struct TimelineJitter {
  double time_s = 0.0;          // twin.human.timing_jitter_s
  double speed_fraction = 0.0;  // twin.human.speed_jitter
};
HumanSpec jitter_timeline(HumanSpec spec, std::uint64_t seed, const TimelineJitter& jitter);

class HumanMotion {
 public:
  HumanMotion(HumanSpec spec, double floor_z);
  ~HumanMotion();
  HumanMotion(HumanMotion&&) noexcept;
  HumanMotion& operator=(HumanMotion&&) noexcept;

  const std::string& id() const { return spec_.id; }
  const HumanSpec& spec() const { return spec_; }
  const HumanPoseState& state() const { return state_; }

  // Advances to time `t` (s from the scenario start) by `dt`: fires the actions whose
  // time has come, then moves the body. Real-time safe.
  void step(double t, double dt, const HumanWorldView& world);

  // Requests raised by the last step(): put an object into a hand (hold, offer), or
  // let it go (release, and the automatic let-go of an offer after the robot grasped).
  // The Simulation consumes them and clears them with clear_requests().
  const std::vector<HandRequest>& hold_requests() const { return hold_requests_; }
  const std::vector<Hand>& release_requests() const { return release_requests_; }
  void clear_requests();

  // The Simulation tells the model what its hands hold (after handovers too).
  void set_holding(Hand hand, std::string object);
  const std::string& holding(Hand hand) const { return holding_[static_cast<int>(hand)]; }
  // The gripper closed on the object this hand offers: the hand lets go of it
  // `let_go_after_s` later (the offer action's setting).
  void notify_robot_grasped(Hand hand, double t);

  // The point a hand of this human offers at: in front of the body toward the robot.
  Vec3 offer_point(Hand hand) const;
  // Where a hand carries an object (hold), and where a presented offer waits.
  Vec3 carry_point(int hand) const;

  // Starts an action now, outside the timeline (an injected event: the dashboard's
  // "look away", "walk in", ...); the timeline's later actions still follow.
  void inject(const HumanAction& action, double t) { start_action(action, t); }

 private:
  void start_action(const HumanAction& action, double t);
  Vec3 hand_target(int hand, const HumanWorldView& world) const;
  void update_shoulders();
  void update_body();

  HumanSpec spec_;
  double floor_z_;
  std::size_t next_action_ = 0;
  HumanPoseState state_;
  Vec2 walk_target_{0, 0};
  double walk_speed_ = 0.0;
  bool walking_ = false;
  bool leaving_ = false;
  double target_yaw_ = 0.0;
  std::optional<double> yaw_after_walk_;  // a turn that came during a walk, done on arrival
  std::optional<LookTarget> gaze_target_;
  std::optional<double> gaze_yaw_;  // look_away
  std::array<LookTarget, 2> reach_target_{};
  std::array<std::string, 2> holding_{};
  std::array<double, 2> let_go_at_{-1, -1};
  std::array<double, 2> let_go_delay_{0.5, 0.5};
  std::array<Vec3, 2> shoulder_{};
  // Conditioned actions (`when`, `after_s`) and hands that wait to be presented to.
  double condition_since_ = -1.0;  // when the next action's condition began to hold
  std::array<bool, 2> presented_mode_{false, false};  // take/offer wait for the robot
  std::array<bool, 2> handing_{false, false};         // ... and the robot has presented
  Vec3 last_tcp_{0, 0, 0};
  bool have_tcp_ = false;
  Vec3 smoothed_tcp_{0, 0, 0};  // the tcp low-pass filtered (kTcpSpeedFilter)
  double tcp_speed_ = 1e9;      // m/s of the robot's tcp as a person sees it: tcp - smoothed, over the filter's time
  double tcp_still_since_ = -1.0;
  double state_time_ = 0.0;  // t of the current step
  bool condition_met(const HumanAction& action, const HumanWorldView& world) const;
  bool robot_presents(int hand, const HumanWorldView& world) const;
  struct Body;  // the human model, its posture and frames
  std::unique_ptr<Body> body_;
  std::vector<HandRequest> hold_requests_;
  std::vector<Hand> release_requests_;
};

}  // namespace heed::twin

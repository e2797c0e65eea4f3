// RunObserver: watches a running system through its topics and measures the run
// (SPEC §8, ARCHITECTURE.md's `heed run --json`): per task phase the activation rate
// of the dominant behaviour and of AVOID, the velocity attenuation mean(1 − α), the
// duration and the outcome; per run the activations per behaviour, the minimum
// human–robot separation, contacts, task and target switches, retries and task
// failures (each with its reason), and success against the
// scenario's `expect` block.
//
// It only reads topics (AttentionState, SpatialFacts, Event, ScenarioStatus), so the
// same observer measures an in-process run and a multi-process run over DDS.
//
// Determinism (a lock-step DDS run and an in-process run of one seed give the same
// report). The samples that arrive between two Clocks are buffered and
// handled at the next on_clock() in one canonical order: by writer (perception,
// planner, controller, twin, others), then by topic (Event, SpatialFacts,
// AttentionState, JointCommand, ScenarioStatus, JointState, WorldTruth), then in
// arrival order (which DDS keeps per writer and topic). DDS delivers each reader's
// samples in its own order and the in-process bus in publication order, so handling
// them as they arrive would not give the same figures. Once done() is true the
// observer freezes (later samples and Clocks change nothing), so a run stopped a step
// later reports the same. flush() handles what is buffered (a real-time run whose
// clock stopped).
//
// The observer is the judge of the controller: it shares no logic with it. With
// enable_safety() it checks the safety invariants over the run (and a violated one
// fails the run, whatever the expect block says):
//  - every contact between robot and human within ISO/TS 15066's power and force
//    limits (pfl_judge.hpp): each of the twin's true contacts (Bullet's contact points
//    between a body capsule and an arm link or the held object, WorldTruth's
//    `contacts`), handovers included, is judged by its body region's permissible
//    transient energy, and none may clamp (`contacts_pfl`, `pfl_max_ratio`); beside
//    them the touches outside the two handover cases of docs/handover.md are counted
//    (`contacts`, on the true capsules) and perception's c_dist(h, r) = 0
//    (perceived_contacts);
//  - the protective stop the controller's separation monitor demands (SPEC §7; its
//    verdict is published in AttentionState): while it is demanded, the commanded
//    end-effector speed (JointCommand, J(q)·q̇) must be 0 once the allowed stopping
//    time (one attention tick + the speed scale's longest stop from full speed) has
//    passed since the demand began, unless the arm moves away from every person;
//  - joint limits of the URDF (RobotModel): commanded positions and velocities, and
//    measured positions (JointState, 0.005 rad tolerance for the physics' motors);
// and it measures the reaction on ground truth (WorldTruth): from the sample where a
// human's true separation falls below the protective separation distance, computed
// with the judge's own implementation of ISO/TS 15066 (heed/eval/iso_ts_15066.hpp)
// from true quantities (without the sensor uncertainty Z_d, at the robot's current
// α_s), while the arm is commanded to move, to the first command with zero
// end-effector speed.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"

namespace heed::config {
class Config;
}

namespace heed::eval {

struct Expectations {
  std::vector<std::string> tasks;  // completed tasks in order, e.g. {"pick", "give"}
  bool any_order = false;          // tasks: each completed at least as often as listed, in any order
  std::optional<bool> success;     // false: the scenario is expected to fail
  std::optional<double> min_separation_m;
  std::optional<double> max_contacts;
  std::optional<double> max_task_switches;
  std::optional<double> max_ee_speed_near_human_mps;  // SPEC §8 figure (facts, c_dist < 1 m)
  std::optional<double> max_protective_stops;         // stop demands of the monitor
};

// The safety figures of a run (see the header comment); `checked` once enabled.
struct SafetyFigures {
  bool checked = false;
  bool ssm_enabled = true;
  double allowed_stop_s = 0;               // the allowance after a demand begins
  std::int64_t stop_demands = 0;           // rising edges of the recomputed demand
  std::int64_t protective_stop_events = 0; // the controller's own protective_stop events
  std::int64_t stop_violations = 0;        // commands with EE speed > 0 past the allowance, not moving away
  std::int64_t retreat_commands = 0;       // commands moving away during a demand (the retreat rule, allowed)
  double max_retreat_approach_mps = 0;     // the fastest the arm's own motion shrank the true separation in them
  double first_stop_violation_s = -1;
  double max_ee_speed_in_stop = 0;         // m/s, commanded, past the allowance
  double max_stop_latency_s = 0;           // demand begun → commanded EE speed 0 (longest)
  std::int64_t limit_violations = 0;
  std::string first_limit_violation;
  double max_position_excess_rad = 0;           // commanded, beyond [lower, upper]
  double max_velocity_excess_radps = 0;         // commanded, beyond the URDF velocity
  // The commanded motion against the limits the trajectories are generated with
  // (motion.*), from consecutive 1 kHz JointCommands (finite differences of the
  // commanded velocities; pairs across a stop or a gap in the stream are skipped):
  // ratios > 1 leave the limits, and one beyond 1 + motion.limit_tolerance (rounding)
  // fails the run.
  double max_joint_velocity_ratio = 0;      // |q̇| / (URDF velocity × motion.velocity_scale)
  double max_joint_acceleration_ratio = 0;  // |Δq̇/Δt| / motion.acceleration_max
  double max_joint_jerk_ratio = 0;          // |Δ²q̇/Δt²| / motion.jerk_max
  double max_ee_speed_ratio = 0;            // |J(q)·q̇| / motion.ee_speed_max
  std::int64_t motion_limit_violations = 0; // commands with a ratio beyond 1 (+ rounding)
  std::string first_motion_limit_violation;
  double max_stop_allowance_s = 0;          // the longest allowance a demand was given
  double max_measured_position_excess_rad = 0;  // JointState, beyond [lower, upper]
  double max_ee_speed_near_human = 0;           // m/s, facts, while c_dist(h, r) < 1 m
  // Ground truth (WorldTruth).
  double min_true_separation_m = 1e9;
  // ... leaving out a person while they hand an object over (their hand at the gripper,
  // docs/handover.md): how close the arm came to people otherwise.
  double min_true_separation_free_m = 1e9;
  std::int64_t crossings = 0;            // true separation fell below the true S_p while moving
  std::int64_t crossings_cleared = 0;    // ... and rose above it again before a stop
  std::vector<double> reactions_s;       // crossing → commanded EE speed 0
  std::vector<double> reaction_times_s;  // when each crossing happened
};

struct PhaseFigures {
  std::string task;  // "pick", "place", "give", "receive", "idle"
  std::string human, object;
  double start_s = 0;
  double duration_s = 0;
  std::int64_t ticks = 0;
  std::array<std::int64_t, msg::kBehaviourCount> activations{};
  double attenuation_sum = 0;
  std::string outcome = "running";  // done | switched | aborted | failed | running
  // Scenario figures (look-away-during-give, abrupt-hands):
  double tau_backoff_s = 0;   // τ lost moving back along the trajectory (α_s < 0), summed
  double alpha_min = 1.0;     // the executive's α (−1 backs off)
  int dominant_period_min = 1 << 30, dominant_period_max = -1;  // over its activations
  // The dominant's period at its activations, by the speed of the hand it targets
  // (facts; only while that hand is >= kHandFarM from the end effector, so that the
  // distance term of Eq. 16 is comparable): fast > kHandFastMps, still < kHandStillMps.
  double period_sum_hand_fast = 0, period_sum_hand_still = 0;
  std::int64_t samples_hand_fast = 0, samples_hand_still = 0;
  double last_tau = -1;
  // How often the dominant behaviour's target (human, hand) changed within the phase
  // (noisy-threshold: GIVE's hand must not flip under sensor noise).
  std::int64_t target_changes = 0;
  std::string last_target_human;
  int last_target_hand = -2;
};

class RunObserver final : public Node {
 public:
  RunObserver(transport::Transport& transport, std::string scenario, long seed, Expectations expect,
              double duration_limit_s);
  std::string_view name() const override { return "observer"; }
  void on_clock(const msg::Clock& clock) override;

  // The run can stop: every expected task completed (and 1 s passed to let the arm
  // settle), a task failed for good, or the duration limit passed.
  bool done() const;
  bool success() const;
  std::string failure() const;  // "" on success
  // The JSON object of `heed run --json`.
  std::string json() const;
  double now_s() const { return now_s_; }
  // Print every Event to stderr as it arrives (the run's log for a person).
  void set_print_events(bool on) { print_events_ = on; }
  // Check the safety invariants (reads JointCommand, JointState and WorldTruth too)
  // with the monitor's parameters and the robot model of `config`.
  void enable_safety(const config::Config& config);
  const SafetyFigures& safety() const { return safety_; }
  // Handles the samples buffered since the last Clock (see the header comment).
  void flush();
  ~RunObserver() override;

 private:
  void on_attention(const msg::AttentionState& s);
  void on_facts(const msg::SpatialFacts& f);
  void on_event(const msg::Event& e);

  std::string scenario_;
  long seed_;
  Expectations expect_;
  double duration_limit_s_;
  transport::Transport& transport_;
  // Before the readers, so that they are gone before it is.
  struct Safety;  // the monitor, the robot model, the ground-truth distance (pimpl)
  std::unique_ptr<Safety> checker_;
  SafetyFigures safety_;
  transport::Reader<msg::AttentionState> attention_;
  transport::Reader<msg::SpatialFacts> facts_;
  transport::Reader<msg::Event> events_;
  transport::Reader<msg::ScenarioStatus> status_;

  double now_s_ = 0;
  std::int64_t ticks_ = 0;
  std::array<std::int64_t, msg::kBehaviourCount> activations_{};
  std::vector<PhaseFigures> phases_;
  double min_separation_ = 1e9;
  bool in_contact_ = false;      // perceived (on_facts)
  double handing_until_s_ = -1;  // a handover's touch is not a contact until then (on_facts)
  // Contacts are counted on ground truth (on_truth, the true bodies against the arm)
  // when the safety checker runs; perception's c_dist(h, r) = 0 is counted beside them
  // as perceived_contacts_ (a tracker outlier can make one with the person 0.26 m away,
  // and the tracker can miss a real one). Without the checker the perceived count is
  // the count.
  std::int64_t contacts_ = 0;
  std::int64_t perceived_contacts_ = 0;
  std::vector<double> contact_times_s_;  // when each contact began, for replays
  // Contacts that began while the end effector moved (measured, >= 1 cm/s): the robot
  // moving into a person, as against a person moving into the robot at rest.
  std::int64_t contacts_ee_moving_ = 0;
  std::vector<double> contact_ee_speeds_mps_;  // the measured EE speed just before each contact
  // Of those, touches of the arm at rest (contact_began): a person moving into an arm
  // stopped or stopping. Reported, not judged: whether a contact fails the run is
  // ISO/TS 15066's verdict (failing_contacts()).
  std::int64_t touches_at_rest_ = 0;
  // The contacts that fail the run: with the safety checker, every true contact the
  // PFL judge (pfl_judge.hpp) finds clamping or beyond its body region's limit,
  // handovers included; without it, every perceived contact.
  std::int64_t failing_contacts() const;
  // People who were in WorldTruth and are no longer (they walked out), with when.
  std::vector<std::string> present_;
  std::vector<std::pair<std::string, double>> left_;
  std::int64_t task_switches_ = 0;
  std::int64_t target_switches_ = 0;  // the same task for another object, human or hand
  // What was tried again (the controller's plan_retry and task_retry events) and every
  // task failure with when it happened: a failure that a retry recovered from does not
  // fail the run; the expected tasks decide.
  struct Logged {
    double t_s;
    std::string kind, detail;
  };
  std::vector<Logged> retries_;
  std::vector<Logged> task_failures_;
  std::vector<std::string> completed_;  // task names in order of completion
  std::vector<std::string> completed_detail_;  // the task_done events' details ("give bob")
  msg::SpatialFacts last_facts_;
  void contact_began(double t, double ee_speed, bool at_rest);
  std::vector<std::string> failures_;
  double expected_done_at_ = -1;  // when the last expected task completed
  std::string twin_state_;
  bool print_events_ = false;

  void on_command(const msg::JointCommand& c);
  // The commanded motion against the motion limits (SafetyFigures::max_joint_*_ratio).
  void check_motion_limits(const msg::JointCommand& c, double ee_speed);
  void on_joints(const msg::JointState& j);
  void on_truth(const msg::WorldTruth& w);
  std::vector<std::string> safety_failures() const;
  // Buffered samples (see the header comment): canonical rank, arrival, handler.
  struct Pending {
    int rank;
    std::int64_t seq;
    std::function<void()> handle;
  };
  void defer(int rank, std::function<void()> handle);
  std::vector<Pending> pending_;
  std::int64_t pending_seq_ = 0;
  bool frozen_ = false;
  std::vector<msg::ObjectTruth> final_objects_;  // the last WorldTruth's objects
  std::vector<msg::Event> event_log_;              // every Event handled, in order
  transport::Reader<msg::JointCommand> commands_;
  transport::Reader<msg::JointState> joints_;
  transport::Reader<msg::WorldTruth> truth_;
};

}  // namespace heed::eval

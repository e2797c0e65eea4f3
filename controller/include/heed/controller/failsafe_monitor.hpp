// The controller's fail-safe: notices when perception, the twin or the planner goes
// silent and tells the controller to stop the arm.
//
// The separation monitor's protective distance assumes that a stop begins within its
// reaction time T_r (safety.ssm.reaction_time_s) of what it sensed, so a silence of
// an input it relies on must be noticed within T_r and the stop begun at once. Each
// input is therefore watched with a DDS DEADLINE of T_r less one physics step (the
// controller's next step begins the stop), the input deadline, and each process
// through the automatic LIVELINESS its writers offer (transport.liveliness_lease_s:
// a killed process is noticed within about one lease, well inside T_r):
//   perception  SpatialFacts: the input deadline, and the facts writer's liveliness
//               (all writers lost: perception is dead);
//   twin        JointState: the input deadline (the twin, or a robot driver, publishes
//               no Heartbeat: its data stream is its pulse);
//   planner     PlanResult's writer liveliness, and the planner's Heartbeat.
// A silent stream is one whose deadline was missed (or whose writers all lost
// liveliness) since its last sample. A node is also dead when the Heartbeat topic lost
// liveliness and that node has not beaten for failsafe.liveliness_grace_s since; or
// when it said "stopping"; or when its last beat is older than
// failsafe.heartbeat_timeout_s (a hung process: longer than the longest plan, since
// the planner does not beat while it plans). Heartbeat liveliness alone cannot say
// which writer died, hence the grace and the names; a node that beats again clears at
// once. An input deadline no longer than one period of its stream (T_r too short for
// perception.rate_hz) is refused at start-up: the silence could not be told from the
// stream's own gaps.
//
// The controller calls step() every Clock: while anything is silent, `stop` is true
// and the controller brings α_s to 0 through the trajectory executor's stop path
// (a controlled stop within motion.alpha_rate_max / alpha_accel_max) and holds its
// task; when everything is back it resumes. Each change is an Event (source
// "controller", kind "failsafe" at Warning when something goes silent,
// "failsafe_cleared" at Info when it is back), so the dashboard and `heed run` show
// it. A silent twin means no Clock, so that Event is published from the status
// callback itself.
//
// Degraded: short of silence, the monitor also says when the links are
// poor. It counts the DDS deadline misses of each watched stream, and the JointState
// samples it never saw (gaps in their stamps, one per physics step: lost on the
// network, or overwritten because this process lagged). Over each second of
// monotonic time, a window with a deadline miss or more than
// failsafe.degraded_loss_fraction of JointState unseen makes the controller degraded:
// an Event "degraded" (Warning) with the figures, e.g. "JointState 5.1 % unseen (51
// of 1000) in 1.0 s; deadline misses: perception 0, twin 0"; three clean windows in a
// row end it ("degraded_cleared", Info). Degraded alone never stops the arm.
//
// Only in real time: in lock-step mode (and before the first Clock) the monitor is
// passive, since stepped time has no deadlines and a node that waits at the barrier
// does not beat; the in-process transport has no deadlines either.
//
// Not thread-safe: runs in the controller's thread (the transport's callbacks do too).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>

#include "heed/core/messages.hpp"
#include "heed/core/transport.hpp"

namespace heed::config {
class Config;
}

namespace heed::controller {

enum class Watched : std::uint8_t { Perception = 0, Twin = 1, Planner = 2 };
inline constexpr int kWatchedCount = 3;
std::string_view to_string(Watched w);

struct FailsafeParameters {
  bool enabled = true;                  // failsafe.enabled
  // The DEADLINE of SpatialFacts and JointState: safety.ssm.reaction_time_s less one
  // clock.physics_step_s.
  double input_deadline_s = 0.099;
  double liveliness_grace_s = 0.25;     // failsafe.liveliness_grace_s
  double heartbeat_timeout_s = 4.0;     // failsafe.heartbeat_timeout_s
  double degraded_loss_fraction = 0.02; // failsafe.degraded_loss_fraction
  double physics_step_s = 0.001;        // clock.physics_step_s: JointState's period
  // Throws config::ConfigError when enabled and the input deadline is not longer than
  // one SpatialFacts period (1 / perception.rate_hz).
  static FailsafeParameters from_config(const config::Config& config);
};

// What the controller does this step.
struct FailsafeStep {
  bool stop = false;               // bring the arm to rest and hold the task
  bool resumed = false;            // everything came back this step
  double stopped_for_s = 0.0;      // simulated seconds the stop lasted (when resumed)
  bool planner_restarted = false;  // the planner came back as a new process (when resumed)
};

class FailsafeMonitor {
 public:
  // Seconds on a monotonic clock; the default is std::chrono::steady_clock.
  using MonotonicClock = std::function<double()>;

  FailsafeMonitor(transport::Transport& transport, FailsafeParameters parameters, MonotonicClock now = {});
  ~FailsafeMonitor();
  FailsafeMonitor(const FailsafeMonitor&) = delete;
  FailsafeMonitor& operator=(const FailsafeMonitor&) = delete;

  // Once per Clock, before the controller steps its executor.
  [[nodiscard]] FailsafeStep step(const msg::Clock& clock);

  bool stopped() const { return stopped_; }
  bool silent(Watched w) const { return silent_[static_cast<std::size_t>(w)]; }
  // Why the arm is stopped ("" when it is not), e.g. "planner silent (process gone)".
  const std::string& reason() const { return reason_; }
  std::int64_t stops() const { return stops_; }  // cumulative number of fail-safe stops
  // The link figures ("Degraded" above), cumulative since construction.
  bool degraded() const { return degraded_; }
  std::int64_t deadline_misses(Watched w) const { return deadline_misses_[static_cast<std::size_t>(w)]; }
  std::int64_t joint_states_seen() const { return joints_seen_; }
  std::int64_t joint_states_unseen() const { return joints_unseen_; }

  // What the readers deliver; public so that tests can script statuses.
  void on_status(Watched stream, const transport::ReaderStatus& status);  // SpatialFacts, JointState, PlanResult
  void on_sample(Watched stream);
  void on_joint_state(std::int64_t stamp_ns);  // counts gaps, then on_sample(Twin)
  void on_heartbeat(const msg::Heartbeat& heartbeat);
  void on_heartbeat_status(const transport::ReaderStatus& status);

 private:
  struct NodeBeat {
    std::int32_t pid = 0;
    double last_beat_s = 0.0;
    bool stopping = false;
  };
  void evaluate();  // recompute silences; publish the events of changes
  void set_silent(Watched w, bool silent, const std::string& why);
  void publish(msg::EventLevel level, const char* kind, const std::string& detail);
  void update_degraded();  // closes a one-second window, once a second (step())

  transport::Transport& transport_;
  FailsafeParameters parameters_;
  MonotonicClock now_;
  transport::Writer<msg::Event> events_;
  transport::Reader<msg::SpatialFacts> facts_;
  transport::Reader<msg::JointState> joints_;
  transport::Reader<msg::Heartbeat> heartbeats_;
  transport::Reader<msg::PlanResult> plans_;  // for the planner's writer liveliness only

  bool realtime_ = false;  // the last Clock was a real-time one
  bool paused_ = false;    // ... and said the scenario is paused (no facts then)
  std::int64_t stamp_ns_ = 0;
  std::array<bool, kWatchedCount> stream_missed_{};  // deadline missed since the last sample
  std::array<bool, kWatchedCount> silent_{};
  std::array<std::string, kWatchedCount> why_{};
  std::map<std::string, NodeBeat, std::less<>> nodes_;
  double liveliness_lost_at_s_ = -1.0;  // last Heartbeat liveliness loss, monotonic s
  bool stopped_ = false;
  double stopped_at_sim_s_ = 0.0;
  bool resumed_ = false;  // not yet reported by step()
  bool planner_restarted_ = false;
  std::string reason_;
  std::int64_t stops_ = 0;

  // Degraded: cumulative counts, and the current one-second window's.
  std::array<std::int64_t, kWatchedCount> deadline_misses_{};
  std::int64_t joints_seen_ = 0;
  std::int64_t joints_unseen_ = 0;
  std::int64_t last_joint_stamp_ns_ = -1;
  double window_start_s_ = -1.0;
  std::array<std::int64_t, kWatchedCount> window_misses_{};
  std::int64_t window_seen_ = 0;
  std::int64_t window_unseen_ = 0;
  bool degraded_ = false;
  int clean_windows_ = 0;
};

}  // namespace heed::controller

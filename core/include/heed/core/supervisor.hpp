// The supervisor of a cell of heed processes (what `heed run --processes` uses): it
// starts real child processes (posix_spawn, each in its own process group so that a
// terminal's Ctrl-C reaches only the supervisor's owner), forwards their output line
// by line with their name, restarts the ones that crash, and stops them all in a
// safe order.
//
// Restart policy:
//   - a process that dies by a signal, or exits with code 1 (a runtime failure), is
//     restarted after a back-off of backoff_s, doubled after each crash of that
//     process, at most 2^backoff_doublings times backoff_s (0.5, 1, 2, 4, 4, ... s
//     for 0.5 s and 3 doublings);
//   - a process other than the cell process that exits 0 is gone too (someone
//     stopped it) and is restarted; the cell process exiting 0 ends the run;
//   - any other exit code (2: bad arguments or configuration) is not restarted: it
//     would fail again; the cell is stopped and the run fails, naming the process;
//   - after max_restarts restarts of one process its next crash gives up loudly:
//     the cell is stopped and the run fails with the reason (max_restarts = 0: the
//     first crash stops everything);
//   - the cell process (the twin: the world and the clock) restarts the whole cell
//     when it crashes, as does any crash with restart_cell_on_any_crash (lock step:
//     the barrier's counts start again). The others are stopped when the restart is
//     due (so that their fail-safes act meanwhile) and every process is started
//     again in start order.
//
// Shutdown order: the reverse of the start order. Start the consumers first and the
// clock owner last, so that nothing it publishes at its first step is missed and it
// is stopped first, before the nodes that hold the arm. Each process gets SIGTERM,
// then SIGKILL after stop_grace.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "heed/core/status.hpp"

namespace heed::config {
class Config;
}  // namespace heed::config

namespace heed::supervisor {

struct Policy {
  int max_restarts = 3;       // supervisor.max_restarts: restarts of one process before giving up
  double backoff_s = 0.5;     // supervisor.backoff_s: the first back-off, s
  int backoff_doublings = 3;  // the back-off doubles at most this many times (8x)
  std::chrono::milliseconds stop_grace{3000};  // SIGTERM to SIGKILL
  std::string cell_process = "twin";  // its crash restarts the cell; its exit 0 ends the run
  bool restart_cell_on_any_crash = false;  // lock step: every crash restarts the cell

  // max_restarts and backoff_s from supervisor.*; the rest as above.
  static Policy from_config(const config::Config& config);
};

// The back-off before the next restart of a process that has been restarted
// `restarts_done` times: backoff_s * 2^min(restarts_done, backoff_doublings).
[[nodiscard]] double backoff_delay(const Policy& policy, int restarts_done);

// A wait status in words: "exited with code 3", "killed by signal 9 (Killed)".
[[nodiscard]] std::string describe_status(int status);

// Whether a death of process `name` with wait status `status` is worth a restart.
[[nodiscard]] bool restartable(const Policy& policy, const std::string& name, int status);

struct ProcessSpec {
  std::string name;  // "twin", "perception", ...: prefixes its output, names it in messages
  std::string exe;   // the executable's path
  std::vector<std::string> args;
};

// What supervise() found.
struct Step {
  enum class Kind {
    Running,  // nothing to act on, or a restart was scheduled or done
    Ended,    // the cell process exited 0: the run is over
    Failed,   // a process is not restartable or has crashed too often: reason says why
  };
  Kind kind = Kind::Running;
  bool cell_restarted = false;  // the cell process was started again (a new world)
  std::string reason;           // Failed: e.g. "perception exited with code 2"
  pid_t pid = -1;               // Ended, Failed: the process whose exit decided
  std::string status;           // Ended, Failed: its describe_status
};

class Supervisor {
 public:
  // A line a process wrote (stdout and stderr alike), without its newline.
  using OutputSink = std::function<void(const std::string& process, const std::string& line)>;
  // The supervisor's own messages (starts, crashes, restarts, giving up).
  using LogSink = std::function<void(const std::string& message)>;

  // Default sinks: "[name] line" and the messages on stderr.
  explicit Supervisor(Policy policy, LogSink log = {}, OutputSink output = {});
  ~Supervisor();  // stop_all()
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Starts the processes in this order. The error when one cannot be started (named,
  // and logged); those already started are stopped again.
  Status start(const std::vector<ProcessSpec>& plan);
  // Waits up to `timeout` for output and forwards what arrived.
  void pump(std::chrono::milliseconds timeout);
  // Does the restarts that are due, reaps exited processes and applies the policy.
  [[nodiscard]] Step supervise();
  // Stops every process still running, in the reverse of the start order.
  void stop_all();

  // Restarts per process (only those restarted at least once).
  const std::map<std::string, int>& restarts() const { return restarts_of_; }
  // The names of the processes sent SIGTERM, in the order they were sent it.
  const std::vector<std::string>& stop_order() const { return stop_order_; }
  // The pid of a running process by name, -1 if none runs.
  pid_t pid_of(const std::string& name) const;

 private:
  struct Child;
  void stop_one(Child& child);
  bool reap();
  Status respawn(Child& child);
  bool do_due_restarts(Step& step);
  bool handle_exit(Child& child, Step& step);
  void schedule_restart(Child& child);

  Policy policy_;
  LogSink log_;
  OutputSink output_;
  std::vector<Child> children_;
  std::map<std::string, int> restarts_of_;
  std::vector<std::string> stop_order_;
};

}  // namespace heed::supervisor

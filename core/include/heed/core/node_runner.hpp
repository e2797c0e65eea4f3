// NodeRunner: runs one heed::Node in its own process over a Transport (usually DDS).
//
// The runner owns the node's Clock reader, its Heartbeat writer and, in lock-step
// mode, its StepAck writer (node.hpp has the protocol):
//   real time: every Clock sample -> node.on_clock(clock);
//   lock-step: Clock k -> wait_for_totals (every announced sample received) ->
//              node.on_clock(clock) -> StepAck{k, cumulative per-topic counts}.
// Clocks are taken in order; a repeated or older step is ignored. The Heartbeat
// (node name, pid, state) is published at about heartbeat_hz with an automatic
// liveliness lease, so a reader notices a dead process within about one lease.
// SIGINT / SIGTERM (or request_stop()) end run(): the runner publishes the
// "stopping" heartbeat, calls node.on_shutdown(), and disposes its writers.
//
//   heed::transport::DdsTransport transport(options);
//   ControllerNode node(transport, config);        // creates its own readers/writers
//   heed::NodeRunner runner(transport, node, heed::node_runner_options(config, lockstep));
//   return runner.run();
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"

namespace heed::config {
class Config;
}

namespace heed {

struct NodeRunnerOptions {
  bool lockstep = false;
  double heartbeat_hz = 10.0;
  double liveliness_lease_s = 0.05;  // config transport.liveliness_lease_s
  // Lock-step: how long to wait for the samples a Clock announces before giving up.
  std::chrono::nanoseconds step_timeout = std::chrono::seconds(10);
  bool handle_signals = true;  // install SIGINT/SIGTERM handlers during run()
  // Stop after this long (0: run until stopped); for tests and benchmarks.
  std::chrono::nanoseconds max_runtime{0};
  // A second source of input beside the transport (heed-mirror following a ROS 2
  // robot): when both are set, run() blocks in wait_source(slice) instead of in the
  // transport, then delivers what the transport holds (reacting to its Clocks) and
  // calls poll_source(), so the source's samples meet the transport's latest.
  std::function<void(std::chrono::nanoseconds)> wait_source;
  std::function<void()> poll_source;
};

NodeRunnerOptions node_runner_options(const config::Config& config, bool lockstep);

class NodeRunner {
 public:
  NodeRunner(transport::Transport& transport, Node& node, NodeRunnerOptions options = {});
  ~NodeRunner();
  NodeRunner(const NodeRunner&) = delete;
  NodeRunner& operator=(const NodeRunner&) = delete;

  // Runs until stopped. 0 on a clean stop, 1 when a lock-step wait timed out (the
  // heartbeat then says "fault: ...").
  [[nodiscard]] int run();
  // Delivers what arrives within `timeout` and reacts to the Clocks among it; false
  // after a lock-step timeout. run() is this in a loop plus heartbeats and signals.
  [[nodiscard]] bool spin_once(std::chrono::nanoseconds timeout);
  // Async-signal-safe: run() returns soon after.
  void request_stop();
  // The last Clock step handed to the node (-1 before the first).
  std::int64_t last_step() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed

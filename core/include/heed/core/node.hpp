// A node: the logic of one heed process, written against heed::transport.
//
// TwinNode owns the clock; every other node (perception, planner, controller, web)
// derives from Node and reacts to Clock samples. The same node object runs in its
// own process over DDS (NodeRunner, node_runner.hpp) or beside the others in one
// process over the in-process transport (InprocSystem, inproc_system.hpp).
//
// Lock-step contract (deterministic mode). The clock owner, at step k:
//   1. waits until every registered node has acknowledged step k-1 (StepAck) and it
//      has received every sample those nodes wrote (StepAck.published_per_topic);
//   2. applies what it received, advances physics by one step, publishes its state;
//   3. publishes Clock{step = k, topic_totals = all samples written so far, per topic}.
// A node, on Clock k:
//   1. waits until it has received every sample of every topic it reads that
//      topic_totals announces (minus the ones it wrote itself);
//   2. calls on_clock(k), which may publish;
//   3. acknowledges with StepAck{k, its cumulative per-topic counts}.
// So at step k every node sees the twin's state of step k and every other node's
// output of step k-1, whether it runs over DDS or in process. In lock-step mode all
// topics are reliable and keep every sample, so none is lost.
//
// In real-time mode the clock owner paces to the wall clock and nobody waits.
#pragma once

#include <string_view>
#include <vector>

#include "heed/core/messages.hpp"

namespace heed {

class Node {
 public:
  virtual ~Node() = default;
  // Stable name ("perception", "controller", ...): the StepAck and Heartbeat name.
  virtual std::string_view name() const = 0;
  // Called for every Clock sample, after every sample that arrived before it has
  // been delivered to the node's readers.
  virtual void on_clock(const msg::Clock& clock) = 0;
  // Called once when the runner stops (Ctrl-C, end of scenario): leave the hardware
  // (or the twin) in a safe state.
  virtual void on_shutdown() {}
};

}  // namespace heed

namespace heed {

// The clock owner (the twin in simulation). InprocSystem and the twin's own process
// loop call advance() once per physics step.
class ClockSource {
 public:
  virtual ~ClockSource() = default;
  virtual std::string_view name() const = 0;
  // Applies everything delivered so far, advances the world by one physics step,
  // publishes its state and then Clock{step, topic_totals}. Returns that Clock.
  virtual msg::Clock advance(const std::vector<std::int64_t>& topic_totals) = 0;
  // True when the scenario has ended (success, failure or time limit).
  virtual bool finished() const = 0;
};

}  // namespace heed

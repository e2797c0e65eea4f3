// Lock-step support for the clock owner and for nodes (the protocol is in node.hpp).
//
// The clock owner (the twin) keeps a LockstepBarrier over its transport: it learns
// each registered node's StepAck and, before advancing to step k+1, waits until all
// of them acknowledged step k and every sample they announced has been delivered to
// its own readers. Nodes use wait_for_totals() before reacting to a Clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "heed/core/transport.hpp"

namespace heed::lockstep {

class LockstepBarrier {
 public:
  // `nodes`: the names whose StepAck the owner waits for each step.
  LockstepBarrier(transport::Transport& transport, std::vector<std::string> nodes);
  ~LockstepBarrier();

  // Polls the transport until every node has acknowledged `step` and every sample
  // announced by the acks has reached this transport's readers. False on timeout;
  // `missing()` then names the nodes that did not answer.
  [[nodiscard]] bool wait_for_step(std::int64_t step, std::chrono::nanoseconds timeout);
  // The topic totals to put into the next Clock: the nodes' acknowledged counts plus
  // this transport's own published counts.
  [[nodiscard]] std::vector<std::int64_t> totals() const;
  [[nodiscard]] std::vector<std::string> missing() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// For a node: polls `transport` until it has received every sample of the topics it
// reads that `clock.topic_totals` announces (less its own). False on timeout.
[[nodiscard]] bool wait_for_totals(transport::Transport& transport, const msg::Clock& clock,
                                   std::chrono::nanoseconds timeout);

// A node's acknowledgement of `step`: its per-topic published counts.
msg::StepAck make_ack(const transport::Transport& transport, std::int64_t step);

}  // namespace heed::lockstep

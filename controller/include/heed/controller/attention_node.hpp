// AttentionNode: the attentional system as a heed node.
//
// Subscribes SpatialFacts (keeps the latest) and Clock; every clock.attention_tick_s
// of Clock time (not wall time) it ticks the AttentionSystem with the latest facts
// and publishes msg::AttentionState. The first Clock ticks at once; afterwards a tick
// is due every tick period of Clock time, at most one per Clock sample (a jump in
// time skips ticks instead of bursting). A paused Clock does not tick. Before any
// facts arrive the system sees an empty scene.
//
// The controller process drives it through on_clock(); the trajectory layer in the
// same process reads `system().executive()` after each tick and registers as the
// system's StopListener to receive AVOID's stop inside the tick.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "heed/controller/attention_system.hpp"
#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"

namespace heed::controller {

class AttentionNode final : public Node {
 public:
  AttentionNode(transport::Transport& transport, AttentionSystem system, std::string name = "attention");
  // Reads the parameters from `config` (throws config::ConfigError if inconsistent).
  AttentionNode(transport::Transport& transport, const config::Config& config, std::string name = "attention");

  AttentionNode(const AttentionNode&) = delete;  // the reader's callback holds `this`
  AttentionNode& operator=(const AttentionNode&) = delete;

  std::string_view name() const override { return name_; }
  void on_clock(const msg::Clock& clock) override;

  // True if the last on_clock() ticked the system.
  bool ticked() const { return ticked_; }
  std::int64_t ticks() const { return ticks_; }
  AttentionSystem& system() { return system_; }
  const AttentionSystem& system() const { return system_; }
  const msg::SpatialFacts& latest_facts() const { return facts_; }

 private:
  std::string name_;
  AttentionSystem system_;
  std::int64_t tick_ns_;
  std::int64_t next_tick_ns_ = 0;
  bool started_ = false;
  bool ticked_ = false;
  std::int64_t ticks_ = 0;
  msg::SpatialFacts facts_;
  transport::Reader<msg::SpatialFacts> facts_reader_;
  transport::Writer<msg::AttentionState> state_writer_;
};

}  // namespace heed::controller

// AttentionNode: Clock-paced attention ticks over a heed transport.
#include "heed/controller/attention_node.hpp"

#include <cmath>
#include <utility>

#include "heed/core/config.hpp"

namespace heed::controller {

AttentionNode::AttentionNode(transport::Transport& transport, AttentionSystem system, std::string name)
    : name_(std::move(name)),
      system_(std::move(system)),
      tick_ns_(static_cast<std::int64_t>(std::llround(system_.params().tick_s * 1e9))) {
  facts_reader_ = transport.reader<msg::SpatialFacts>([this](const msg::SpatialFacts& facts) { facts_ = facts; });
  state_writer_ = transport.writer<msg::AttentionState>();
}

AttentionNode::AttentionNode(transport::Transport& transport, const config::Config& config, std::string name)
    : AttentionNode(transport, AttentionSystem::from_config(config), std::move(name)) {}

void AttentionNode::on_clock(const msg::Clock& clock) {
  ticked_ = false;
  if (clock.paused) return;
  if (!started_) {
    started_ = true;
    next_tick_ns_ = clock.stamp_ns;
  }
  if (clock.stamp_ns < next_tick_ns_) return;
  next_tick_ns_ += tick_ns_;
  if (next_tick_ns_ <= clock.stamp_ns) next_tick_ns_ = clock.stamp_ns + tick_ns_;  // skip, do not burst
  state_writer_.publish(system_.tick(facts_, clock.stamp_ns));
  ticked_ = true;
  ++ticks_;
}

}  // namespace heed::controller

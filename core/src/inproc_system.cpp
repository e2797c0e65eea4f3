// InprocSystem (inproc_system.hpp): deterministic stepping of a whole system.
#include "heed/core/inproc_system.hpp"

#include <algorithm>
#include <stdexcept>

namespace heed {

struct InprocSystem::Impl {
  std::shared_ptr<transport::Bus> bus = transport::make_bus();
  std::vector<std::unique_ptr<transport::InprocTransport>> owned;
  ClockSource* clock = nullptr;
  transport::Transport* clock_transport = nullptr;
  struct Member {
    Node* node;
    transport::Transport* transport;
  };
  std::vector<Member> nodes;
  bool shut_down = false;

  // Every distinct transport of the system.
  std::vector<const transport::Transport*> transports() const {
    std::vector<const transport::Transport*> all;
    auto add = [&](const transport::Transport* t) {
      if (t && std::find(all.begin(), all.end(), t) == all.end()) all.push_back(t);
    };
    for (const auto& t : owned) add(t.get());
    add(clock_transport);
    for (const auto& m : nodes) add(m.transport);
    return all;
  }
};

InprocSystem::InprocSystem() : impl_(std::make_unique<Impl>()) {}

// No shutdown() here: the nodes may already be gone (they are often declared after
// the system). Callers call shutdown() themselves.
InprocSystem::~InprocSystem() = default;

std::shared_ptr<transport::Bus> InprocSystem::bus() const { return impl_->bus; }

transport::InprocTransport& InprocSystem::make_transport(std::string name) {
  impl_->owned.push_back(std::make_unique<transport::InprocTransport>(impl_->bus, std::move(name)));
  return *impl_->owned.back();
}

transport::InprocTransport& InprocSystem::transport(std::string_view name) {
  for (const auto& t : impl_->owned)
    if (t->node_name() == name) return *t;
  throw std::out_of_range("InprocSystem: no transport named " + std::string(name));
}

void InprocSystem::set_clock(ClockSource& clock, transport::Transport& clock_transport) {
  impl_->clock = &clock;
  impl_->clock_transport = &clock_transport;
}

void InprocSystem::add_node(Node& node, transport::Transport& node_transport) {
  impl_->nodes.push_back({&node, &node_transport});
}

std::vector<std::int64_t> InprocSystem::totals() const {
  std::vector<std::int64_t> sum(transport::kTopicCount, 0);
  for (const auto* t : impl_->transports())
    for (int i = 0; i < transport::kTopicCount; ++i)
      sum[static_cast<std::size_t>(i)] += t->published_count(static_cast<transport::Topic>(i));
  return sum;
}

msg::Clock InprocSystem::step() {
  if (!impl_->clock) throw std::logic_error("InprocSystem::step: no clock owner (set_clock)");
  impl_->clock_transport->poll();
  const msg::Clock clock = impl_->clock->advance(totals());
  for (auto& m : impl_->nodes) m.transport->poll();
  for (auto& m : impl_->nodes) m.node->on_clock(clock);
  return clock;
}

std::int64_t InprocSystem::run(std::int64_t max_steps) {
  std::int64_t steps = 0;
  while (steps < max_steps && !(impl_->clock && impl_->clock->finished())) {
    step();
    ++steps;
  }
  return steps;
}

void InprocSystem::shutdown() {
  if (impl_->shut_down) return;
  impl_->shut_down = true;
  for (auto& m : impl_->nodes) m.node->on_shutdown();
}

}  // namespace heed

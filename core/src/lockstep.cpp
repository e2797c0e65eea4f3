// Lock-step barrier and per-node helpers (lockstep.hpp; the protocol is in node.hpp).
#include "heed/core/lockstep.hpp"

#include "heed/core/dds_transport.hpp"

#include <algorithm>
#include <map>
#include <optional>

namespace heed::lockstep {

namespace {
using Clock = std::chrono::steady_clock;

// True when `transport` has delivered every sample of the topics it reads that
// `totals` announces, less `own` (what it wrote itself; never delivered to itself).
bool has_received(const transport::Transport& transport, const std::vector<std::int64_t>& totals,
                  const std::vector<std::int64_t>* own) {
  const std::size_t n = std::min<std::size_t>(totals.size(), transport::kTopicCount);
  for (std::size_t i = 0; i < n; ++i) {
    const auto topic = static_cast<transport::Topic>(i);
    if (!transport.has_reader(topic)) continue;
    // Heartbeats are written on the wall clock (about 10 Hz, TRANSIENT_LOCAL), not in
    // a step: nothing in a step depends on them, and waiting for every one the acks
    // announced held each step over DDS until the last one arrived (100-250 ms a
    // step: 1.9 simulated seconds in 300 s).
    if (topic == transport::Topic::Heartbeat) continue;
    const std::int64_t mine = own && i < own->size() ? (*own)[i] : transport.published_count(topic);
    if (transport.delivered_count(topic) < totals[i] - mine) return false;
  }
  return true;
}

// Polls, then waits in slices, until `done()` or the deadline.
template <class Done>
bool poll_until(transport::Transport& transport, Clock::time_point deadline, Done&& done) {
  transport.poll();
  while (!done()) {
    const auto now = Clock::now();
    if (now >= deadline) return false;
    transport.wait(std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(20)));
  }
  return true;
}
}  // namespace

struct LockstepBarrier::Impl {
  transport::Transport& transport;
  std::vector<std::string> nodes;
  std::map<std::string, msg::StepAck> acks;  // latest ack per node
  transport::Reader<msg::StepAck> reader;
  std::int64_t waited_step = 0;  // the step of the last wait_for_step

  Impl(transport::Transport& t, std::vector<std::string> n) : transport(t), nodes(std::move(n)) {
    reader = transport.reader<msg::StepAck>([this](const msg::StepAck& ack) {
      auto it = acks.find(ack.node);
      if (it == acks.end() || it->second.step <= ack.step) acks[ack.node] = ack;
    });
  }

  bool acked(const std::string& node, std::int64_t step) const {
    const auto it = acks.find(node);
    return it != acks.end() && it->second.step >= step;
  }

  // The nodes' acknowledged counts, per topic.
  std::vector<std::int64_t> acked_counts() const {
    std::vector<std::int64_t> sum(transport::kTopicCount, 0);
    for (const auto& node : nodes) {
      const auto it = acks.find(node);
      if (it == acks.end()) continue;
      const auto& counts = it->second.published_per_topic;
      for (std::size_t i = 0; i < counts.size() && i < sum.size(); ++i) sum[i] += counts[i];
    }
    return sum;
  }
};

LockstepBarrier::LockstepBarrier(transport::Transport& transport, std::vector<std::string> nodes)
    : impl_(std::make_unique<Impl>(transport, std::move(nodes))) {}

LockstepBarrier::~LockstepBarrier() = default;

bool LockstepBarrier::wait_for_step(std::int64_t step, std::chrono::nanoseconds timeout) {
  impl_->waited_step = step;
  const auto deadline = Clock::now() + timeout;
  const std::vector<std::int64_t> none(transport::kTopicCount, 0);
  return poll_until(impl_->transport, deadline, [&] {
    for (const auto& node : impl_->nodes)
      if (!impl_->acked(node, step)) return false;
    // The acks announce only the nodes' samples: the owner's own are not delivered
    // back to it, so "own" is zero here.
    return has_received(impl_->transport, impl_->acked_counts(), &none);
  });
}

std::vector<std::int64_t> LockstepBarrier::totals() const {
  auto sum = impl_->acked_counts();
  for (std::size_t i = 0; i < sum.size(); ++i)
    sum[i] += impl_->transport.published_count(static_cast<transport::Topic>(i));
  return sum;
}

std::vector<std::string> LockstepBarrier::missing() const {
  std::vector<std::string> out;
  for (const auto& node : impl_->nodes)
    if (!impl_->acked(node, impl_->waited_step)) out.push_back(node);
  return out;
}

namespace {
// The topics a lock-step node's DDS readers hold back beyond the announced totals:
// the data that flows between nodes within a step. Not the protocol's own topics
// (Clock, StepAck), nor ones written asynchronously or from outside the barrier
// (Heartbeat, ScenarioControl, ScenarioStatus): a limit there could hold a sample
// nobody ever announces. Event is held back: the nodes write theirs within the step
// (an observer must not see a node's step-k events before Clock k+1, or the run's
// log would depend on timing); one from outside the barrier (the web process) only
// takes the place of an announced one, which then comes one step later.
bool held_back(transport::Topic topic) {
  using transport::Topic;
  switch (topic) {
    case Topic::Clock:
    case Topic::StepAck:
    case Topic::Heartbeat:
    case Topic::ScenarioControl:
    case Topic::ScenarioStatus:
    case Topic::Count: return false;
    default: return true;
  }
}
}  // namespace

bool wait_for_totals(transport::Transport& transport, const msg::Clock& clock,
                     std::chrono::nanoseconds timeout) {
  auto* dds = dynamic_cast<transport::DdsTransport*>(&transport);
  if (clock.topic_totals.empty()) {  // real time: nothing to wait for, nothing held
    if (dds) dds->clear_delivery_limits();
    return true;
  }
  if (dds) {
    std::vector<std::int64_t> limits(transport::kTopicCount, -1);
    for (int i = 0; i < transport::kTopicCount && static_cast<std::size_t>(i) < clock.topic_totals.size(); ++i) {
      const auto topic = static_cast<transport::Topic>(i);
      if (held_back(topic))
        limits[static_cast<std::size_t>(i)] =
            clock.topic_totals[static_cast<std::size_t>(i)] - transport.published_count(topic);
    }
    dds->set_delivery_limits(limits);
  }
  const auto deadline = Clock::now() + timeout;
  return poll_until(transport, deadline, [&] { return has_received(transport, clock.topic_totals, nullptr); });
}

msg::StepAck make_ack(const transport::Transport& transport, std::int64_t step) {
  msg::StepAck ack;
  ack.node = std::string(transport.node_name());
  ack.step = step;
  ack.published_per_topic.resize(transport::kTopicCount);
  for (int i = 0; i < transport::kTopicCount; ++i)
    ack.published_per_topic[static_cast<std::size_t>(i)] = transport.published_count(static_cast<transport::Topic>(i));
  return ack;
}

}  // namespace heed::lockstep

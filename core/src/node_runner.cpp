// NodeRunner (node_runner.hpp): one node in its own process, real time or lock-step.
#include "heed/core/node_runner.hpp"

#include <csignal>
#include <cstdio>
#include <deque>

#include <unistd.h>

#include "heed/core/config.hpp"
#include "heed/core/lockstep.hpp"

namespace heed {

namespace {
std::atomic<bool> g_signalled{false};
extern "C" void on_stop_signal(int) { g_signalled.store(true); }
}  // namespace

NodeRunnerOptions node_runner_options(const config::Config& config, bool lockstep) {
  NodeRunnerOptions o;
  o.lockstep = lockstep;
  o.liveliness_lease_s = config.number("transport.liveliness_lease_s");
  return o;
}

struct NodeRunner::Impl {
  transport::Transport& transport;
  Node& node;
  NodeRunnerOptions options;
  std::atomic<bool> stop{false};
  std::deque<msg::Clock> clocks;
  std::int64_t last_step = -1;
  std::int64_t last_stamp_ns = 0;
  transport::Reader<msg::Clock> clock_reader;
  transport::Writer<msg::Heartbeat> heartbeat;
  transport::Writer<msg::StepAck> acks;

  Impl(transport::Transport& t, Node& n, NodeRunnerOptions o) : transport(t), node(n), options(o) {
    clock_reader = transport.reader<msg::Clock>([this](const msg::Clock& c) { clocks.push_back(c); });
    transport::QosOverride lease;
    lease.liveliness_lease_s = options.liveliness_lease_s;
    heartbeat = transport.writer<msg::Heartbeat>(lease);
    if (options.lockstep) acks = transport.writer<msg::StepAck>();
  }

  void beat(const std::string& state) {
    msg::Heartbeat h;
    h.node = std::string(node.name());
    h.pid = static_cast<std::int32_t>(::getpid());
    h.stamp_ns = last_stamp_ns;
    h.state = state;
    heartbeat.publish(h);
  }

  bool react() {
    while (!clocks.empty()) {
      const msg::Clock clock = std::move(clocks.front());
      clocks.pop_front();
      if (clock.step <= last_step) continue;
      if (options.lockstep && !lockstep::wait_for_totals(transport, clock, options.step_timeout)) {
        std::fprintf(stderr, "heed %s: lock-step timeout at step %lld: announced samples missing\n",
                     std::string(node.name()).c_str(), static_cast<long long>(clock.step));
        return false;
      }
      last_step = clock.step;
      last_stamp_ns = clock.stamp_ns;
      node.on_clock(clock);
      if (options.lockstep) acks.publish(lockstep::make_ack(transport, clock.step));
    }
    return true;
  }
};

NodeRunner::NodeRunner(transport::Transport& transport, Node& node, NodeRunnerOptions options)
    : impl_(std::make_unique<Impl>(transport, node, options)) {}

NodeRunner::~NodeRunner() = default;

bool NodeRunner::spin_once(std::chrono::nanoseconds timeout) {
  const auto& o = impl_->options;
  if (o.wait_source && o.poll_source) {
    o.wait_source(timeout);
    impl_->transport.poll();
    const bool ok = impl_->react();
    o.poll_source();
    return ok;
  }
  impl_->transport.wait(timeout);
  return impl_->react();
}

void NodeRunner::request_stop() { impl_->stop.store(true); }

std::int64_t NodeRunner::last_step() const { return impl_->last_step; }

int NodeRunner::run() {
  using Clock = std::chrono::steady_clock;
  struct sigaction action {}, old_int{}, old_term{};
  if (impl_->options.handle_signals) {
    g_signalled.store(false);
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int);
    sigaction(SIGTERM, &action, &old_term);
  }
  const auto start = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / std::max(impl_->options.heartbeat_hz, 0.1)));
  auto next_beat = start;
  int result = 0;
  std::string state = "running";
  impl_->beat("starting");
  while (!impl_->stop.load() && !g_signalled.load()) {
    const auto now = Clock::now();
    if (impl_->options.max_runtime.count() > 0 && now - start >= impl_->options.max_runtime) break;
    if (now >= next_beat) {
      impl_->beat(state);
      next_beat = now + period;
    }
    const auto slice = std::min<Clock::duration>(next_beat - now, std::chrono::milliseconds(50));
    if (!spin_once(slice)) {
      result = 1;
      state = "fault: lock-step timeout after step " + std::to_string(impl_->last_step);
      impl_->beat(state);
      break;
    }
  }
  impl_->beat("stopping");
  impl_->node.on_shutdown();
  impl_->heartbeat.dispose();
  if (impl_->acks) impl_->acks.dispose();
  if (impl_->options.handle_signals) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  return result;
}

}  // namespace heed

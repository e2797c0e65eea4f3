// heed_dds_probe: the other process of the DDS transport tests and benchmark.
//
//   heed_dds_probe MODE DOMAIN [ARGS]
//     events N          publish Event stamps 1..N once a reader is matched
//     latch             publish two ScenarioStatus samples (TRANSIENT_LOCAL), stay up
//     alive LEASE_S     a Heartbeat writer with that liveliness lease, 10 Hz, stay up
//     deadline N PERIOD_MS [DEADLINE_S] N JointState samples every PERIOD_MS, then silence
//     lockstep-node     a lock-step node under NodeRunner (see dds_transport_test.cpp)
//     publish SECONDS   JointState at 1 kHz plus a heartbeat, for the network test
//     pong              answer every JointState with a JointCommand of the same stamp
//     pong-reliable     the same with every endpoint reliable (lock-step QoS)
//     pong-immediate    pong, answered from the receive thread (an immediate reader)
//     pong-plan         answer every PlanRequest with a PlanResult of the same id
//                       (reliable KEEP_LAST 1: ddsperf's reliable ping/pong QoS)
// Prints "ready" on stdout once its endpoints exist; exits on SIGTERM or when done.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <unistd.h>

#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"

using namespace heed;
using namespace std::chrono_literals;
using transport::DdsOptions;
using transport::DdsTransport;
using transport::Topic;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

void ready() {
  std::printf("ready\n");
  std::fflush(stdout);
}

template <class Pred> bool wait_until(DdsTransport& t, Pred pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end || g_stop) return false;
    t.wait(5ms);
  }
  return true;
}

void idle(DdsTransport& t, std::chrono::milliseconds at_most) {
  const auto end = std::chrono::steady_clock::now() + at_most;
  while (!g_stop && std::chrono::steady_clock::now() < end) t.wait(20ms);
}

// The lock-step node: on Clock k it checks that it has the twin's JointState of step
// k, then writes one Event and one JointCommand whose position[0] is the JointState
// stamp it saw (so the clock owner can check both directions).
class ProbeNode final : public Node {
 public:
  explicit ProbeNode(transport::Transport& t)
      : events_(t.writer<msg::Event>()), commands_(t.writer<msg::JointCommand>()),
        states_(t.reader<msg::JointState>([this](const msg::JointState& s) { last_state_ = s.stamp_ns; })) {}
  std::string_view name() const override { return "probe"; }
  void on_clock(const msg::Clock& clock) override {
    msg::Event e;
    e.stamp_ns = clock.step;
    e.source = "probe";
    events_.publish(e);
    msg::JointCommand c;
    c.stamp_ns = clock.step;
    c.position[0] = static_cast<double>(last_state_);
    commands_.publish(c);
  }

 private:
  transport::Writer<msg::Event> events_;
  transport::Writer<msg::JointCommand> commands_;
  transport::Reader<msg::JointState> states_;
  std::int64_t last_state_ = -1;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: heed_dds_probe MODE DOMAIN [ARGS]\n");
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  const std::string mode = argv[1];
  DdsOptions options;
  options.node_name = "probe";
  options.domain_id = std::atoi(argv[2]);
  // Lock-step endpoints are all reliable KEEP_ALL (the reliable pong of the benchmark).
  options.lockstep = mode == "lockstep-node" || mode == "pong-reliable";
  DdsTransport t(options);

  if (mode == "events") {
    const int n = argc > 3 ? std::atoi(argv[3]) : 100;
    auto w = t.writer<msg::Event>();
    ready();
    if (!wait_until(t, [&] { return t.matched_readers(Topic::Event) > 0; }, 10000ms)) return 3;
    for (int i = 1; i <= n; ++i) {
      msg::Event e;
      e.stamp_ns = i;
      e.source = "probe";
      e.kind = "test";
      e.detail = "sample " + std::to_string(i);
      w.publish(e);
    }
    // Stay until the reader has gone (it has everything then) or 10 s.
    wait_until(t, [&] { return t.matched_readers(Topic::Event) == 0; }, 10000ms);
    return 0;
  }
  if (mode == "latch") {
    auto w = t.writer<msg::ScenarioStatus>();
    msg::ScenarioStatus s;
    s.scenario = "first";
    s.last_command_id = 1;
    w.publish(s);
    s.scenario = "last";
    s.last_command_id = 2;
    w.publish(s);
    ready();
    idle(t, 20000ms);
    return 0;
  }
  if (mode == "alive") {
    transport::QosOverride q;
    q.liveliness_lease_s = argc > 3 ? std::atof(argv[3]) : 0.05;
    auto w = t.writer<msg::Heartbeat>(q);
    msg::Heartbeat h;
    h.node = "probe";
    h.pid = static_cast<std::int32_t>(::getpid());
    h.state = "running";
    w.publish(h);
    ready();
    // Like NodeRunner: a heartbeat every 100 ms; the lease in between is Cyclone's
    // automatic liveliness (and a write revives a writer whose lease lapsed).
    const auto end = std::chrono::steady_clock::now() + 30s;
    while (!g_stop && std::chrono::steady_clock::now() < end) {
      t.wait(100ms);
      w.publish(h);
    }
    return 0;
  }
  if (mode == "deadline") {
    const int n = argc > 3 ? std::atoi(argv[3]) : 20;
    const int period_ms = argc > 4 ? std::atoi(argv[4]) : 10;
    // A writer deadline only if asked: by default the writer offers one nominal period
    // (1 ms for JointState), which a reader's longer deadline must match.
    transport::QosOverride q;
    if (argc > 5 && std::atof(argv[5]) > 0) q.deadline_s = std::atof(argv[5]);
    auto w = t.writer<msg::JointState>(q);
    ready();
    if (!wait_until(t, [&] { return t.matched_readers(Topic::JointState) > 0; }, 10000ms)) return 3;
    for (int i = 1; i <= n && !g_stop; ++i) {
      msg::JointState s;
      s.stamp_ns = i;
      w.publish(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
    }
    idle(t, 20000ms);
    return 0;
  }
  if (mode == "lockstep-node") {
    ProbeNode node(t);
    NodeRunnerOptions o;
    o.lockstep = true;
    o.step_timeout = 10s;
    o.max_runtime = 60s;
    NodeRunner runner(t, node, o);
    // Discovery handshake before the first step: every endpoint matched.
    const bool matched = wait_until(
        t,
        [&] {
          return t.matched_readers(Topic::Event) > 0 && t.matched_readers(Topic::JointCommand) > 0 &&
                 t.matched_readers(Topic::StepAck) > 0 && t.matched_writers(Topic::Clock) > 0 &&
                 t.matched_writers(Topic::JointState) > 0;
        },
        10000ms);
    if (!matched) return 3;
    ready();
    return runner.run();
  }
  if (mode == "publish") {
    const double seconds = argc > 3 ? std::atof(argv[3]) : 3.0;
    auto w = t.writer<msg::JointState>();
    auto hb = t.writer<msg::Heartbeat>();
    int commands = 0;
    auto r = t.reader<msg::JointCommand>([&](const msg::JointCommand&) { ++commands; });
    ready();
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    std::int64_t i = 0;
    while (!g_stop && std::chrono::steady_clock::now() < end) {
      msg::JointState s;
      s.stamp_ns = ++i;
      w.publish(s);
      if (i % 100 == 0) hb.publish(msg::Heartbeat{"probe", static_cast<std::int32_t>(::getpid()), i, "running"});
      t.wait(1ms);
    }
    std::printf("published %lld, received %d\n", static_cast<long long>(i), commands);
    return 0;
  }
  if (mode == "pong" || mode == "pong-reliable") {
    auto w = t.writer<msg::JointCommand>();
    msg::JointCommand reply;
    auto r = t.reader<msg::JointState>([&](const msg::JointState& s) {
      reply.stamp_ns = s.stamp_ns;
      w.publish(reply);
    });
    ready();
    while (!g_stop) t.wait(100ms);
    return 0;
  }
  if (mode == "pong-immediate") {
    // The pong answered from Cyclone's receive thread (an immediate reader): the writer
    // is used only there.
    auto w = t.writer<msg::JointCommand>();
    msg::JointCommand reply;
    transport::QosOverride immediate;
    immediate.immediate = true;
    auto r = t.reader<msg::JointState>(
        [&](const msg::JointState& s) {
          reply.stamp_ns = s.stamp_ns;
          w.publish(reply);
        },
        {}, immediate);
    ready();
    while (!g_stop) t.wait(100ms);
    return 0;
  }
  if (mode == "pong-plan") {
    transport::QosOverride one;
    one.depth = 1;
    auto w = t.writer<msg::PlanResult>(one);
    msg::PlanResult reply;
    auto r = t.reader<msg::PlanRequest>(
        [&](const msg::PlanRequest& q) {
          reply.request_id = q.request_id;
          w.publish(reply);
        },
        {}, one);
    ready();
    while (!g_stop) t.wait(100ms);
    return 0;
  }
  std::fprintf(stderr, "heed_dds_probe: unknown mode %s\n", mode.c_str());
  return 2;
}

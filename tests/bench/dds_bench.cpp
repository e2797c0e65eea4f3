// One sample's round trip between two processes on loopback through heed's DDS
// transport (this process pings with JointState, heed_dds_probe pongs with a
// JointCommand of the same stamp), beside Cyclone's own `ddsperf ping` / `pong`
// measured in the same run with the same loopback configuration (CYCLONEDDS_URI
// pointing at deploy/dds/loopback.xml, set only for the ddsperf children).
//
//   bench_dds --benchmark_counters_tabular=true
//
// Counters: median_us and p99_us of the round trip (ddsperf: twice the median over
// its per-second reports, which give half the round trip). Best effort (JointState's
// own QoS; ddsperf -u) in three interleaved rounds; reliable once: ddsperf's default
// (reliable, keep-last 1) beside heed's reliable keep-last 1 (PlanRequest ->
// PlanResult) and heed's lock-step QoS (reliable KEEP_ALL). HeedImmediateBestEffort:
// both readers immediate, answered from the listener thread (ddsperf's listener mode).
// Goal: heed's median within 1.5x of ddsperf's.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"

extern char** environ;

namespace {

using namespace heed;
using SteadyClock = std::chrono::steady_clock;

struct Process {
  pid_t pid = -1;
  int out = -1;
  Process(std::vector<std::string> args, const std::vector<std::string>& extra_env = {}) {
    int fds[2];
    if (::pipe(fds) != 0) std::abort();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_strings;
    for (char** e = environ; *e; ++e)
      if (std::string_view(*e).substr(0, 15) != "CYCLONEDDS_URI=") env_strings.emplace_back(*e);
    env_strings.insert(env_strings.end(), extra_env.begin(), extra_env.end());
    std::vector<char*> env;
    for (auto& e : env_strings) env.push_back(e.data());
    env.push_back(nullptr);
    if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), env.data()) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    out = fds[0];
  }
  ~Process() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
    }
    ::close(out);
  }
  // Everything the process writes until it exits or `timeout`.
  std::string read_all(std::chrono::milliseconds timeout) {
    std::string text;
    const auto end = SteadyClock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - SteadyClock::now());
      if (left.count() <= 0) break;
      pollfd p{out, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::read(out, chunk, sizeof chunk);
      if (n <= 0) break;
      text.append(chunk, static_cast<std::size_t>(n));
    }
    return text;
  }
  bool wait_for(const std::string& word, std::chrono::milliseconds timeout) {
    std::string text;
    const auto end = SteadyClock::now() + timeout;
    while (text.find(word) == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - SteadyClock::now());
      if (left.count() <= 0) return false;
      pollfd p{out, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[256];
      const ssize_t n = ::read(out, chunk, sizeof chunk);
      if (n <= 0) return false;
      text.append(chunk, static_cast<std::size_t>(n));
    }
    return true;
  }
};

int bench_domain(int offset) { return 1 + static_cast<int>((::getpid() * 3 + offset) % 230); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  return v[i];
}

// A pong process in `mode` and this side's transport ("ping"), on a domain of their
// own; null (and the benchmark skipped with the reason) if the pong does not start.
struct PingPong {
  Process pong;
  transport::DdsTransport t;
  PingPong(const char* mode, int domain, bool lockstep)
      : pong({HEED_DDS_PROBE, mode, std::to_string(domain)}), t(ping_options(domain, lockstep)) {}
  static transport::DdsOptions ping_options(int domain, bool lockstep) {
    transport::DdsOptions o;
    o.node_name = "ping";
    o.domain_id = domain;
    o.lockstep = lockstep;
    return o;
  }
};

std::unique_ptr<PingPong> start_ping_pong(benchmark::State& state, const char* mode, int domain,
                                          bool lockstep = false) {
  auto p = std::make_unique<PingPong>(mode, domain, lockstep);
  if (!p->pong.wait_for("ready", std::chrono::seconds(10))) {
    state.SkipWithError("the pong process did not start");
    return nullptr;
  }
  return p;
}

void heed_round_trip(benchmark::State& state, bool reliable) {
  static int runs = 0;
  const auto cell = start_ping_pong(state, reliable ? "pong-reliable" : "pong", bench_domain(runs++), reliable);
  if (!cell) return;
  auto& t = cell->t;
  std::int64_t last_reply = -1;
  auto reader = t.reader<msg::JointCommand>([&](const msg::JointCommand& c) { last_reply = c.stamp_ns; });
  auto writer = t.writer<msg::JointState>();
  const auto matched_by = SteadyClock::now() + std::chrono::seconds(10);
  while ((t.matched_readers(transport::Topic::JointState) == 0 ||
          t.matched_writers(transport::Topic::JointCommand) == 0) &&
         SteadyClock::now() < matched_by)
    t.wait(std::chrono::milliseconds(5));
  // The pong's writer must also have matched our reader: ping until one reply comes.
  msg::JointState ping;
  ping.stamp_ns = 0;
  while (last_reply != 0 && SteadyClock::now() < matched_by) {
    writer.publish(ping);
    t.wait(std::chrono::milliseconds(20));
  }
  if (last_reply != 0) {
    state.SkipWithError("no pong");
    return;
  }
  std::vector<double> rtt_us;
  rtt_us.reserve(100000);
  std::int64_t stamp = 0;
  int lost = 0;
  for (auto _ : state) {
    ping.stamp_ns = ++stamp;
    const auto sent = SteadyClock::now();
    writer.publish(ping);
    while (last_reply != stamp) {
      t.wait(std::chrono::milliseconds(100));
      if (last_reply != stamp && SteadyClock::now() - sent > std::chrono::milliseconds(100)) {
        ++lost;  // best effort: a lost ping or pong; send the next one
        break;
      }
    }
    rtt_us.push_back(std::chrono::duration<double, std::micro>(SteadyClock::now() - sent).count());
  }
  state.counters["median_us"] = percentile(rtt_us, 0.5);
  state.counters["p99_us"] = percentile(rtt_us, 0.99);
  state.counters["lost"] = lost;
}

// Reliable KEEP_LAST 1 as ddsperf's ping/pong: PlanRequest -> PlanResult (reliable
// topics) with a depth override of 1, in real-time mode.
void heed_reliable_keep_last(benchmark::State& state) {
  static int runs = 0;
  const auto cell = start_ping_pong(state, "pong-plan", bench_domain(40 + runs++));
  if (!cell) return;
  auto& t = cell->t;
  transport::QosOverride one;
  one.depth = 1;
  std::int64_t last_reply = -1;
  auto reader = t.reader<msg::PlanResult>([&](const msg::PlanResult& r) { last_reply = r.request_id; }, {}, one);
  auto writer = t.writer<msg::PlanRequest>(one);
  msg::PlanRequest ping;
  const auto matched_by = SteadyClock::now() + std::chrono::seconds(10);
  while (last_reply != 0 && SteadyClock::now() < matched_by) {
    writer.publish(ping);
    t.wait(std::chrono::milliseconds(20));
  }
  if (last_reply != 0) {
    state.SkipWithError("no pong");
    return;
  }
  std::vector<double> rtt_us;
  rtt_us.reserve(100000);
  for (auto _ : state) {
    ++ping.request_id;
    const auto sent = SteadyClock::now();
    writer.publish(ping);
    while (last_reply != ping.request_id && SteadyClock::now() - sent < std::chrono::seconds(1))
      t.wait(std::chrono::milliseconds(100));
    rtt_us.push_back(std::chrono::duration<double, std::micro>(SteadyClock::now() - sent).count());
  }
  state.counters["median_us"] = percentile(rtt_us, 0.5);
  state.counters["p99_us"] = percentile(rtt_us, 0.99);
}

// The same best-effort round trip with both readers immediate (QosOverride::immediate:
// delivered from Cyclone's receive thread, as ddsperf's listener mode does): the pong
// answers from its listener and this side sends the next ping from its own, in chains
// of kChain round trips; the benchmark thread only starts a chain and waits for it.
void heed_round_trip_immediate(benchmark::State& state) {
  static int runs = 0;
  const auto cell = start_ping_pong(state, "pong-immediate", bench_domain(60 + runs++));
  if (!cell) return;
  auto& t = cell->t;
  constexpr int kChain = 1000;
  std::mutex m;
  std::condition_variable done;
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(kChain) * 64);
  std::int64_t expected = -1, chain_end = -1, answered = -1;
  SteadyClock::time_point sent{};
  auto kick = t.writer<msg::JointState>();   // used by the benchmark thread
  auto chain = t.writer<msg::JointState>();  // used by the listener only
  msg::JointState next;
  transport::QosOverride immediate;
  immediate.immediate = true;
  auto reader = t.reader<msg::JointCommand>(
      [&](const msg::JointCommand& c) {
        const auto now = SteadyClock::now();
        std::unique_lock lock(m);
        answered = c.stamp_ns;
        if (c.stamp_ns != expected) return;  // a late answer to a ping given up on
        if (expected > 0) rtt_us.push_back(std::chrono::duration<double, std::micro>(now - sent).count());
        if (expected > 0 && expected < chain_end) {
          next.stamp_ns = ++expected;
          sent = SteadyClock::now();
          lock.unlock();
          chain.publish(next);
          return;
        }
        lock.unlock();
        done.notify_one();
      },
      {}, immediate);
  // Discovery both ways: ping stamp 0 until the pong's answer comes.
  msg::JointState ping;
  const auto matched_by = SteadyClock::now() + std::chrono::seconds(10);
  {
    std::unique_lock lock(m);
    expected = 0;
    while (answered != 0 && SteadyClock::now() < matched_by) {
      lock.unlock();
      ping.stamp_ns = 0;
      kick.publish(ping);
      lock.lock();
      done.wait_for(lock, std::chrono::milliseconds(20), [&] { return answered == 0; });
    }
    if (answered != 0) {
      state.SkipWithError("no pong");
      return;
    }
  }
  std::int64_t stamp = 0;
  int lost = 0;
  for (auto _ : state) {
    std::unique_lock lock(m);
    chain_end = stamp + kChain;
    while (expected < chain_end || answered != chain_end) {
      expected = ++stamp;  // (re)start the chain: best effort may lose a ping or pong
      ping.stamp_ns = stamp;
      sent = SteadyClock::now();
      lock.unlock();
      kick.publish(ping);
      lock.lock();
      if (!done.wait_for(lock, std::chrono::milliseconds(200), [&] { return answered == chain_end; })) {
        ++lost;
        chain_end = stamp + kChain;  // a fresh chain from here
      }
    }
    stamp = chain_end;
  }
  std::lock_guard lock(m);
  expected = -1;
  state.counters["median_us"] = percentile(rtt_us, 0.5);
  state.counters["p99_us"] = percentile(rtt_us, 0.99);
  state.counters["round_trips"] = static_cast<double>(rtt_us.size());
  state.counters["lost"] = lost;
}

// Runs ddsperf ping/pong for `seconds` and returns the per-second ping reports'
// median of "50%" and of "99%" (first second skipped: discovery, warm-up). ddsperf
// reports half the round trip ((now - ping's source timestamp) / 2, ddsperf.c
// process_pong), so the counters double it: median_us and p99_us are round trips
// like heed's; half_median_us is what ddsperf prints.
void ddsperf_round_trip(benchmark::State& state, bool reliable, const char* trigger) {
  const std::string uri = "CYCLONEDDS_URI=file://" + (config::data_root() / "deploy/dds/loopback.xml").string();
  static int runs = 0;
  const int domain = bench_domain(20 + runs++);
  const int seconds = 3;
  std::vector<double> medians, p99s;
  for (auto _ : state) {
    auto args = [&](int duration, const char* mode) {
      std::vector<std::string> a{"/usr/bin/ddsperf"};
      if (!reliable) a.push_back("-u");
      a.insert(a.end(), {"-D", std::to_string(duration), "-i", std::to_string(domain), mode, trigger});
      return a;
    };
    const auto pong_args = args(seconds + 1, "pong");
    const auto ping_args = args(seconds, "ping");
    Process pong(pong_args, {uri});
    Process ping(ping_args, {uri});
    const std::string text = ping.read_all(std::chrono::seconds(seconds + 5));
    const std::regex line(R"(size \d+ mean [\d.]+us min [\d.]+us 50% ([\d.]+)us 90% [\d.]+us 99% ([\d.]+)us)");
    int n = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it, ++n) {
      if (n == 0) continue;
      medians.push_back(std::stod((*it)[1]));
      p99s.push_back(std::stod((*it)[2]));
    }
    if (medians.empty()) {
      state.SkipWithError(("ddsperf printed no round trips: " + text.substr(0, 300)).c_str());
      return;
    }
  }
  state.counters["median_us"] = 2 * percentile(medians, 0.5);
  state.counters["p99_us"] = 2 * percentile(p99s, 0.5);
  state.counters["half_median_us"] = percentile(medians, 0.5);
}

}  // namespace

// Rounds of (ddsperf waitset, heed, ddsperf listener) so that the machine's load,
// which varies, weighs on each the same. ddsperf's waitset mode is the like-for-like
// baseline: heed delivers in the caller's thread (transport.hpp), so a sample wakes
// that thread as ddsperf's waitset thread is woken. In listener mode ddsperf answers
// from Cyclone's receive thread: heed's immediate readers (QosOverride::immediate) do
// the same and are measured beside it.
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int round = 1; round <= 3; ++round) {
    const std::string r = "/round:" + std::to_string(round);
    benchmark::RegisterBenchmark(("DdsperfWaitsetBestEffort" + r).c_str(),
                                 [](benchmark::State& s) { ddsperf_round_trip(s, false, "waitset"); })
        ->Iterations(1)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("HeedBestEffort" + r).c_str(),
                                 [](benchmark::State& s) { heed_round_trip(s, false); })
        ->Iterations(20000)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("DdsperfListenerBestEffort" + r).c_str(),
                                 [](benchmark::State& s) { ddsperf_round_trip(s, false, "listener"); })
        ->Iterations(1)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("HeedImmediateBestEffort" + r).c_str(),
                                 [](benchmark::State& s) { heed_round_trip_immediate(s); })
        ->Iterations(20)->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("DdsperfWaitsetReliable", [](benchmark::State& s) { ddsperf_round_trip(s, true, "waitset"); })
      ->Iterations(1)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("HeedReliableKeepLast1", [](benchmark::State& s) { heed_reliable_keep_last(s); })
      ->Iterations(20000)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("HeedReliableLockstepQos", [](benchmark::State& s) { heed_round_trip(s, true); })
      ->Iterations(20000)->Unit(benchmark::kMicrosecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// The Cyclone DDS transport between real processes: samples cross, TRANSIENT_LOCAL
// late joiners, liveliness of a killed writer (measured), deadlines, the lock-step
// barrier, and that nothing leaves the loopback interface. The other process is
// heed_dds_probe (dds_probe.cpp). Every test uses its own DDS domain, derived from
// the process id, so tests running in parallel do not meet.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <fcntl.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "heed/core/dds_transport.hpp"
#include "heed/core/lockstep.hpp"

extern char** environ;

using namespace heed;
using namespace std::chrono_literals;
using transport::DdsOptions;
using transport::DdsTransport;
using transport::Topic;
using SteadyClock = std::chrono::steady_clock;

namespace {

int fresh_domain() {
  static int counter = 0;
  return 1 + static_cast<int>((static_cast<long>(::getpid()) * 7 + counter++) % 230);
}

DdsOptions options_for(int domain, std::string name = "test") {
  DdsOptions o;
  o.node_name = std::move(name);
  o.domain_id = domain;
  return o;
}

// A child process with its stdout on a pipe; killed (SIGKILL) if still running at
// destruction.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    out_ = fds[0];
    if (rc != 0) throw std::runtime_error("posix_spawn " + args[0] + " failed");
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    ::close(out_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }

  // Reads stdout until a line equal to `line` or the timeout.
  bool wait_for_line(const std::string& line, std::chrono::milliseconds timeout) {
    const auto end = SteadyClock::now() + timeout;
    for (;;) {
      for (auto pos = buffer_.find('\n'); pos != std::string::npos; pos = buffer_.find('\n')) {
        const std::string got = buffer_.substr(0, pos);
        buffer_.erase(0, pos + 1);
        if (got == line) return true;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - SteadyClock::now());
      if (left.count() <= 0) return false;
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[256];
      const ssize_t n = ::read(out_, chunk, sizeof chunk);
      if (n <= 0) return false;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  void signal(int sig) const { ::kill(pid_, sig); }
  // The exit code, or -signal; -1000 on timeout.
  int wait(std::chrono::milliseconds timeout) {
    const auto end = SteadyClock::now() + timeout;
    while (SteadyClock::now() < end) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      std::this_thread::sleep_for(5ms);
    }
    return -1000;
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  bool reaped_ = false;
  std::string buffer_;
};

Child probe(const std::string& mode, int domain, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{HEED_DDS_PROBE, mode, std::to_string(domain)};
  args.insert(args.end(), extra.begin(), extra.end());
  return Child(std::move(args));
}

template <class Pred> bool spin_until(DdsTransport& t, Pred pred, std::chrono::milliseconds timeout) {
  const auto end = SteadyClock::now() + timeout;
  while (!pred()) {
    if (SteadyClock::now() > end) return false;
    t.wait(2ms);
  }
  return true;
}

}  // namespace

TEST(DdsTransport, ComplexSamplesSurviveTheRoundTripBetweenTwoParticipants) {
  const int domain = fresh_domain();
  DdsTransport a(options_for(domain, "a")), b(options_for(domain, "b"));
  std::vector<msg::WorldTruth> seen;
  auto reader = b.reader<msg::WorldTruth>([&](const msg::WorldTruth& w) { seen.push_back(w); });
  auto writer = a.writer<msg::WorldTruth>(transport::QosOverride{});
  ASSERT_TRUE(spin_until(a, [&] { return a.matched_readers(Topic::WorldTruth) > 0; }, 5000ms));
  msg::WorldTruth w;
  w.stamp_ns = 123456789;
  w.scenario = "pick-and-give";
  msg::HumanTruth h;
  h.id = "alice";
  h.pelvis.position = {1, 2, 3};
  h.hands[1] = {0.5, 0.25, 1.125};
  h.hand_holding = {"", "cup"};
  h.joints = {{"head", {0, 0, 1.7}}, {"neck", {0, 0, 1.5}}};
  w.humans = {h, h};
  w.humans[1].id = "bob";
  msg::ObjectTruth o;
  o.id = "cup";
  o.shape = msg::ObjectShape::Cylinder;
  o.holder = "alice/right";
  w.objects = {o};
  w.fixtures = {{"table", "table", {}, {1, 0.8, 0.75}}};
  w.robot_links = std::vector<msg::Pose>(8);
  w.robot_links[7].orientation = {0, 0, 0.7071, 0.7071};
  // Best effort: publish until one arrives.
  ASSERT_TRUE(spin_until(b, [&] {
    writer.publish(w);
    return !seen.empty();
  }, 5000ms));
  const auto& got = seen.front();
  EXPECT_EQ(got.stamp_ns, w.stamp_ns);
  EXPECT_EQ(got.scenario, "pick-and-give");
  ASSERT_EQ(got.humans.size(), 2u);
  EXPECT_EQ(got.humans[1].id, "bob");
  EXPECT_EQ(got.humans[0].hands[1], h.hands[1]);
  EXPECT_EQ(got.humans[0].hand_holding[1], "cup");
  ASSERT_EQ(got.humans[0].joints.size(), 2u);
  EXPECT_EQ(got.humans[0].joints[0].name, "head");
  EXPECT_EQ(got.humans[0].joints[0].position[2], 1.7);
  ASSERT_EQ(got.objects.size(), 1u);
  EXPECT_EQ(got.objects[0].shape, msg::ObjectShape::Cylinder);
  EXPECT_EQ(got.objects[0].holder, "alice/right");
  EXPECT_EQ(got.fixtures[0].size[2], 0.75);
  ASSERT_EQ(got.robot_links.size(), 8u);
  EXPECT_EQ(got.robot_links[7].orientation[3], 0.7071);
}

TEST(DdsTransport, PlanResultWithTrajectoryRoundTrips) {
  const int domain = fresh_domain();
  DdsTransport a(options_for(domain, "a")), b(options_for(domain, "b"));
  std::vector<msg::PlanResult> seen;
  auto reader = b.reader<msg::PlanResult>([&](const msg::PlanResult& r) { seen.push_back(r); });
  auto writer = a.writer<msg::PlanResult>();
  ASSERT_TRUE(spin_until(a, [&] { return a.matched_readers(Topic::PlanResult) > 0; }, 5000ms));
  msg::PlanResult r;
  r.request_id = 7;
  r.status = msg::PlanStatus::Timeout;
  r.reason = "took too long";
  r.path = {msg::ArmVector{1, 2, 3, 4, 5, 6, 7}, msg::ArmVector{}};
  r.trajectory.resize(300);
  for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
    r.trajectory[i].time = 0.01 * static_cast<double>(i);
    r.trajectory[i].acceleration[6] = -static_cast<double>(i);
  }
  writer.publish(r);
  ASSERT_TRUE(spin_until(b, [&] { return !seen.empty(); }, 5000ms));
  EXPECT_EQ(seen[0].status, msg::PlanStatus::Timeout);
  EXPECT_EQ(seen[0].reason, "took too long");
  EXPECT_EQ(seen[0].path[0][6], 7.0);
  ASSERT_EQ(seen[0].trajectory.size(), 300u);
  EXPECT_EQ(seen[0].trajectory[299].acceleration[6], -299.0);
}

TEST(DdsTransport, OwnSamplesAreNotDeliveredBackToTheSameTransport) {
  const int domain = fresh_domain();
  DdsTransport a(options_for(domain, "a")), b(options_for(domain, "b"));
  int own = 0, other = 0;
  auto ra = a.reader<msg::Event>([&](const msg::Event&) { ++own; });
  auto rb = b.reader<msg::Event>([&](const msg::Event&) { ++other; });
  auto w = a.writer<msg::Event>();
  ASSERT_TRUE(spin_until(a, [&] { return a.matched_readers(Topic::Event) > 0; }, 5000ms));
  for (int i = 0; i < 5; ++i) w.publish(msg::Event{});
  ASSERT_TRUE(spin_until(b, [&] { return other == 5; }, 5000ms));
  a.poll();
  EXPECT_EQ(own, 0);
  EXPECT_EQ(a.published_count(Topic::Event), 5);
  EXPECT_EQ(b.delivered_count(Topic::Event), 5);
  EXPECT_EQ(a.delivered_count(Topic::Event), 0);
}

TEST(DdsTransport, UnreadableConfigurationFailsNamingTheFile) {
  auto o = options_for(fresh_domain());
  o.config_file = "/nonexistent/heed-dds.xml";
  try {
    DdsTransport t(o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/heed-dds.xml"), std::string::npos) << e.what();
  }
}

TEST(DdsTransport, AppliesTheLoopbackConfigurationByDefault) {
  DdsTransport t(options_for(fresh_domain()));
  EXPECT_EQ(t.applied_config().filename(), "loopback.xml");
  EXPECT_TRUE(std::filesystem::exists(t.applied_config()));
}

TEST(DdsTransport, SamplesCrossTwoProcessesInOrder) {
  const int domain = fresh_domain();
  DdsTransport t(options_for(domain));
  std::vector<msg::Event> seen;
  auto reader = t.reader<msg::Event>([&](const msg::Event& e) { seen.push_back(e); });
  auto child = probe("events", domain, {"500"});
  ASSERT_TRUE(child.wait_for_line("ready", 10000ms));
  ASSERT_TRUE(spin_until(t, [&] { return seen.size() >= 500; }, 10000ms)) << "got " << seen.size();
  for (std::size_t i = 0; i < seen.size(); ++i) {
    ASSERT_EQ(seen[i].stamp_ns, static_cast<std::int64_t>(i + 1));
    ASSERT_EQ(seen[i].detail, "sample " + std::to_string(i + 1));
  }
  EXPECT_EQ(seen.front().source, "probe");
  EXPECT_EQ(t.delivered_count(Topic::Event), 500);
  reader = {};  // the probe exits once its reader is gone
  EXPECT_EQ(child.wait(10000ms), 0);
}

TEST(DdsTransport, TransientLocalLateJoinerGetsTheLastSample) {
  const int domain = fresh_domain();
  auto child = probe("latch", domain);
  ASSERT_TRUE(child.wait_for_line("ready", 10000ms));
  DdsTransport t(options_for(domain));
  std::vector<msg::ScenarioStatus> seen;
  auto reader = t.reader<msg::ScenarioStatus>([&](const msg::ScenarioStatus& s) { seen.push_back(s); });
  ASSERT_TRUE(spin_until(t, [&] { return !seen.empty(); }, 10000ms));
  t.wait(200ms);  // nothing more should come
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].scenario, "last");
  EXPECT_EQ(seen[0].last_command_id, 2);
}

TEST(DdsTransport, KilledWriterIsNoticedThroughLivelinessWithinBoundedTime) {
  const int domain = fresh_domain();
  constexpr double kLease = 0.05;
  DdsTransport t(options_for(domain));
  std::vector<transport::ReaderStatus> statuses;
  int beats = 0;
  int spurious_losses = 0;
  bool killed = false;
  SteadyClock::time_point lost_at{};
  auto reader = t.reader<msg::Heartbeat>([&](const msg::Heartbeat&) { ++beats; },
                                         [&](const transport::ReaderStatus& s) {
                                           if (s.kind == transport::StatusKind::LivelinessLost) {
                                             if (!killed) ++spurious_losses;
                                             else if (lost_at == SteadyClock::time_point{})
                                               lost_at = SteadyClock::now();
                                           }
                                           statuses.push_back(s);
                                         });
  auto child = probe("alive", domain, {std::to_string(kLease)});
  ASSERT_TRUE(child.wait_for_line("ready", 10000ms));
  ASSERT_TRUE(spin_until(t, [&] { return beats > 0 && reader.alive_writers() == 1; }, 10000ms));
  // Alive for several leases while the process runs. On a starved machine a 50 ms
  // lease can lapse and come back (printed, not failed); it must be alive at the end.
  t.wait(300ms);
  ASSERT_TRUE(spin_until(t, [&] { return reader.alive_writers() == 1; }, 2000ms));
  if (spurious_losses > 0)
    std::printf("liveliness: %d lapse(s) of the 50 ms lease while the writer was alive (CPU starvation)\n",
                spurious_losses);
  t.poll();  // nothing pending from before the kill
  ASSERT_EQ(reader.alive_writers(), 1);
  statuses.clear();
  const auto killed_at = SteadyClock::now();
  killed = true;
  child.signal(SIGKILL);
  ASSERT_TRUE(spin_until(t, [&] { return lost_at != SteadyClock::time_point{}; }, 5000ms));
  const double noticed_ms = std::chrono::duration<double, std::milli>(lost_at - killed_at).count();
  std::printf("liveliness: SIGKILL noticed after %.1f ms (lease %.0f ms)\n", noticed_ms, kLease * 1000);
  RecordProperty("noticed_ms", std::to_string(noticed_ms));
  EXPECT_LT(noticed_ms, 500.0);
  EXPECT_EQ(reader.alive_writers(), 0);
  const auto lost = std::find_if(statuses.begin(), statuses.end(), [](const auto& s) {
    return s.kind == transport::StatusKind::LivelinessLost;
  });
  ASSERT_NE(lost, statuses.end());
  EXPECT_EQ(lost->topic, Topic::Heartbeat);
  EXPECT_EQ(lost->alive_writers, 0);
  EXPECT_GE(lost->total_count, 1);
}

TEST(DdsTransport, DeadlineMissedIsReportedWhenTheWriterFallsSilent) {
  const int domain = fresh_domain();
  DdsTransport t(options_for(domain));
  transport::QosOverride q;
  q.deadline_s = 0.2;  // far above the writer's 10 ms period, even on a loaded machine
  constexpr int kSent = 20;
  int samples = 0;
  std::int64_t last_stamp = 0;
  SteadyClock::time_point last_sample_at{};
  // Samples that arrived after a missed deadline had been reported: a 10 ms writer
  // must never miss a 200 ms deadline while it is still writing.
  int samples_after_a_miss = 0;
  SteadyClock::time_point first_miss_at{};
  std::int64_t missed_total = 0;
  auto reader = t.reader<msg::JointState>(
      [&](const msg::JointState& s) {
        ++samples;
        last_stamp = s.stamp_ns;
        last_sample_at = SteadyClock::now();
        if (missed_total > 0) ++samples_after_a_miss;
      },
      [&](const transport::ReaderStatus& s) {
        if (s.kind != transport::StatusKind::DeadlineMissed) return;
        if (missed_total == 0) first_miss_at = SteadyClock::now();
        missed_total = s.total_count;
      },
      q);
  // The writer names no deadline: it offers JointState's nominal period, which
  // matches the reader's 200 ms (a writer offering none would not match at all).
  auto child = probe("deadline", domain, {std::to_string(kSent), "10"});
  ASSERT_TRUE(child.wait_for_line("ready", 10000ms));
  // JointState is best effort: a sample may be lost (the first ones while discovery
  // completes on the reader's side), so the end of the stream is the last stamp or a
  // silence far longer than the writer's period.
  ASSERT_TRUE(spin_until(t, [&] {
    return last_stamp == kSent ||
           (samples > 0 && SteadyClock::now() - last_sample_at > 1000ms);
  }, 20000ms)) << samples;
  EXPECT_GE(samples, kSent / 2) << "most samples arrive on loopback";
  ASSERT_TRUE(spin_until(t, [&] { return missed_total > 0; }, 2000ms));
  const double after_ms = std::chrono::duration<double, std::milli>(first_miss_at - last_sample_at).count();
  std::printf("deadline: %d of %d samples, missed reported %.1f ms after the last sample (deadline 200 ms)\n",
              samples, kSent, after_ms);
  EXPECT_GT(after_ms, 0.0);
  EXPECT_LT(after_ms, 1500.0);
  EXPECT_EQ(samples_after_a_miss, 0) << "a 10 ms writer missed a 200 ms deadline";
}

TEST(DdsTransport, LockStepBarrierAcrossTwoProcessesLosesNothing) {
  const int domain = fresh_domain();
  auto o = options_for(domain, "twin");
  o.lockstep = true;
  DdsTransport t(o);
  lockstep::LockstepBarrier barrier(t, {"probe"});
  auto clock_writer = t.writer<msg::Clock>();
  auto state_writer = t.writer<msg::JointState>();
  std::vector<std::int64_t> events, commands, echoed;
  auto er = t.reader<msg::Event>([&](const msg::Event& e) { events.push_back(e.stamp_ns); });
  auto cr = t.reader<msg::JointCommand>([&](const msg::JointCommand& c) {
    commands.push_back(c.stamp_ns);
    echoed.push_back(static_cast<std::int64_t>(c.position[0]));
  });
  auto child = probe("lockstep-node", domain);
  ASSERT_TRUE(spin_until(t, [&] {
    return t.matched_readers(Topic::Clock) > 0 && t.matched_readers(Topic::JointState) > 0 &&
           t.matched_writers(Topic::StepAck) > 0 && t.matched_writers(Topic::Event) > 0 &&
           t.matched_writers(Topic::JointCommand) > 0;
  }, 10000ms));
  ASSERT_TRUE(child.wait_for_line("ready", 10000ms));
  constexpr int kSteps = 300;
  const auto start = SteadyClock::now();
  for (int k = 1; k <= kSteps; ++k) {
    if (k > 1) {
      ASSERT_TRUE(barrier.wait_for_step(k - 1, 5s)) << "step " << k - 1;
      // The node's output of step k-1 is here, all of it.
      ASSERT_EQ(static_cast<int>(events.size()), k - 1);
      ASSERT_EQ(static_cast<int>(commands.size()), k - 1);
      ASSERT_EQ(echoed.back(), k - 1) << "the node reacted to Clock k-1 without the twin's state k-1";
    }
    msg::JointState s;
    s.stamp_ns = k;
    state_writer.publish(s);
    msg::Clock c;
    c.step = k;
    c.stamp_ns = k * 1000000;
    c.mode = msg::ClockMode::LockStep;
    c.topic_totals = barrier.totals();
    clock_writer.publish(c);
  }
  ASSERT_TRUE(barrier.wait_for_step(kSteps, 5s));
  const double per_step_us =
      std::chrono::duration<double, std::micro>(SteadyClock::now() - start).count() / kSteps;
  std::printf("lock-step over DDS: %d steps, %.0f us per step\n", kSteps, per_step_us);
  EXPECT_TRUE(barrier.missing().empty());
  EXPECT_EQ(t.delivered_count(Topic::Event), kSteps);
  EXPECT_EQ(t.delivered_count(Topic::JointCommand), kSteps);
  for (int k = 1; k <= kSteps; ++k) {
    ASSERT_EQ(events[static_cast<std::size_t>(k - 1)], k);
    ASSERT_EQ(echoed[static_cast<std::size_t>(k - 1)], k);
  }
  const auto totals = barrier.totals();
  EXPECT_EQ(totals[static_cast<std::size_t>(Topic::Event)], kSteps);
  EXPECT_EQ(totals[static_cast<std::size_t>(Topic::JointState)], kSteps);
  EXPECT_EQ(totals[static_cast<std::size_t>(Topic::Clock)], kSteps);
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(5000ms), 0) << "the node runner did not stop cleanly on SIGTERM";
}

TEST(DdsTransport, LockStepNodeSeesExactlyTheAnnouncedSamplesAndGetsTheRestLater) {
  // Another node's output of step k must not reach a node reacting to Clock k even
  // when it arrives early: the reader holds it until a Clock announces it.
  const int domain = fresh_domain();
  auto o = options_for(domain, "node");
  o.lockstep = true;
  DdsTransport node(o);
  auto other_options = options_for(domain, "other");
  other_options.lockstep = true;
  DdsTransport other(other_options);
  std::vector<std::int64_t> seen;
  auto reader = node.reader<msg::JointCommand>([&](const msg::JointCommand& c) { seen.push_back(c.stamp_ns); });
  auto writer = other.writer<msg::JointCommand>();
  ASSERT_TRUE(spin_until(other, [&] { return other.matched_readers(Topic::JointCommand) > 0; }, 5000ms));
  for (int i = 1; i <= 5; ++i) {
    msg::JointCommand c;
    c.stamp_ns = i;
    writer.publish(c);
  }
  std::this_thread::sleep_for(100ms);  // all five have arrived in the node's reader cache
  msg::Clock clock;
  clock.step = 1;
  clock.topic_totals.assign(transport::kTopicCount, 0);
  clock.topic_totals[static_cast<std::size_t>(Topic::JointCommand)] = 3;
  ASSERT_TRUE(lockstep::wait_for_totals(node, clock, 2s));
  node.wait(50ms);
  node.poll();
  EXPECT_EQ(seen, (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(node.delivered_count(Topic::JointCommand), 3);
  clock.step = 2;
  clock.topic_totals[static_cast<std::size_t>(Topic::JointCommand)] = 5;
  ASSERT_TRUE(lockstep::wait_for_totals(node, clock, 2s));
  EXPECT_EQ(seen, (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
  msg::Clock real_time;  // a real-time Clock lifts every limit
  EXPECT_TRUE(lockstep::wait_for_totals(node, real_time, 0ms));
  msg::JointCommand c;
  c.stamp_ns = 6;
  writer.publish(c);
  ASSERT_TRUE(spin_until(node, [&] { return seen.size() == 6; }, 2000ms));
}

namespace {

// Multicast groups joined on this host (both families), as "interface group".
std::set<std::string> multicast_groups() {
  std::set<std::string> groups;
  {
    std::ifstream in("/proc/net/igmp");
    std::string line, device;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      if (!line.empty() && line[0] != '\t' && line[0] != ' ') {
        std::string index;
        fields >> index >> device;
      } else {
        std::string group;
        fields >> group;
        groups.insert(device + " " + group);
      }
    }
  }
  {
    std::ifstream in("/proc/net/igmp6");
    std::string index, device, group;
    while (in >> index >> device >> group) {
      groups.insert(device + " " + group);
      std::string rest;
      std::getline(in, rest);
    }
  }
  return groups;
}

// A non-loopback IPv4 address of this host, or "" when it has none.
std::string other_ipv4_address() {
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return "";
  std::string found;
  for (ifaddrs* a = list; a && found.empty(); a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN];
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if (::inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) && std::string(text).rfind("127.", 0) != 0)
      found = text;
  }
  ::freeifaddrs(list);
  return found;
}

// Sends one datagram that looks like RTPS to address:port (the capture's self-check).
void send_fake_rtps(const std::string& address, int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, address.c_str(), &to.sin_addr);
  const char payload[] = "RTPS\x02\x01heed-capture-self-check";
  (void)::sendto(fd, payload, sizeof payload, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  ::close(fd);
}

std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  return out;
}

}  // namespace

TEST(DdsTransport, RunningProcessJoinsNoMulticastGroupAndSendsNothingOffLoopback) {
  if (::geteuid() != 0 || ::access("/usr/bin/tcpdump", X_OK) != 0)
    GTEST_SKIP() << "needs root and tcpdump to capture";
  const int domain = fresh_domain();
  // Cyclone's ports for this domain: 7400 + 250 * domain + [0, 250).
  const int base = 7400 + 250 * domain;
  const std::string ports = "udp portrange " + std::to_string(base) + "-" + std::to_string(base + 249);
  const std::string dir = ::testing::TempDir();
  const std::string off_lo = dir + "heed-off-lo-" + std::to_string(::getpid()) + ".txt";
  const std::string on_lo = dir + "heed-on-lo-" + std::to_string(::getpid()) + ".txt";
  const auto before = multicast_groups();
  // Every RTPS packet (payload starts "RTPS") of this domain's ports that is not
  // loopback-to-loopback, on every interface; and any IPv6 UDP on those ports (heed's
  // configuration has no IPv6 at all). The magic keeps unrelated UDP that happens to
  // use an ephemeral port in the range (DNS, ...) out of the count.
  Child capture_off({"/usr/bin/tcpdump", "-i", "any", "-n", "-p", "-l", "-w", off_lo, "--immediate-mode",
                     "(ip and " + ports + " and udp[8:4] = 0x52545053 and not (src net 127.0.0.0/8 and dst net 127.0.0.0/8))"
                     " or (ip6 and " + ports + " and not (src host ::1 and dst host ::1))"});
  // The positive control: the same ports on lo must carry the traffic.
  Child capture_on({"/usr/bin/tcpdump", "-i", "lo", "-n", "-p", "-l", "-w", on_lo, "--immediate-mode", ports});
  std::this_thread::sleep_for(1500ms);  // tcpdump opens its capture
  // A CYCLONEDDS_URI asking for multicast must change nothing: the transport applies
  // deploy/dds/loopback.xml itself.
  ::setenv("CYCLONEDDS_URI", "<General><AllowMulticast>true</AllowMulticast></General>", 1);
  auto publisher = probe("publish", domain, {"3"});
  auto pong = probe("pong", domain);
  ::unsetenv("CYCLONEDDS_URI");
  ASSERT_TRUE(publisher.wait_for_line("ready", 10000ms));
  ASSERT_TRUE(pong.wait_for_line("ready", 10000ms));
  std::this_thread::sleep_for(1000ms);
  // Self-check: one RTPS-looking datagram to this host's other address must be seen,
  // so a capture that sees nothing proves something.
  const std::string other = other_ipv4_address();
  if (!other.empty()) send_fake_rtps(other, base + 249);
  const auto during = multicast_groups();
  const std::string sockets = run("ss -u -a -n -p 2>/dev/null | grep 'pid=" + std::to_string(publisher.pid()) + ",'");
  EXPECT_EQ(publisher.wait(10000ms), 0);
  pong.signal(SIGTERM);
  EXPECT_EQ(pong.wait(5000ms), 0);
  std::this_thread::sleep_for(500ms);
  capture_off.signal(SIGINT);
  capture_on.signal(SIGINT);
  EXPECT_EQ(capture_off.wait(5000ms), 0);
  EXPECT_EQ(capture_on.wait(5000ms), 0);
  const auto count = [](const std::string& file) {
    const std::string out = run("/usr/bin/tcpdump -n -r " + file + " 2>/dev/null | wc -l");
    return std::atoi(out.c_str());
  };
  const int off = count(off_lo), on = count(on_lo);
  std::printf("capture: %d packets of domain %d on lo, %d anywhere else (self-check to %s: %d)\n", on, domain,
              off, other.empty() ? "none" : other.c_str(), other.empty() ? 0 : 1);
  EXPECT_GT(on, 100) << "the positive control saw no loopback traffic: the capture is broken";
  const int expected_off = other.empty() ? 0 : 1;  // the self-check datagram only
  EXPECT_EQ(off, expected_off) << "packets off loopback:\n" << run("/usr/bin/tcpdump -n -r " + off_lo + " 2>/dev/null | head -5");
  std::set<std::string> joined;
  std::set_difference(during.begin(), during.end(), before.begin(), before.end(),
                      std::inserter(joined, joined.end()));
  EXPECT_TRUE(joined.empty()) << "new multicast group: " << *joined.begin();
  ASSERT_FALSE(sockets.empty()) << "no UDP socket of the publisher found with ss";
  // No socket bound to a multicast address (Cyclone's default would bind 239.255.0.1).
  EXPECT_EQ(sockets.find("239.255."), std::string::npos) << sockets;
  EXPECT_EQ(sockets.find("ff0"), std::string::npos) << sockets;
  std::remove(off_lo.c_str());
  std::remove(on_lo.c_str());
}

// An immediate reader is called from Cyclone's receive thread: the samples arrive
// while this thread never polls, and a pong answered from the callback round-trips.
TEST(DdsTransport, ImmediateReaderDeliversWithoutPolling) {
  const int domain = fresh_domain();
  DdsTransport t(options_for(domain));
  std::atomic<int> samples{0};
  std::atomic<std::int64_t> last{0};
  std::atomic<bool> other_thread{false};
  const auto self = std::this_thread::get_id();
  transport::QosOverride immediate;
  immediate.immediate = true;
  auto reader = t.reader<msg::Event>(
      [&](const msg::Event& e) {
        if (std::this_thread::get_id() != self) other_thread = true;
        last = e.stamp_ns;
        ++samples;
      },
      {}, immediate);
  auto child = probe("events", domain, {"50"});
  ASSERT_TRUE(child.wait_for_line("ready", 10000ms));
  const auto end = SteadyClock::now() + 10000ms;
  while (samples < 50 && SteadyClock::now() < end) std::this_thread::sleep_for(5ms);  // no poll, no wait
  EXPECT_EQ(samples.load(), 50);
  EXPECT_EQ(last.load(), 50);
  EXPECT_TRUE(other_thread.load());
  EXPECT_EQ(t.delivered_count(), 50);
  EXPECT_EQ(t.poll(), 0) << "poll() delivers no sample of an immediate reader";
  reader = {};
  EXPECT_EQ(child.wait(10000ms), 0);
}

TEST(DdsTransport, ImmediateReaderIsRefusedInLockStep) {
  auto o = options_for(fresh_domain());
  o.lockstep = true;
  DdsTransport t(o);
  transport::QosOverride immediate;
  immediate.immediate = true;
  try {
    auto r = t.reader<msg::Event>([](const msg::Event&) {}, {}, immediate);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lock step"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Event"), std::string::npos) << e.what();
  }
}

// McapTrialRecorder (heed/eval/mcap_trial_recorder.hpp), the per-trial MCAP log of heed eval: on an
// in-process bus, one simulated second of 1 kHz JointState and Clock, 100 Hz
// AttentionState and one unstamped Event are recorded; read back with heed's MCAP
// reader (zstd chunks), the file has the expected channels (no Clock), JointState
// thinned to the configured rate, every AttentionState, the Event stamped with the
// last clock, non-decreasing log times and the samples' JSON. Deterministic: no
// wall clock, no threads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "heed/eval/mcap_trial_recorder.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/mcap/mcap.hpp"

namespace {

namespace fs = std::filesystem;
using namespace heed;

struct Read {
  std::map<std::string, int> per_topic;
  std::map<std::string, nlohmann::json> last;
  std::map<std::string, std::int64_t> last_log;
  bool monotone = true, complete = false;
  std::string stop_reason;
};

Read read_back(const fs::path& file) {
  Read r;
  mcap::Reader reader;
  if (auto s = reader.open(file); !s) {
    r.stop_reason = s.message();
    return r;
  }
  std::int64_t previous = 0;
  while (auto m = reader.next()) {
    const auto& topic = reader.channels().at(m->channel_id).topic;
    ++r.per_topic[topic];
    r.last[topic] = nlohmann::json::parse(m->data);
    r.last_log[topic] = m->log_time;
    if (m->log_time < previous) r.monotone = false;
    previous = m->log_time;
  }
  r.complete = reader.complete();
  r.stop_reason = reader.stop_reason();
  return r;
}

// Publishes one simulated second: Clock and JointState every 1 ms, AttentionState
// every 10 ms, an Event without a stamp at 500 ms.
void publish_second(transport::Transport& pub, transport::Transport& rec, eval::McapTrialRecorder& recorder) {
  auto clock = pub.writer<msg::Clock>();
  auto joints = pub.writer<msg::JointState>();
  auto attention = pub.writer<msg::AttentionState>();
  auto events = pub.writer<msg::Event>();
  for (int step = 1; step <= 1000; ++step) {
    const std::int64_t t = step * 1'000'000LL;
    msg::Clock c;
    c.stamp_ns = t;
    c.step = step;
    clock.publish(c);
    recorder.on_clock(c);
    msg::JointState j;
    j.stamp_ns = t;
    j.position[0] = 0.001 * step;
    joints.publish(j);
    if (step % 10 == 0) {
      msg::AttentionState a;
      a.stamp_ns = t;
      a.tick = step / 10;
      attention.publish(a);
    }
    if (step == 500) {
      msg::Event e;
      e.source = "test";
      e.kind = "probe";
      e.detail = "unstamped";
      events.publish(e);
    }
    rec.poll();
  }
}

TEST(McapTrialRecorder, RecordsTheTrialTopicsThinnedAndReadable) {
  const fs::path file = fs::temp_directory_path() / ("heed-eval-mcap-" + std::to_string(::getpid()) + ".mcap");
  auto bus = transport::make_bus();
  transport::InprocTransport pub(bus, "pub"), rec(bus, "rec");
  eval::McapTrialOptions options;
  options.max_rate_hz = 100;
  {
    eval::McapTrialRecorder recorder(rec, options);
    ASSERT_TRUE(recorder.open(file).ok());
    publish_second(pub, rec, recorder);
    EXPECT_TRUE(recorder.close().ok());
    EXPECT_EQ(recorder.messages(), 100 + 100 + 1);
  }
  const auto r = read_back(file);
  EXPECT_TRUE(r.complete) << r.stop_reason;
  EXPECT_TRUE(r.monotone);
  EXPECT_EQ(r.per_topic.count("heed/Clock"), 0u);
  EXPECT_EQ(r.per_topic.at("heed/JointState"), 100);  // 1 kHz thinned to 100 Hz
  EXPECT_EQ(r.per_topic.at("heed/AttentionState"), 100);
  EXPECT_EQ(r.per_topic.at("heed/Event"), 1);
  // The last JointState kept is the one at 991 ms (kept every 10 ms from 1 ms).
  EXPECT_EQ(r.last.at("heed/JointState")["stamp_ns"].get<std::int64_t>(), 991'000'000);
  EXPECT_EQ(r.last.at("heed/AttentionState")["tick"].get<int>(), 100);
  // The unstamped Event is logged at the clock of its step.
  EXPECT_EQ(r.last_log.at("heed/Event"), 500'000'000);
  EXPECT_EQ(r.last.at("heed/Event")["detail"].get<std::string>(), "unstamped");
  fs::remove(file);
}

TEST(McapTrialRecorder, KeepsEverySampleWithoutThinning) {
  const fs::path file = fs::temp_directory_path() / ("heed-eval-mcap-all-" + std::to_string(::getpid()) + ".mcap");
  auto bus = transport::make_bus();
  transport::InprocTransport pub(bus, "pub"), rec(bus, "rec");
  eval::McapTrialOptions options;
  options.max_rate_hz = 0;
  {
    eval::McapTrialRecorder recorder(rec, options);
    ASSERT_TRUE(recorder.open(file).ok());
    publish_second(pub, rec, recorder);
    EXPECT_TRUE(recorder.close().ok());
  }
  const auto r = read_back(file);
  EXPECT_TRUE(r.complete) << r.stop_reason;
  EXPECT_EQ(r.per_topic.at("heed/JointState"), 1000);
  EXPECT_DOUBLE_EQ(r.last.at("heed/JointState")["position"][0].get<double>(), 1.0);
  fs::remove(file);
}

}  // namespace

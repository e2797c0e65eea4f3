// Replay: an MCAP file recorded by WebNode plays back onto the transport — every
// heed message arrives again, typed and equal to what was recorded — and a
// truncated recording plays up to its last complete chunk.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/message_json.hpp"
#include "heed/web/replay.hpp"
#include "heed/web/server.hpp"
#include "heed/web/web_node.hpp"

using namespace heed;
using nlohmann::json;

namespace {

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("heed_replay_" + std::to_string(::getpid()) + "_" + name);
}

// Records `count` AttentionStates and Events through a real WebNode.
void record(const std::filesystem::path& file, int count) {
  const auto config = config::Config::load_default();
  auto bus = transport::make_bus();
  transport::InprocTransport web_transport(bus, "web");
  transport::InprocTransport source(bus, "source");
  web::ServerOptions options;
  options.http_port = 0;
  options.foxglove_port = -1;
  web::WebServer server(options);  // not started: the node only needs it to exist
  web::WebNode node(web_transport, server, {"tok", {}, 60.0, "."}, config);
  ASSERT_TRUE(node.start_recording(file).ok());
  auto attention = source.writer<msg::AttentionState>();
  auto events = source.writer<msg::Event>();
  for (int i = 0; i < count; ++i) {
    msg::AttentionState a;
    a.tick = i;
    a.stamp_ns = i * 10'000'000LL;
    a.behaviours[3].released = i % 2 == 0;
    attention.publish(a);
    if (i % 10 == 0) events.publish(msg::Event{a.stamp_ns, "test", msg::EventLevel::Warning, "grasp", std::to_string(i)});
    web_transport.poll();
  }
  EXPECT_EQ(node.recorded_messages(), count + (count + 9) / 10);
  ASSERT_TRUE(node.stop_recording().ok());
}

struct Received {
  std::vector<msg::AttentionState> attention;
  std::vector<msg::Event> events;
};

Result<web::ReplayResult> play(const std::filesystem::path& file, Received& got) {
  auto bus = transport::make_bus();
  transport::InprocTransport player(bus, "replay");
  transport::InprocTransport sink(bus, "sink");
  auto r1 = sink.reader<msg::AttentionState>([&](const msg::AttentionState& a) { got.attention.push_back(a); });
  auto r2 = sink.reader<msg::Event>([&](const msg::Event& e) { got.events.push_back(e); });
  web::ReplayOptions options;
  options.speed = 0;  // as fast as possible
  const auto result = web::replay(file, player, options);
  sink.poll();
  return result;
}

}  // namespace

TEST(Replay, PlaysEveryRecordedMessageBackOntoTheTransport) {
  const auto file = temp_file("full.mcap");
  record(file, 500);
  Received got;
  const auto result = play(file, got);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_TRUE(result->complete);
  EXPECT_EQ(result->published, 550);
  ASSERT_EQ(got.attention.size(), 500u);
  for (int i = 0; i < 500; ++i) {
    ASSERT_EQ(got.attention[static_cast<std::size_t>(i)].tick, i);
    ASSERT_EQ(got.attention[static_cast<std::size_t>(i)].stamp_ns, i * 10'000'000LL);
  }
  EXPECT_TRUE(got.attention[0].behaviours[3].released);
  ASSERT_EQ(got.events.size(), 50u);
  EXPECT_EQ(got.events[3].detail, "30");
  EXPECT_EQ(got.events[3].level, msg::EventLevel::Warning);
  std::filesystem::remove(file);
}

TEST(Replay, TruncatedRecordingPlaysUpToTheCut) {
  const auto file = temp_file("cut.mcap");
  record(file, 3000);
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  in.close();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 2 / 3));
  }
  Received got;
  const auto result = play(file, got);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_FALSE(result->complete);
  EXPECT_NE(result->stop_reason.find("truncated"), std::string::npos);
  EXPECT_GT(got.attention.size(), 500u);
  EXPECT_LT(got.attention.size(), 3000u);
  for (std::size_t i = 0; i < got.attention.size(); ++i) ASSERT_EQ(got.attention[i].tick, static_cast<std::int64_t>(i));
  std::filesystem::remove(file);
}

TEST(Replay, MissingFileAndUnknownTopicAreReported) {
  auto bus = transport::make_bus();
  transport::InprocTransport player(bus, "replay");
  EXPECT_NE(web::replay("/nonexistent/file.mcap", player, {}).message().find("cannot open"), std::string::npos);
  web::ReplayOptions options;
  options.topics = {"NoSuchTopic"};
  EXPECT_NE(web::replay("/nonexistent/file.mcap", player, options).message().find("not a heed topic"),
            std::string::npos);
}

// The servers over real sockets on 127.0.0.1 (ephemeral ports): static files, the
// dashboard stream, commands through WebNode onto the transport, refusals with a
// reason (bad JSON, wrong token, oversized frames, wrong Origin), back pressure (a
// slow client does not hold back the others), and the Foxglove handshake.
#include <gtest/gtest.h>

#include <atomic>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/error.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/message_json.hpp"
#include "heed/web/server.hpp"
#include "heed/web/web_node.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;
using namespace heed;

namespace {

std::filesystem::path make_site() {
  const auto root = std::filesystem::temp_directory_path() / ("heed_web_site_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root / "www" / "js");
  std::filesystem::create_directories(root / "node_modules" / "three" / "build");
  std::filesystem::create_directories(root / "node_modules" / "secret");
  std::ofstream(root / "www" / "index.html") << "<html>heed dashboard</html>";
  std::ofstream(root / "www" / "js" / "main.js") << "export const x = 1;";
  std::ofstream(root / "node_modules" / "three" / "build" / "three.module.js") << "// three";
  std::ofstream(root / "node_modules" / "secret" / "key.txt") << "no";
  std::ofstream(root / "private.txt") << "outside";
  return root;
}

web::ServerOptions options_for(const std::filesystem::path& site) {
  web::ServerOptions o;
  o.http_port = 0;
  o.foxglove_port = 0;
  o.static_root = site / "www";
  o.vendor_root = site / "node_modules";
  o.stream_rate_hz = 100;
  o.max_message_bytes = 1024;
  o.max_frame_bytes = 8192;
  return o;
}

std::pair<int, std::string> http_get(int port, const std::string& target) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, "127.0.0.1");
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  return {static_cast<int>(res.result_int()), res.body()};
}

// A WebSocket client whose reads give up after a timeout.
class Client {
 public:
  explicit Client(int port, std::string target = "/ws", std::string origin = "", std::string subprotocol = "")
      : ws_(ioc_) {
    beast::get_lowest_layer(ws_).connect(
        tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    ws_.set_option(websocket::stream_base::decorator([origin, subprotocol](websocket::request_type& req) {
      if (!origin.empty()) req.set(http::field::origin, origin);
      if (!subprotocol.empty()) req.set(http::field::sec_websocket_protocol, subprotocol);
    }));
    ws_.read_message_max(64 << 20);
    ws_.handshake(response_, "127.0.0.1:" + std::to_string(port), target, error_);
  }
  bool connected() const { return !error_; }
  const beast::error_code& error() const { return error_; }
  const websocket::response_type& response() const { return response_; }

  // The next message, or nullopt after `timeout` or when the connection closes.
  std::optional<std::string> read(std::chrono::milliseconds timeout = 3000ms) {
    if (!pending_) {
      pending_ = true;
      ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t n) {
        pending_ = false;
        read_error_ = ec;
        if (!ec) {
          last_ = beast::buffers_to_string(buffer_.data());
          binary_ = ws_.got_binary();
          buffer_.consume(n);
        }
        got_ = true;
      });
    }
    got_ = false;
    ioc_.restart();
    ioc_.run_for(timeout);
    if (!got_ || read_error_) return std::nullopt;
    return last_;
  }
  // Reads until a message satisfies `match`.
  std::optional<json> read_until(const std::function<bool(const json&)>& match,
                                 std::chrono::milliseconds timeout = 5000ms) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      auto m = read(std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if (binary_) continue;
      const auto j = json::parse(*m, nullptr, false);
      if (!j.is_discarded() && match(j)) return j;
    }
    return std::nullopt;
  }
  bool last_binary() const { return binary_; }
  const beast::error_code& read_error() const { return read_error_; }
  websocket::close_reason close_reason() const { return ws_.reason(); }
  void send(const std::string& text) {
    ws_.text(true);
    ws_.write(net::buffer(text));
  }

 private:
  net::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  websocket::response_type response_;
  beast::error_code error_;
  beast::flat_buffer buffer_;
  bool pending_ = false;
  bool got_ = false;
  bool binary_ = false;
  beast::error_code read_error_;
  std::string last_;
};

auto type_is(const std::string& t) {
  return [t](const json& j) { return j.value("type", "") == t; };
}

}  // namespace

TEST(WebServer, ServesFilesAndRefusesEscapes) {
  const auto site = make_site();
  web::WebServer server(options_for(site));
  server.set_info(R"({"hello":1})");
  ASSERT_TRUE(server.start().ok());
  const int port = server.http_port();
  EXPECT_GT(port, 0);
  EXPECT_EQ(http_get(port, "/"), std::make_pair(200, std::string("<html>heed dashboard</html>")));
  EXPECT_EQ(http_get(port, "/js/main.js").first, 200);
  EXPECT_EQ(http_get(port, "/vendor/three/build/three.module.js").first, 200);
  EXPECT_EQ(http_get(port, "/vendor/secret/key.txt").first, 404);
  EXPECT_EQ(http_get(port, "/../private.txt").first, 404);
  EXPECT_EQ(http_get(port, "/%2e%2e/private.txt").first, 404);
  EXPECT_EQ(http_get(port, "/nothing.js").first, 404);
  EXPECT_EQ(http_get(port, "/api/info"), std::make_pair(200, std::string(R"({"hello":1})")));
  server.stop();
}

// The server's state goes with it: data posted to the io thread after stop(), or to a
// server never started, is dropped without keeping the state alive (seen through the
// message handler, which the state owns).
TEST(WebServer, StopAndDestructionReleaseTheServerState) {
  const auto site = make_site();
  for (const bool started : {true, false}) {
    SCOPED_TRACE(started ? "started and stopped" : "never started");
    auto sentinel = std::make_shared<int>(0);
    const std::weak_ptr<int> watch = sentinel;
    {
      web::WebServer server(options_for(site));
      server.set_message_handler([held = std::move(sentinel)](std::string_view) { return std::to_string(*held); });
      if (started) {
        ASSERT_TRUE(server.start().ok());
        server.update(web::Stream::Attention, R"({"before":"stop"})");
        server.stop();
      }
      server.update(web::Stream::Attention, R"({"after":"stop"})");
      server.event(R"({"kind":"after stop"})");
      EXPECT_FALSE(watch.expired()) << "the server holds its handler while it lives";
    }
    EXPECT_TRUE(watch.expired()) << "the server's state outlived the server";
  }
}

TEST(WebServer, StreamsFramesTicksEventsAndStatus) {
  const auto site = make_site();
  web::WebServer server(options_for(site));
  ASSERT_TRUE(server.start().ok());
  Client client(server.http_port());
  ASSERT_TRUE(client.connected()) << client.error().message();
  const auto hello = client.read_until(type_is("hello"));
  ASSERT_TRUE(hello);
  EXPECT_EQ((*hello)["protocol"], "heed.dashboard.v1");
  msg::AttentionState a;
  a.tick = 77;
  a.state = msg::ExecutiveState::Give;
  server.update(web::Stream::Attention, json(a).dump());
  for (int i = 0; i < 3; ++i) server.append_tick("[" + std::to_string(i) + "]");
  // Frames are built on the server's timer: the state and the ticks may come in more
  // than one frame, but each tick exactly once and in order.
  json ticks = json::array();
  std::optional<json> attention;
  while (ticks.size() < 3 || !attention) {
    const auto frame = client.read_until(type_is("frame"));
    ASSERT_TRUE(frame);
    for (const auto& t : (*frame)["ticks"]) ticks.push_back(t);
    if (frame->contains("attention")) attention = (*frame)["attention"];
  }
  EXPECT_EQ(ticks, json::parse("[[0],[1],[2]]"));
  EXPECT_EQ((*attention)["tick"], 77);
  EXPECT_EQ((*attention)["state"], "Give");
  EXPECT_EQ(attention->get<msg::AttentionState>().tick, 77);
  msg::Event e;
  e.kind = "grasp";
  server.event(json(e).dump());
  const auto event = client.read_until(type_is("event"));
  ASSERT_TRUE(event);
  EXPECT_EQ((*event)["event"]["kind"], "grasp");
  server.status(R"({"state":"running"})");
  const auto status = client.read_until(type_is("status"));
  ASSERT_TRUE(status);
  EXPECT_EQ((*status)["status"]["state"], "running");
  // A late client gets the last status and the latest state at once.
  Client late(server.http_port());
  ASSERT_TRUE(late.read_until(type_is("status")));
  const auto first = late.read_until(type_is("frame"));
  ASSERT_TRUE(first);
  EXPECT_EQ((*first)["attention"]["tick"], 77);
  server.stop();
}

TEST(WebServer, CommandsAreValidatedAndForwardedAsScenarioControl) {
  const auto site = make_site();
  const auto config = config::Config::load_default();
  auto bus = transport::make_bus();
  transport::InprocTransport web_transport(bus, "web");
  transport::InprocTransport probe(bus, "probe");
  std::vector<msg::ScenarioControl> received;
  auto reader = probe.reader<msg::ScenarioControl>([&](const msg::ScenarioControl& c) { received.push_back(c); });
  web::WebServer server(options_for(site));
  web::WebNodeOptions node_options;
  node_options.token = "tok";
  node_options.scenarios = {"pick_and_give"};
  web::WebNode node(web_transport, server, node_options, config);
  ASSERT_TRUE(server.start().ok());
  Client client(server.http_port());
  ASSERT_TRUE(client.connected());
  auto ask = [&](const std::string& text) {
    client.send(text);
    return client.read_until(type_is("reply")).value_or(json{});
  };
  EXPECT_EQ(ask("{oops")["reason"], "malformed JSON");
  EXPECT_EQ(ask(R"({"type":"command","id":1,"command":"Start"})")["reason"], "a token is required");
  auto wrong = ask(R"({"type":"command","id":2,"token":"nope","command":"Start"})");
  EXPECT_EQ(wrong["ok"], false);
  EXPECT_EQ(wrong["reason"], "wrong token");
  EXPECT_EQ(wrong["id"], 2);
  EXPECT_NE(ask(R"({"type":"command","token":"tok","command":"Jump"})")["reason"].get<std::string>().find("unknown command"),
            std::string::npos);
  EXPECT_NE(ask(R"({"type":"command","token":"tok","command":"Load","argument":"mars"})")["reason"]
                .get<std::string>()
                .find("pick_and_give"),
            std::string::npos);
  const auto ok = ask(R"({"type":"command","id":"x","token":"tok","command":"SetSpeed","argument":"0.5"})");
  ASSERT_EQ(ok["ok"], true) << ok.dump();
  EXPECT_EQ(ok["id"], "x");
  node.pump();
  probe.poll();
  ASSERT_EQ(received.size(), 1u);
  EXPECT_EQ(received[0].command, msg::ScenarioCommand::SetSpeed);
  EXPECT_EQ(received[0].argument, "0.5");
  EXPECT_EQ(received[0].command_id, ok["command_id"].get<std::int64_t>());
  // Refused commands never reached the transport.
  node.pump();
  probe.poll();
  EXPECT_EQ(received.size(), 1u);
  server.stop();
}

TEST(WebServer, OversizedMessagesAreRefusedWithAReasonThenCutOff) {
  const auto site = make_site();
  web::WebServer server(options_for(site));
  server.set_message_handler([](std::string_view) { return std::string(R"({"type":"reply","ok":true})"); });
  ASSERT_TRUE(server.start().ok());
  Client client(server.http_port());
  client.send(std::string(2000, 'x'));
  const auto refused = client.read_until(type_is("reply"));
  ASSERT_TRUE(refused);
  EXPECT_EQ((*refused)["ok"], false);
  EXPECT_NE((*refused)["reason"].get<std::string>().find("exceeds the 1024-byte limit"), std::string::npos);
  client.send("{}");
  const auto fine = client.read_until(type_is("reply"));
  ASSERT_TRUE(fine);
  EXPECT_EQ((*fine)["ok"], true);
  // Over the hard limit the server closes with 1009 (message too big).
  client.send(std::string(20000, 'y'));
  while (client.read(3000ms)) {
  }
  // The close frame says why (1009); echoing it may find the socket already gone, so
  // the read error is "closed", EPIPE, ECONNRESET or ENOTCONN.
  EXPECT_TRUE(client.read_error());
  EXPECT_EQ(client.close_reason().code, websocket::close_code::too_big);
  // The server keeps serving.
  Client other(server.http_port());
  EXPECT_TRUE(other.connected());
  EXPECT_TRUE(other.read_until(type_is("hello")));
  server.stop();
}

TEST(WebServer, WrongOriginAndWrongPathAreRefused) {
  const auto site = make_site();
  web::WebServer server(options_for(site));
  ASSERT_TRUE(server.start().ok());
  const int port = server.http_port();
  Client evil(port, "/ws", "http://evil.example");
  EXPECT_FALSE(evil.connected());
  EXPECT_EQ(evil.error(), websocket::error::upgrade_declined);
  // The refusal says why (seen with a plain HTTP upgrade request).
  {
    net::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    http::request<http::empty_body> req{http::verb::get, "/ws", 11};
    req.set(http::field::host, "127.0.0.1");
    req.set(http::field::upgrade, "websocket");
    req.set(http::field::connection, "upgrade");
    req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    req.set(http::field::sec_websocket_version, "13");
    req.set(http::field::origin, "http://evil.example");
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    EXPECT_EQ(res.result(), http::status::forbidden);
    EXPECT_NE(res.body().find("origin \"http://evil.example\" is not allowed"), std::string::npos) << res.body();
  }
  Client nowhere(port, "/other");
  EXPECT_FALSE(nowhere.connected());
  Client page(port, "/ws", "http://127.0.0.1:" + std::to_string(port));
  EXPECT_TRUE(page.connected());
  EXPECT_EQ(server.stats().refused_upgrades, 3);
  server.stop();
}

TEST(WebServer, SlowClientDoesNotHoldBackOthers) {
  const auto site = make_site();
  auto options = options_for(site);
  options.client_queue_frames = 4;
  options.stream_rate_hz = 100;
  web::WebServer server(options);
  ASSERT_TRUE(server.start().ok());
  Client slow(server.http_port());  // connects, then does not read
  Client fast(server.http_port());
  ASSERT_TRUE(slow.connected());
  ASSERT_TRUE(fast.connected());
  const std::string big = "\"" + std::string(200'000, 'w') + "\"";
  int frames = 0;
  const auto start = std::chrono::steady_clock::now();
  int published = 0;
  while (std::chrono::steady_clock::now() - start < 1500ms) {
    server.update(web::Stream::World, big);
    ++published;
    if (auto m = fast.read(20ms); m && m->find("\"world\"") != std::string::npos) ++frames;
  }
  server.event(R"({"kind":"still here"})");
  // The fast client kept up: it got most of the frames while the slow one stalled.
  EXPECT_GT(frames, published / 3) << frames << " of " << published;
  const auto stats = server.stats();
  EXPECT_GT(stats.frames_dropped, 0);
  // The slow client is told what it lost, and still gets the event.
  bool told = false, event = false;
  while (auto m = slow.read(2000ms)) {
    told = told || m->find(R"("type":"dropped")") != std::string::npos;
    event = event || m->find("still here") != std::string::npos;
    if (told && event) break;
  }
  EXPECT_TRUE(told);
  EXPECT_TRUE(event);
  server.stop();
}

// Ack flow control: a client that acknowledges frames but reads slowly gets few
// frames, each recent and carrying every tick held back meanwhile (none lost).
TEST(WebServer, AcknowledgingClientGetsRecentFramesAndEveryTick) {
  const auto site = make_site();
  auto options = options_for(site);
  options.stream_rate_hz = 100;
  options.client_unacked_frames = 3;
  web::WebServer server(options);
  ASSERT_TRUE(server.start().ok());
  Client acking(server.http_port());
  ASSERT_TRUE(acking.connected());
  ASSERT_TRUE(acking.read_until(type_is("hello")));
  // The state and a tick change at about 200 Hz; the client reads for 30 ms and then
  // acknowledges its last frame every 100 ms (a page that draws 10 frames a second).
  std::atomic<bool> publishing{true};
  std::atomic<int> published{0};
  std::thread publisher([&] {
    while (publishing) {
      const int i = published + 1;
      server.update(web::Stream::World, std::to_string(i));
      server.append_tick("[" + std::to_string(i) + "]");
      published = i;
      std::this_thread::sleep_for(5ms);
    }
  });
  int frames = 0;
  std::int64_t worst_age_ms = 0;
  std::vector<int> ticks;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < 2000ms) {
    std::this_thread::sleep_for(70ms);
    std::optional<json> last;
    const auto batch_end = std::chrono::steady_clock::now() + 30ms;
    while (std::chrono::steady_clock::now() < batch_end) {
      auto m = acking.read(10ms);
      if (!m) break;
      const auto j = json::parse(*m, nullptr, false);
      if (j.value("type", "") != "frame") continue;
      ++frames;
      for (const auto& t : j["ticks"]) ticks.push_back(t[0].get<int>());
      last = j;
    }
    if (!last) continue;
    const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch()).count();
    worst_age_ms = std::max<std::int64_t>(worst_age_ms, (now_ns - (*last)["sent_ns"].get<std::int64_t>()) / 1'000'000);
    acking.send(R"({"type":"ack","seq":)" + std::to_string((*last)["seq"].get<std::int64_t>()) + "}");
  }
  publishing = false;
  publisher.join();
  // About 20 rounds of up to 3 frames: far fewer than the ~200 frames built.
  EXPECT_GT(frames, 10);
  EXPECT_LT(frames, 100) << "frames beyond the ack window were held back";
  EXPECT_GT(server.stats().frames_coalesced, 50);
  EXPECT_EQ(server.stats().frames_dropped, 0);
  EXPECT_LT(worst_age_ms, 1000) << "the newest frame read is recent, not a backlog";
  // Every tick up to the last one received arrived once, in order.
  ASSERT_GT(ticks.size(), 100u);
  for (std::size_t i = 0; i < ticks.size(); ++i) ASSERT_EQ(ticks[i], static_cast<int>(i) + 1) << "tick " << i;
  // A malformed ack is answered; the connection stays.
  acking.send(R"({"type":"ack","seq":"x"})");
  const auto refused = acking.read_until([](const json& j) { return j.value("type", "") == "reply"; });
  ASSERT_TRUE(refused);
  EXPECT_NE((*refused)["reason"].get<std::string>().find("ack: \"seq\" must be"), std::string::npos);
  server.stop();
}

TEST(FoxgloveServer, HandshakeAdvertisesChannelsAndStreamsSubscriptions) {
  const auto site = make_site();
  auto options = options_for(site);
  options.foxglove_channels = web::default_foxglove_channels();
  web::WebServer server(options);
  ASSERT_TRUE(server.start().ok());
  const int port = server.foxglove_port();
  Client refused(port, "/", "", "");
  EXPECT_FALSE(refused.connected());
  Client client(port, "/", "", "foxglove.websocket.v1");
  ASSERT_TRUE(client.connected()) << client.error().message();
  EXPECT_EQ(client.response()[http::field::sec_websocket_protocol], "foxglove.websocket.v1");
  auto op_is = [](std::string op) { return [op](const json& j) { return j.value("op", "") == op; }; };
  const auto info = client.read_until(op_is("serverInfo"));
  ASSERT_TRUE(info);
  EXPECT_EQ((*info)["name"], "heed");
  const auto advertise = client.read_until(op_is("advertise"));
  ASSERT_TRUE(advertise);
  const auto& channels = (*advertise)["channels"];
  EXPECT_EQ(channels.size(), static_cast<std::size_t>(transport::kTopicCount) + 4);
  std::uint32_t event_channel = 0;
  bool scene = false;
  for (const auto& c : channels) {
    EXPECT_EQ(c["encoding"], "json");
    EXPECT_EQ(c["schemaEncoding"], "jsonschema");
    EXPECT_TRUE(json::parse(c["schema"].get<std::string>()).is_object());
    if (c["topic"] == "heed/Event") event_channel = c["id"];
    scene = scene || (c["topic"] == "/scene" && c["schemaName"] == "foxglove.SceneUpdate");
  }
  EXPECT_TRUE(scene);
  ASSERT_NE(event_channel, 0u);
  client.send(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 9}, {"channelId", event_channel}}}}}.dump());
  std::this_thread::sleep_for(100ms);
  server.foxglove_publish(event_channel, 123456789, R"({"kind":"grasp"})");
  std::optional<std::string> data;
  for (int i = 0; i < 20 && !(data && client.last_binary()); ++i) data = client.read();
  ASSERT_TRUE(data && client.last_binary());
  ASSERT_GE(data->size(), 13u);
  EXPECT_EQ((*data)[0], 0x01);
  EXPECT_EQ(static_cast<unsigned char>((*data)[1]), 9u);
  std::uint64_t t = 0;
  for (int i = 0; i < 8; ++i) t |= static_cast<std::uint64_t>(static_cast<unsigned char>((*data)[5 + static_cast<std::size_t>(i)])) << (8 * i);
  EXPECT_EQ(t, 123456789u);
  EXPECT_EQ(data->substr(13), R"({"kind":"grasp"})");
  client.send(R"({"op":"launch"})");
  const auto status = client.read_until(op_is("status"));
  ASSERT_TRUE(status);
  EXPECT_NE((*status)["message"].get<std::string>().find("unsupported op"), std::string::npos);
  server.foxglove_new_session("session-2");
  const auto again = client.read_until(op_is("serverInfo"));
  ASSERT_TRUE(again);
  EXPECT_EQ((*again)["sessionId"], "session-2");
  server.stop();
}

// Foxglove's current SDK and ros-foxglove-bridge 3.x name the protocol foxglove.sdk.v1
// (the same messages as foxglove.websocket.v1) and offer that name alone.
TEST(FoxgloveServer, ServesAClientOfferingOnlyTheSdkSubprotocol) {
  const auto site = make_site();
  auto options = options_for(site);
  options.foxglove_channels = web::default_foxglove_channels();
  web::WebServer server(options);
  ASSERT_TRUE(server.start().ok());
  Client client(server.foxglove_port(), "/", "", "foxglove.sdk.v1");
  ASSERT_TRUE(client.connected()) << client.error().message();
  EXPECT_EQ(client.response()[http::field::sec_websocket_protocol], "foxglove.sdk.v1");
  auto op_is = [](std::string op) { return [op](const json& j) { return j.value("op", "") == op; }; };
  const auto info = client.read_until(op_is("serverInfo"));
  ASSERT_TRUE(info);
  EXPECT_EQ((*info)["name"], "heed");
  const auto advertise = client.read_until(op_is("advertise"));
  ASSERT_TRUE(advertise);
  EXPECT_EQ((*advertise)["channels"].size(), static_cast<std::size_t>(transport::kTopicCount) + 4);
  std::uint32_t event_channel = 0;
  for (const auto& c : (*advertise)["channels"]) {
    if (c["topic"] == "heed/Event") event_channel = c["id"];
  }
  ASSERT_NE(event_channel, 0u);
  client.send(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 4}, {"channelId", event_channel}}}}}.dump());
  std::this_thread::sleep_for(100ms);
  server.foxglove_publish(event_channel, 987654321, R"({"kind":"handover"})");
  std::optional<std::string> data;
  for (int i = 0; i < 20 && !(data && client.last_binary()); ++i) data = client.read();
  ASSERT_TRUE(data && client.last_binary());
  ASSERT_GE(data->size(), 13u);
  EXPECT_EQ((*data)[0], 0x01);
  EXPECT_EQ(static_cast<unsigned char>((*data)[1]), 4u);
  std::uint64_t t = 0;
  for (int i = 0; i < 8; ++i) t |= static_cast<std::uint64_t>(static_cast<unsigned char>((*data)[5 + static_cast<std::size_t>(i)])) << (8 * i);
  EXPECT_EQ(t, 987654321u);
  EXPECT_EQ(data->substr(13), R"({"kind":"handover"})");
  server.stop();
}

// The answer is the subprotocol the client offered, foxglove.sdk.v1 when it offers
// both; a client offering neither is refused with the names it must offer.
TEST(FoxgloveServer, AnswersWithTheOfferedSubprotocolPreferringTheSdkName) {
  const auto site = make_site();
  web::WebServer server(options_for(site));
  ASSERT_TRUE(server.start().ok());
  const int port = server.foxglove_port();
  Client both(port, "/", "", "foxglove.websocket.v1, foxglove.sdk.v1");
  ASSERT_TRUE(both.connected()) << both.error().message();
  EXPECT_EQ(both.response()[http::field::sec_websocket_protocol], "foxglove.sdk.v1");
  Client legacy(port, "/", "", "foxglove.websocket.v1");
  ASSERT_TRUE(legacy.connected()) << legacy.error().message();
  EXPECT_EQ(legacy.response()[http::field::sec_websocket_protocol], "foxglove.websocket.v1");
  // Served: serverInfo comes after the connection is counted.
  auto server_info = [](const json& j) { return j.value("op", "") == "serverInfo"; };
  EXPECT_TRUE(both.read_until(server_info));
  EXPECT_TRUE(legacy.read_until(server_info));
  // A name that only contains an accepted one is not it.
  Client other(port, "/", "", "foxglove.sdk.v10");
  EXPECT_FALSE(other.connected());
  {
    net::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    http::request<http::empty_body> req{http::verb::get, "/", 11};
    req.set(http::field::host, "127.0.0.1");
    req.set(http::field::upgrade, "websocket");
    req.set(http::field::connection, "upgrade");
    req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    req.set(http::field::sec_websocket_version, "13");
    req.set(http::field::sec_websocket_protocol, "json");
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    EXPECT_EQ(res.result(), http::status::forbidden);
    EXPECT_EQ(res.body(), "subprotocol foxglove.sdk.v1 or foxglove.websocket.v1 required\n");
  }
  EXPECT_EQ(server.stats().refused_upgrades, 2);
  EXPECT_EQ(server.stats().foxglove_clients, 2);
  server.stop();
}

// Abusive dashboard clients against the real server on 127.0.0.1: a client
// that never reads, one that floods commands, and ones that send 10 MB messages
// (one frame, many fragments, binary). Each must be refused or cut off while a
// well-behaved client keeps receiving every event and a steady stream of frames, and
// while the publishing side (the web node's loop: update/event/append_tick) is never
// blocked. Refused commands never reach the transport. No assertion on a wall-clock
// rate: "keeps receiving" is counted in messages, with generous timeouts.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"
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

web::ServerOptions site_options() {
  const auto root = std::filesystem::temp_directory_path() / ("heed_web_abuse_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root / "www");
  std::ofstream(root / "www" / "index.html") << "<html>heed</html>";
  web::ServerOptions o;  // the default limits: 16 KiB messages, 1 MiB frames, 64 queued frames
  o.http_port = 0;
  o.foxglove_port = -1;
  o.static_root = root / "www";
  o.vendor_root = root / "node_modules";
  o.stream_rate_hz = 50;
  return o;
}

// A client on its own io_context; every operation is bounded by run_for.
class Client {
 public:
  // receive_buffer > 0 shrinks the socket's receive buffer (a client that never reads
  // then backs up quickly).
  // protocol: the WebSocket subprotocol to offer ("foxglove.websocket.v1"), if any.
  explicit Client(int port, int receive_buffer = 0, const std::string& protocol = "") : ws_(ioc_) {
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.open(tcp::v4());
    if (receive_buffer > 0) socket.set_option(net::socket_base::receive_buffer_size(receive_buffer));
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)), error_);
    if (error_) return;
    ws_.read_message_max(64 << 20);
    if (!protocol.empty())
      ws_.set_option(websocket::stream_base::decorator(
          [protocol](websocket::request_type& req) { req.set(http::field::sec_websocket_protocol, protocol); }));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/ws", error_);
  }
  bool connected() const { return !error_; }
  websocket::stream<beast::tcp_stream>& ws() { return ws_; }
  net::io_context& ioc() { return ioc_; }

  // The next message (kept even if it arrived while this client was sending), or
  // nullopt after `timeout` or once the connection is closed.
  std::optional<std::string> read(std::chrono::milliseconds timeout) {
    if (inbox_.empty() && !read_error_) {
      if (!pending_) start_read();
      ioc_.restart();
      const auto end = std::chrono::steady_clock::now() + timeout;
      while (inbox_.empty() && !read_error_ && std::chrono::steady_clock::now() < end)
        ioc_.run_one_for(std::min<std::chrono::nanoseconds>(end - std::chrono::steady_clock::now(), 50ms));
    }
    if (inbox_.empty()) return std::nullopt;
    std::string m = std::move(inbox_.front());
    inbox_.pop_front();
    return m;
  }
  // Reads until a text message contains `needle`; nullopt on timeout or close.
  std::optional<std::string> read_containing(const std::string& needle, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      auto m = read(std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if (m->find(needle) != std::string::npos) return m;
    }
    return std::nullopt;
  }
  const beast::error_code& read_error() const { return read_error_; }
  websocket::close_reason close_reason() const { return ws_.reason(); }

  // Sends `data` as one message (fragmented by `fragment` bytes when > 0); gives up
  // after `timeout`. Returns the write's error (the server may cut us off midway).
  beast::error_code send(const std::string& data, bool binary, std::size_t fragment,
                         std::chrono::milliseconds timeout) {
    ws_.binary(binary);
    ws_.auto_fragment(fragment > 0);
    if (fragment > 0) ws_.write_buffer_bytes(fragment);
    beast::error_code result = net::error::timed_out;
    bool done = false;
    ws_.async_write(net::buffer(data), [&](beast::error_code ec, std::size_t) {
      result = ec;
      done = true;
    });
    ioc_.restart();
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!done && std::chrono::steady_clock::now() < end) ioc_.run_one_for(50ms);
    if (!done) {
      beast::get_lowest_layer(ws_).socket().close();
      ioc_.restart();
      ioc_.run_for(1000ms);  // let the aborted write complete
    }
    return result;
  }

 private:
  net::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::error_code error_;
  beast::flat_buffer buffer_;
  bool pending_ = false;
  std::deque<std::string> inbox_;
  beast::error_code read_error_;

  void start_read() {
    pending_ = true;
    ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t n) {
      pending_ = false;
      if (ec) {
        read_error_ = ec;
        return;
      }
      inbox_.push_back(beast::buffers_to_string(buffer_.data()));
      buffer_.consume(n);
      start_read();
    });
  }
};

// Wall time of the slowest call made through `timed` (the publishing side's view).
struct CallTimer {
  std::chrono::nanoseconds worst{0};
  template <class F> void timed(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    worst = std::max(worst, std::chrono::steady_clock::now() - t0);
  }
  double worst_ms() const { return std::chrono::duration<double, std::milli>(worst).count(); }
};

// A good client reads frames for `duration` while update() is fed at ~200 Hz;
// returns the number of frames it got.
int frames_seen_by(Client& good, web::WebServer& server, std::chrono::milliseconds duration, CallTimer& timer) {
  int frames = 0;
  int n = 0;
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    timer.timed([&] { server.update(web::Stream::Attention, R"({"tick":)" + std::to_string(++n) + "}"); });
    if (auto m = good.read(5ms); m && m->find(R"("type":"frame")") != std::string::npos) ++frames;
  }
  return frames;
}

}  // namespace

TEST(WebAbuse, ClientThatNeverReadsIsCutOffWhileAnotherGetsEveryEvent) {
  auto options = site_options();
  options.client_queue_frames = 8;  // cut off after 16 x 8 + 16 queued events
  web::WebServer server(options);
  ASSERT_TRUE(server.start().ok());
  Client stuck(server.http_port(), 4096);  // connects, never reads
  Client good(server.http_port());
  ASSERT_TRUE(stuck.connected());
  ASSERT_TRUE(good.connected());
  ASSERT_TRUE(good.read_containing(R"("type":"hello")", 10000ms));
  // Events are never dropped: the stuck client's backlog grows until the server
  // cuts it off (16 x the queue bound beyond what the sockets hold). The good
  // client reads each event before the next is sent, so its own queue stays short.
  const std::string pad(20000, 'p');
  CallTimer timer;
  int received = 0;
  const int kEvents = 1500;
  for (int i = 0; i < kEvents; ++i) {
    const std::string tag = "\"e" + std::to_string(i) + "\"";
    timer.timed([&] { server.event(R"({"kind":)" + tag + R"(,"detail":")" + pad + "\"}"); });
    if (good.read_containing(tag, 10000ms)) ++received;
    else break;
    if (server.stats().clients_cut_off > 0 && i > 100) break;
  }
  const auto stats = server.stats();
  std::printf("events sent %d, received by the good client %d; stuck client cut off %lld time(s); "
              "slowest event() call %.3f ms\n",
              received, received, static_cast<long long>(stats.clients_cut_off), timer.worst_ms());
  EXPECT_EQ(stats.clients_cut_off, 1);
  EXPECT_GT(received, 100);
  // Every event sent so far reached the good client, in order, and it is still served.
  server.event(R"({"kind":"after"})");
  EXPECT_TRUE(good.read_containing(R"("after")", 10000ms));
  EXPECT_LT(timer.worst_ms(), 1000.0);  // posting never waits for a client
  // The stuck client, when it finally reads, finds its connection closed.
  const auto t0 = std::chrono::steady_clock::now();
  bool closed = false;
  for (int i = 0; i < 100000 && !closed; ++i) closed = !stuck.read(3000ms);
  EXPECT_TRUE(closed);
  std::printf("stuck client drained to its close in %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  server.stop();
}

TEST(WebAbuse, CommandFloodDoesNotStarveOthersAndRefusedCommandsNeverReachTheTransport) {
  const auto config = config::Config::load_default();
  auto bus = transport::make_bus();
  transport::InprocTransport web_transport(bus, "web");
  transport::InprocTransport probe(bus, "probe");
  std::int64_t forwarded = 0;
  auto reader = probe.reader<msg::ScenarioControl>([&](const msg::ScenarioControl&) { ++forwarded; });
  auto options = site_options();
  options.client_rate_hz = 0;  // the token check under a flood; RateLimit* below test the limit
  web::WebServer server(options);
  web::WebNodeOptions node_options;
  node_options.token = "right-token";
  web::WebNode node(web_transport, server, node_options, config);
  ASSERT_TRUE(server.start().ok());
  Client good(server.http_port());
  ASSERT_TRUE(good.connected());
  ASSERT_TRUE(good.read_containing(R"("type":"hello")", 10000ms));

  // The flooder writes as fast as it can from its own thread and never reads.
  std::atomic<bool> stop{false};
  std::atomic<int> sent{0};
  std::thread flooder([&] {
    Client flood(server.http_port());
    if (!flood.connected()) return;
    const std::string wrong = R"({"type":"command","id":1,"token":"guess","command":"SetSpeed","argument":"2"})";
    while (!stop && sent < 20000) {
      if (flood.send(wrong, false, 0, 5000ms)) break;
      ++sent;
    }
  });
  CallTimer timer;
  int frames = 0;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < 20s && (sent < 2000 || frames < 20)) {
    frames += frames_seen_by(good, server, 200ms, timer);
    node.pump();
    probe.poll();
  }
  const int flooded = sent.load();
  stop = true;
  flooder.join();
  node.pump();
  probe.poll();
  std::printf("flood: %d wrong-token commands sent; the good client got %d frames meanwhile; %lld forwarded; "
              "slowest update() call %.3f ms\n",
              flooded, frames, static_cast<long long>(forwarded), timer.worst_ms());
  EXPECT_GE(flooded, 2000);
  EXPECT_GE(frames, 20);
  EXPECT_EQ(forwarded, 0);  // a wrong token never becomes a ScenarioControl
  EXPECT_LT(timer.worst_ms(), 1000.0);
  // The good client's own command still goes through after the flood.
  const std::string ok = R"({"type":"command","id":99,"token":"right-token","command":"SetSpeed","argument":"0.5"})";
  EXPECT_FALSE(good.send(ok, false, 0, 5000ms));
  EXPECT_TRUE(good.read_containing(R"("id":99)", 10000ms));
  node.pump();
  probe.poll();
  EXPECT_EQ(forwarded, 1);
  server.stop();
}

TEST(WebAbuse, TenMegabyteMessagesAreCutOffWhileOthersAreServed) {
  web::WebServer server(site_options());
  ASSERT_TRUE(server.start().ok());
  Client good(server.http_port());
  ASSERT_TRUE(good.connected());
  ASSERT_TRUE(good.read_containing(R"("type":"hello")", 10000ms));
  const std::string ten_mb(10u << 20, 'z');
  struct Case {
    const char* name;
    bool binary;
    std::size_t fragment;
  };
  CallTimer timer;
  int cases = 0;
  for (const Case c : {Case{"one 10 MB text frame", false, 0}, Case{"10 MB in 64 KB fragments", false, 64 * 1024},
                       Case{"one 10 MB binary frame", true, 0}}) {
    SCOPED_TRACE(c.name);
    std::atomic<bool> finished{false};
    beast::error_code write_error;
    websocket::close_reason reason;
    std::thread attacker([&] {
      Client big(server.http_port());
      if (big.connected()) {
        write_error = big.send(ten_mb, c.binary, c.fragment, 20000ms);
        while (big.read(3000ms)) {
        }
        reason = big.close_reason();
      }
      finished = true;
    });
    // The good client is served while the attacker pushes its megabytes.
    int frames = 0;
    while (!finished) frames += frames_seen_by(good, server, 100ms, timer);
    attacker.join();
    frames += frames_seen_by(good, server, 300ms, timer);
    std::printf("%s: write ended with '%s', close code %d; the good client got %d frames meanwhile\n", c.name,
                write_error.message().c_str(), static_cast<int>(reason.code), frames);
    // The server stops the message at its 1 MiB limit and closes with 1009; the close
    // frame is often lost to the reset of a connection we were still writing to, so
    // a write cut short by the peer (not by our timeout) counts too.
    const bool cut_by_server = reason.code == websocket::close_code::too_big ||
                               write_error == net::error::broken_pipe ||
                               write_error == net::error::connection_reset ||
                               write_error == websocket::error::closed;
    EXPECT_TRUE(cut_by_server) << write_error.message();
    EXPECT_GT(frames, 0);
    ++cases;
  }
  EXPECT_EQ(cases, 3);
  // Still serving: a new client gets its hello.
  Client late(server.http_port());
  ASSERT_TRUE(late.connected());
  EXPECT_TRUE(late.read_containing(R"("type":"hello")", 10000ms));
  EXPECT_LT(timer.worst_ms(), 1000.0);
  server.stop();
}

// The per-client rate limit (server.hpp "Rate limit"), over real sockets. The refill
// is so slow (one message per 100 s) that the counts are exact whatever the load.
TEST(WebRateLimit, FlooderIsAnsweredRateLimitedThenClosedWhileAnotherClientIsServed) {
  auto options = site_options();
  options.client_rate_hz = 0.01;
  options.client_burst = 10;
  web::WebServer server(options);
  std::atomic<int> handled_flood{0}, handled_good{0};
  server.set_message_handler([&](std::string_view text) -> std::string {
    if (text.find("flood") != std::string_view::npos) ++handled_flood;
    if (text.find("good") != std::string_view::npos) ++handled_good;
    return json{{"type", "reply"}, {"ok", true}, {"echo", std::string(text)}}.dump();
  });
  ASSERT_TRUE(server.start().ok());
  Client good(server.http_port());
  ASSERT_TRUE(good.connected());
  ASSERT_TRUE(good.read_containing(R"("type":"hello")", 10000ms));

  // A burst within the allowance: every message handled, no refusal.
  Client polite(server.http_port());
  ASSERT_TRUE(polite.connected());
  for (int i = 0; i < 10; ++i) ASSERT_FALSE(polite.send("flood-polite " + std::to_string(i), false, 0, 5000ms));
  int ok = 0;
  for (int i = 0; i < 10; ++i) ok += polite.read_containing(R"("ok":true)", 10000ms).has_value();
  EXPECT_EQ(ok, 10);
  // Three more: refused, the first answered "rate limited"; the client stays open.
  for (int i = 0; i < 3; ++i) ASSERT_FALSE(polite.send("flood-polite more", false, 0, 5000ms));
  const auto refused = polite.read_containing("rate limited", 10000ms);
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find(R"("ok":false)"), std::string::npos) << *refused;
  EXPECT_EQ(handled_flood.load(), 10);

  // A flooder from its own thread: 500 messages, never reading. It gets 10 handled
  // (its own bucket: the polite client's use does not count against it), then is closed.
  std::atomic<int> sent{0};
  std::atomic<bool> flood_closed{false};
  std::thread flooder([&] {
    Client flood(server.http_port());
    if (!flood.connected()) return;
    for (int i = 0; i < 500; ++i) {
      if (flood.send("flood " + std::to_string(i), false, 0, 5000ms)) break;
      ++sent;
    }
    // Drain until the server's close (or the reset that may replace it).
    for (int i = 0; i < 1000; ++i)
      if (!flood.read(3000ms)) break;
    flood_closed = flood.read_error().failed();
  });
  flooder.join();
  // Meanwhile and after, the good client's messages are all handled.
  for (int i = 0; i < 5; ++i) {
    ASSERT_FALSE(good.send("good " + std::to_string(i), false, 0, 5000ms));
    EXPECT_TRUE(good.read_containing("good " + std::to_string(i), 10000ms)) << i;
  }
  const auto stats = server.stats();
  std::printf("rate limit: flooder sent %d, %d handled in all from the flooding clients, %lld refused, "
              "%lld client(s) closed; good client %d/5 handled\n",
              sent.load(), handled_flood.load(), static_cast<long long>(stats.rate_limited),
              static_cast<long long>(stats.clients_rate_limited), handled_good.load());
  EXPECT_TRUE(flood_closed);
  EXPECT_EQ(handled_flood.load(), 20);  // 10 polite + 10 from the flooder's own bucket
  EXPECT_EQ(stats.clients_rate_limited, 1);
  EXPECT_GE(stats.rate_limited, 3 + 11);  // the polite client's 3, the flooder's 11 before its close
  EXPECT_EQ(handled_good.load(), 5);
  server.stop();
}

TEST(WebRateLimit, BucketRefillsAtTheConfiguredRate) {
  auto options = site_options();
  options.client_rate_hz = 20;  // one message every 50 ms
  options.client_burst = 1;
  web::WebServer server(options);
  std::atomic<int> handled{0};
  server.set_message_handler([&](std::string_view text) -> std::string {
    ++handled;
    return json{{"type", "reply"}, {"ok", true}, {"echo", std::string(text)}}.dump();
  });
  ASSERT_TRUE(server.start().ok());
  Client c(server.http_port());
  ASSERT_TRUE(c.connected());
  for (int i = 0; i < 3; ++i) {
    // Waiting at least 4 refill periods between messages: each one is admitted
    // however loaded the machine is (a slower machine only waits longer).
    std::this_thread::sleep_for(200ms);
    ASSERT_FALSE(c.send("m" + std::to_string(i), false, 0, 5000ms));
    EXPECT_TRUE(c.read_containing("\"m" + std::to_string(i) + "\"", 10000ms)) << i;
  }
  EXPECT_EQ(handled.load(), 3);
  EXPECT_EQ(server.stats().rate_limited, 0);
  server.stop();
}

TEST(WebRateLimit, FoxgloveClientsAreLimitedToo) {
  auto options = site_options();
  options.foxglove_port = 0;
  options.client_rate_hz = 0.01;
  options.client_burst = 2;
  web::WebServer server(options);
  ASSERT_TRUE(server.start().ok());
  Client fox(server.foxglove_port(), 0, "foxglove.websocket.v1");
  ASSERT_TRUE(fox.connected());
  for (int i = 0; i < 3; ++i)
    ASSERT_FALSE(fox.send(R"({"op":"unsubscribe","subscriptionIds":[)" + std::to_string(i) + "]}", false, 0, 5000ms));
  const auto status = fox.read_containing("rate limited", 10000ms);
  ASSERT_TRUE(status.has_value());
  EXPECT_NE(status->find(R"("op":"status")"), std::string::npos) << *status;
  EXPECT_EQ(server.stats().rate_limited, 1);
  server.stop();
}

// Boost.Beast implementation of WebServer (see server.hpp). Everything below runs in
// the single io thread except the public methods, which post into it.
#include "heed/web/server.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace heed::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;

std::string_view stream_key(Stream stream) {
  switch (stream) {
    case Stream::Attention: return "attention";
    case Stream::Joints: return "joints";
    case Stream::World: return "world";
    case Stream::Facts: return "facts";
    case Stream::Divergence: return "divergence";
    case Stream::Count: break;
  }
  return "?";
}

std::optional<std::string> ServerOptions::validate() const {
  boost::system::error_code ec;
  (void)net::ip::make_address(bind_address, ec);
  if (ec) return "web.bind_address = \"" + bind_address + "\": not an IP address";
  if (http_port < 0 || http_port > 65535)
    return "web.http_port = " + std::to_string(http_port) + ": must be in [0, 65535]";
  if (foxglove_port < -1 || foxglove_port > 65535)
    return "web.foxglove_port = " + std::to_string(foxglove_port) + ": must be in [-1, 65535]";
  if (!(stream_rate_hz > 0 && stream_rate_hz <= 1000))
    return "web.stream_rate_hz = " + std::to_string(stream_rate_hz) + ": must be in (0, 1000]";
  if (client_unacked_frames < 0)
    return "web.client_unacked_frames = " + std::to_string(client_unacked_frames) + ": must be >= 0";
  if (client_queue_frames < 1)
    return "web.client_queue_frames = " + std::to_string(client_queue_frames) + ": must be >= 1";
  if (max_message_bytes < 64 || max_frame_bytes < max_message_bytes)
    return "max_message_bytes must be >= 64 and <= max_frame_bytes";
  if (!(client_rate_hz >= 0))
    return "web.client_rate_hz = " + std::to_string(client_rate_hz) + ": must be >= 0";
  if (client_burst < 1) return "web.client_burst = " + std::to_string(client_burst) + ": must be >= 1";
  return std::nullopt;
}

namespace {

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string_view mime_type(const std::filesystem::path& path) {
  const auto ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".md") return "text/markdown; charset=utf-8";
  if (ext == ".map") return "application/json";
  return "application/octet-stream";
}

// Maps a request target to a file under root, refusing anything that escapes it.
std::optional<std::filesystem::path> resolve(const std::filesystem::path& root,
                                             std::string_view target) {
  if (root.empty()) return std::nullopt;
  const auto query = target.find_first_of("?#");
  if (query != std::string_view::npos) target = target.substr(0, query);
  if (target.empty() || target.front() != '/') return std::nullopt;
  if (target.find("..") != std::string_view::npos || target.find('\\') != std::string_view::npos ||
      target.find('\0') != std::string_view::npos)
    return std::nullopt;
  std::filesystem::path path = root / std::filesystem::path(std::string(target.substr(1)));
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) path /= "index.html";
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  return path;
}

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream out;
  out << in.rdbuf();
  return std::move(out).str();
}

struct Outgoing {
  std::shared_ptr<const std::string> data;
  bool binary = false;
  bool droppable = false;
  std::int64_t seq = 0;  // a dashboard frame's seq (0: not a frame)
  std::shared_ptr<const std::string> ticks;  // a frame's ticks, comma-joined (ack flow control)
};

enum class Kind : std::uint8_t { Dashboard, Foxglove };

}  // namespace

class WsSession;

struct WebServer::Impl : std::enable_shared_from_this<WebServer::Impl> {
  explicit Impl(ServerOptions o) : options(std::move(o)), frame_timer(ioc) {}

  ServerOptions options;
  net::io_context ioc;
  std::optional<tcp::acceptor> http_acceptor;
  std::optional<tcp::acceptor> foxglove_acceptor;
  net::steady_timer frame_timer;
  std::thread thread;
  MessageHandler handler;
  std::atomic<int> http_port{-1};
  std::atomic<int> fox_port{-1};
  bool running = false;

  // io-thread state
  std::set<std::shared_ptr<WsSession>> sessions;
  std::array<std::string, kStreamCount> latest;
  std::array<bool, kStreamCount> changed{};
  std::vector<std::string> ticks;
  std::string last_status;
  std::string info = "{}";
  std::string schemas = "{}";
  std::int64_t seq = 0;
  std::string session_id;
  struct FoxLatest {
    std::int64_t log_time = 0;
    std::string json;
    bool changed = false;
  };
  std::map<std::uint32_t, FoxLatest> fox_latest;
  std::map<std::uint32_t, const FoxgloveChannel*> fox_channels;

  mutable std::mutex stats_mutex;
  ServerStats stats;

  void count(std::int64_t ServerStats::*field, std::int64_t n = 1) {
    std::lock_guard lock(stats_mutex);
    stats.*field += n;
  }

  bool origin_allowed(Kind kind, std::string_view origin, int port) const {
    if (origin.empty()) return true;
    const std::string p = std::to_string(port);
    if (origin == "http://127.0.0.1:" + p || origin == "http://localhost:" + p) return true;
    const auto& extra = kind == Kind::Dashboard ? options.allowed_origins : options.foxglove_origins;
    if (kind == Kind::Foxglove &&
        (origin.starts_with("http://127.0.0.1") || origin.starts_with("http://localhost")))
      return true;
    for (const auto& o : extra) {
      if (o == origin) return true;
    }
    return false;
  }

  void schedule_frame();
  void on_frame_tick();
  void broadcast(Kind kind, const Outgoing& out);
  std::string hello_text() const;
  std::string server_info_text() const;
  std::string advertise_text() const;
  void foxglove_send(std::uint32_t channel, std::int64_t log_time, const std::string& json_text);
};

namespace {

// --- WebSocket session ------------------------------------------------------------

}  // namespace

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, WebServer::Impl& impl, Kind kind)
      : ws_(std::move(socket)), impl_(impl), kind_(kind) {}

  Kind kind() const { return kind_; }

  void accept(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    const Kind kind = kind_;
    ws_.set_option(websocket::stream_base::decorator([kind](websocket::response_type& res) {
      res.set(http::field::server, "heed-web");
      if (kind == Kind::Foxglove) res.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws_.read_message_max(impl_.options.max_frame_bytes);
    ws_.async_accept(request, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }

  // Queues a message under the back-pressure policy of server.hpp.
  void send(const Outgoing& out) {
    if (!open_) return;
    const auto limit = static_cast<std::size_t>(impl_.options.client_queue_frames);
    const int window = impl_.options.client_unacked_frames;
    if (out.droppable && out.seq > 0 && acked_seq_ >= 0 && window > 0 && sent_seq_ - acked_seq_ >= window) {
      // The client has not caught up with what is in flight: hold this frame back
      // rather than queue it behind the backlog (ack flow control, server.hpp). Its
      // ticks go with the next frame this client gets, which carries every stream.
      if (out.ticks && !out.ticks->empty()) {
        if (held_ticks_.size() + out.ticks->size() > kMaxHeldTicksBytes) {
          held_ticks_.clear();  // a client stalled this long loses the oldest ticks
          ++dropped_since_notice_;
          ++dropped_total_;
          impl_.count(&ServerStats::frames_dropped);
        }
        held_ticks_ += (held_ticks_.empty() ? "" : ",") + *out.ticks;
      }
      held_back_ = true;
      impl_.count(&ServerStats::frames_coalesced);
      return;
    }
    if (out.seq > 0) sent_seq_ = out.seq;
    if (out.seq > 0 && held_back_) {
      // The first frame after frames were held back: every stream's latest value and
      // all the ticks since the last frame this client got.
      std::string ticks = std::move(held_ticks_);
      if (out.ticks && !out.ticks->empty()) ticks += (ticks.empty() ? "" : ",") + *out.ticks;
      held_ticks_.clear();
      held_back_ = false;
      Outgoing full = out;
      full.data = std::make_shared<const std::string>(full_frame(out.seq, ticks));
      queue_frame(full, limit);
      return;
    }
    queue_frame(out, limit);
  }

  // A frame with the latest value of every stream (a new client's first frame, and
  // the first after frames were held back).
  std::string full_frame(std::int64_t seq, const std::string& ticks) const {
    std::string frame = R"({"type":"frame","seq":)" + std::to_string(seq) + R"(,"sent_ns":)" + std::to_string(wall_ns());
    for (int s = 0; s < kStreamCount; ++s) {
      if (impl_.latest[static_cast<std::size_t>(s)].empty()) continue;
      frame += ",\"" + std::string(stream_key(static_cast<Stream>(s))) +
               "\":" + impl_.latest[static_cast<std::size_t>(s)];
    }
    frame += ",\"ticks\":[" + ticks + "]}";
    return frame;
  }

 private:
  void queue_frame(const Outgoing& out, std::size_t limit) {
    if (out.droppable) {
      std::size_t droppable = 0;
      for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) droppable += queue_[i].droppable;
      if (droppable >= limit) {
        for (auto it = queue_.begin() + (writing_ ? 1 : 0); it != queue_.end(); ++it) {
          if (it->droppable) {
            queue_.erase(it);
            ++dropped_since_notice_;
            ++dropped_total_;
            impl_.count(&ServerStats::frames_dropped);
            break;
          }
        }
      }
    } else if (queue_.size() > 16 * limit + 16) {
      impl_.count(&ServerStats::clients_cut_off);
      close("too slow: send queue overflow");
      return;
    }
    queue_.push_back(out);
    if (!writing_) do_write();
  }

 public:
  void close(std::string reason) {
    if (!open_) return;
    open_ = false;
    queue_.clear();
    auto self = shared_from_this();
    impl_.sessions.erase(self);
    ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, reason),
                    [self](beast::error_code) {});
  }

  // Foxglove subscriptions: subscription id -> channel id.
  std::map<std::uint32_t, std::uint32_t> subscriptions;

 private:
  // Rate limit state (admit()).
  bool bucket_started_ = false;
  double tokens_ = 0.0;
  std::chrono::steady_clock::time_point refilled_at_{};
  int refused_in_row_ = 0;

  void on_accept(beast::error_code ec) {
    if (ec) return;
    open_ = true;
    impl_.sessions.insert(shared_from_this());
    if (kind_ == Kind::Dashboard) {
      impl_.count(&ServerStats::dashboard_clients);
      send({std::make_shared<const std::string>(impl_.hello_text()), false, false});
      if (!impl_.last_status.empty()) {
        send({std::make_shared<const std::string>(
                  R"({"type":"status","status":)" + impl_.last_status + "}"),
              false, false});
      }
      // The latest of every stream at once, so a new page draws immediately. It
      // carries the current seq, so the client's acknowledgement of it counts.
      send({std::make_shared<const std::string>(full_frame(impl_.seq, "")), false, true, impl_.seq});
    } else {
      impl_.count(&ServerStats::foxglove_clients);
      send({std::make_shared<const std::string>(impl_.server_info_text()), false, false});
      send({std::make_shared<const std::string>(impl_.advertise_text()), false, false});
    }
    do_read();
  }

  void do_read() {
    ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t bytes) {
    if (ec) {
      open_ = false;
      impl_.sessions.erase(shared_from_this());
      return;
    }
    std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(bytes);
    const bool was_text = ws_.got_text();
    if (open_ && kind_ == Kind::Dashboard && was_text && fresh_ack(text)) {
      // Handled: an ack of a frame not yet acknowledged is flow control, bounded by
      // the frames this server sent, and not counted against the rate limit.
    } else if (open_ && admit()) {
      if (kind_ == Kind::Dashboard) {
        handle_dashboard(text, was_text);
      } else {
        handle_foxglove(text, was_text);
      }
    }
    if (open_) do_read();
  }

  void reply(std::string text) {
    send({std::make_shared<const std::string>(std::move(text)), false, false});
  }

  // An ack ({"type":"ack","seq":N}) of a frame sent and not yet acknowledged:
  // records it and returns true. Anything else (a stale or malformed ack too) goes the
  // way of every other message.
  bool fresh_ack(const std::string& text) {
    if (text.size() > 64 || text.find("\"ack\"") == std::string::npos) return false;
    const json j = json::parse(text, nullptr, false);
    if (!j.is_object() || j.value("type", "") != "ack") return false;
    const auto seq = j.find("seq");
    if (seq == j.end() || !seq->is_number_integer()) return false;
    const auto n = seq->get<std::int64_t>();
    if (n <= acked_seq_ || n > sent_seq_) return false;
    acked_seq_ = n;
    return true;
  }

  // The rate limit (server.hpp): true when this message may be handled.
  bool admit() {
    const double rate = impl_.options.client_rate_hz;
    if (rate <= 0) return true;
    const double burst = impl_.options.client_burst;
    const auto now = std::chrono::steady_clock::now();
    if (!bucket_started_) {
      bucket_started_ = true;
      tokens_ = burst;
    } else {
      tokens_ = std::min(burst, tokens_ + std::chrono::duration<double>(now - refilled_at_).count() * rate);
    }
    refilled_at_ = now;
    if (tokens_ >= 1.0) {
      tokens_ -= 1.0;
      refused_in_row_ = 0;
      return true;
    }
    ++refused_in_row_;
    impl_.count(&ServerStats::rate_limited);
    char why[128];
    std::snprintf(why, sizeof why, "rate limited: more than %g messages/s (burst %d)", rate,
                  impl_.options.client_burst);
    if (refused_in_row_ > impl_.options.client_burst) {
      impl_.count(&ServerStats::clients_rate_limited);
      close(why);
    } else if (refused_in_row_ == 1) {
      if (kind_ == Kind::Dashboard) reply(json{{"type", "reply"}, {"ok", false}, {"reason", why}}.dump());
      else fox_status(1, why);
    }
    return false;
  }

  void handle_dashboard(const std::string& text, bool was_text) {
    if (!was_text) {
      reply(R"({"type":"reply","ok":false,"reason":"binary messages are not accepted"})");
      return;
    }
    if (text.size() > impl_.options.max_message_bytes) {
      reply(json{{"type", "reply"},
                 {"ok", false},
                 {"reason", "message of " + std::to_string(text.size()) + " bytes exceeds the " +
                                std::to_string(impl_.options.max_message_bytes) + "-byte limit"}}
                .dump());
      return;
    }
    if (text.find("\"ack\"") != std::string::npos) {
      const json j = json::parse(text, nullptr, false);
      if (j.is_object() && j.value("type", "") == "ack") {
        // Flow control, not a command: no token, no reply unless malformed.
        const auto seq = j.find("seq");
        if (seq == j.end() || !seq->is_number_integer() || seq->get<std::int64_t>() < 0) {
          reply(R"({"type":"reply","ok":false,"reason":"ack: \"seq\" must be the integer seq of a frame"})");
        } else {
          acked_seq_ = std::min(seq->get<std::int64_t>(), sent_seq_);
        }
        return;
      }
    }
    if (!impl_.handler) {
      reply(R"({"type":"reply","ok":false,"reason":"this server takes no commands"})");
      return;
    }
    auto answer = impl_.handler(text);
    if (!answer.empty()) reply(std::move(answer));
  }

  void fox_status(int level, const std::string& message) {
    reply(json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  void handle_foxglove(const std::string& text, bool was_text) {
    if (!was_text) {
      fox_status(2, "binary client messages are not supported");
      return;
    }
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      fox_status(2, "malformed message: expected a JSON object with \"op\"");
      return;
    }
    const std::string op = j["op"];
    try {
      if (op == "subscribe") {
        for (const auto& s : j.at("subscriptions")) {
          const auto id = s.at("id").get<std::uint32_t>();
          const auto channel = s.at("channelId").get<std::uint32_t>();
          if (!impl_.fox_channels.contains(channel)) {
            fox_status(2, "subscribe: no channel " + std::to_string(channel));
            continue;
          }
          subscriptions[id] = channel;
          // Send the latest sample of the channel at once.
          const auto it = impl_.fox_latest.find(channel);
          if (it != impl_.fox_latest.end() && !it->second.json.empty())
            send_data(id, it->second.log_time, it->second.json);
        }
      } else if (op == "unsubscribe") {
        for (const auto& id : j.at("subscriptionIds")) subscriptions.erase(id.get<std::uint32_t>());
      } else {
        fox_status(1, "unsupported op \"" + op + "\"");
      }
    } catch (const json::exception& e) {
      fox_status(2, op + ": " + e.what());
    }
  }

 public:
  void send_data(std::uint32_t subscription, std::int64_t log_time, const std::string& payload) {
    auto data = std::make_shared<std::string>();
    data->resize(1 + 4 + 8);
    (*data)[0] = 0x01;
    for (int i = 0; i < 4; ++i) (*data)[1 + static_cast<std::size_t>(i)] = static_cast<char>((subscription >> (8 * i)) & 0xff);
    const auto t = static_cast<std::uint64_t>(log_time);
    for (int i = 0; i < 8; ++i) (*data)[5 + static_cast<std::size_t>(i)] = static_cast<char>((t >> (8 * i)) & 0xff);
    *data += payload;
    send({std::move(data), true, true});
  }

 private:
  void do_write() {
    if (queue_.empty() || !open_) return;
    if (dropped_since_notice_ > 0 && kind_ == Kind::Dashboard) {
      queue_.push_front({std::make_shared<const std::string>(
                             R"({"type":"dropped","frames":)" + std::to_string(dropped_since_notice_) +
                             R"(,"total":)" + std::to_string(dropped_total_) + "}"),
                         false, false});
      dropped_since_notice_ = 0;
    }
    writing_ = true;
    const auto& front = queue_.front();
    ws_.text(!front.binary);
    ws_.async_write(net::buffer(*front.data),
                    beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t) {
    writing_ = false;
    if (ec) {
      open_ = false;
      queue_.clear();
      impl_.sessions.erase(shared_from_this());
      return;
    }
    impl_.count(&ServerStats::messages_sent);
    if (!queue_.empty()) queue_.pop_front();
    if (!queue_.empty()) do_write();
  }

  websocket::stream<beast::tcp_stream> ws_;
  WebServer::Impl& impl_;
  Kind kind_;
  beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;
  static constexpr std::size_t kMaxHeldTicksBytes = 1 << 20;
  std::int64_t sent_seq_ = 0;    // seq of the last frame queued for this client
  bool held_back_ = false;       // frames were held back since the last one queued
  std::string held_ticks_;       // their ticks, comma-joined
  std::int64_t acked_seq_ = -1;  // the client's last acknowledged frame; -1: it does not ack
  bool writing_ = false;
  bool open_ = false;
  std::int64_t dropped_since_notice_ = 0;
  std::int64_t dropped_total_ = 0;
};

namespace {

// --- HTTP session -----------------------------------------------------------------

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, WebServer::Impl& impl, Kind kind, int port)
      : stream_(std::move(socket)), impl_(impl), kind_(kind), port_(port) {}

  void run() { do_read(); }

 private:
  void do_read() {
    parser_.emplace();
    parser_->body_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    if (ec) return;
    auto request = parser_->release();
    if (websocket::is_upgrade(request)) {
      upgrade(std::move(request));
      return;
    }
    respond(handle(request));
  }

  void upgrade(http::request<http::string_body> request) {
    const std::string origin(request[http::field::origin].data(), request[http::field::origin].size());
    const auto protocols = request[http::field::sec_websocket_protocol];
    const std::string_view offered(protocols.data(), protocols.size());
    std::string refusal;
    if (!impl_.origin_allowed(kind_, origin, port_)) {
      refusal = "origin \"" + origin + "\" is not allowed";
    } else if (kind_ == Kind::Dashboard && request.target() != "/ws") {
      refusal = "no WebSocket at " + std::string(request.target().data(), request.target().size()) + " (use /ws)";
    } else if (kind_ == Kind::Foxglove && offered.find("foxglove.websocket.v1") == std::string_view::npos) {
      refusal = "subprotocol foxglove.websocket.v1 required";
    }
    if (!refusal.empty()) {
      impl_.count(&ServerStats::refused_upgrades);
      auto res = text_response(request, http::status::forbidden, refusal + "\n");
      res.keep_alive(false);
      respond(std::move(res));
      return;
    }
    stream_.expires_never();
    std::make_shared<WsSession>(stream_.release_socket(), impl_, kind_)->accept(std::move(request));
  }

  static http::response<http::string_body> text_response(
      const http::request<http::string_body>& req, http::status status, std::string body,
      std::string_view type = "text/plain; charset=utf-8") {
    http::response<http::string_body> res{status, req.version()};
    res.set(http::field::server, "heed-web");
    res.set(http::field::content_type, std::string(type));
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    res.body() = std::move(body);
    res.prepare_payload();
    return res;
  }

  http::response<http::string_body> handle(const http::request<http::string_body>& req) {
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return text_response(req, http::status::method_not_allowed, "only GET and HEAD\n");
    const std::string_view target(req.target().data(), req.target().size());
    if (kind_ == Kind::Foxglove)
      return text_response(req, http::status::upgrade_required,
                           "Foxglove WebSocket server (foxglove.websocket.v1)\n");
    if (target == "/api/info") return text_response(req, http::status::ok, impl_.info, "application/json");
    if (target == "/api/schemas")
      return text_response(req, http::status::ok, impl_.schemas, "application/json");
    std::optional<std::filesystem::path> path;
    static constexpr std::string_view vendor = "/vendor/";
    if (target.starts_with(vendor)) {
      // Only the packages the dashboard uses, not all of node_modules.
      const auto rest = target.substr(vendor.size());
      if (rest.starts_with("three/build/") || rest.starts_with("three/examples/jsm/") ||
          rest.starts_with("uplot/dist/"))
        path = resolve(impl_.options.vendor_root, target.substr(vendor.size() - 1));
    } else {
      path = resolve(impl_.options.static_root, target);
    }
    if (!path) return text_response(req, http::status::not_found, "not found\n");
    auto body = read_file(*path);
    if (!body) return text_response(req, http::status::not_found, "not readable\n");
    auto res = text_response(req, http::status::ok, std::move(*body), mime_type(*path));
    if (req.method() == http::verb::head) res.body().clear();
    return res;
  }

  void respond(http::response<http::string_body> res) {
    response_ = std::make_shared<http::response<http::string_body>>(std::move(res));
    http::async_write(stream_, *response_,
                      beast::bind_front_handler(&HttpSession::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t) {
    if (ec) return;
    if (!response_->keep_alive()) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    response_.reset();
    do_read();
  }

  beast::tcp_stream stream_;
  WebServer::Impl& impl_;
  Kind kind_;
  int port_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<http::response<http::string_body>> response_;
};

void accept_loop(WebServer::Impl& impl, tcp::acceptor& acceptor, Kind kind, int port) {
  acceptor.async_accept([&impl, &acceptor, kind, port](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // closed
    std::make_shared<HttpSession>(std::move(socket), impl, kind, port)->run();
    accept_loop(impl, acceptor, kind, port);
  });
}

}  // namespace

// --- Impl ---------------------------------------------------------------------------

void WebServer::Impl::schedule_frame() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / options.stream_rate_hz));
  frame_timer.expires_at(frame_timer.expiry() + period);
  frame_timer.async_wait([this](beast::error_code ec) {
    if (ec) return;
    on_frame_tick();
    schedule_frame();
  });
}

void WebServer::Impl::on_frame_tick() {
  // Dashboard: one frame text shared by every client.
  bool any = !ticks.empty();
  for (bool c : changed) any = any || c;
  if (any) {
    std::string frame = R"({"type":"frame","seq":)" + std::to_string(++seq) +
                        R"(,"sent_ns":)" + std::to_string(wall_ns());
    for (int s = 0; s < kStreamCount; ++s) {
      const auto i = static_cast<std::size_t>(s);
      if (!changed[i]) continue;
      changed[i] = false;
      frame += ",\"" + std::string(stream_key(static_cast<Stream>(s))) + "\":" + latest[i];
    }
    auto joined = std::make_shared<std::string>();
    for (std::size_t i = 0; i < ticks.size(); ++i) *joined += (i ? "," : "") + ticks[i];
    frame += ",\"ticks\":[" + *joined + "]}";
    ticks.clear();
    count(&ServerStats::frames_built);
    broadcast(Kind::Dashboard, {std::make_shared<const std::string>(std::move(frame)), false, true, seq, std::move(joined)});
  }
  // Foxglove: the latest of every rate-limited channel.
  for (auto& [channel, entry] : fox_latest) {
    if (!entry.changed) continue;
    entry.changed = false;
    foxglove_send(channel, entry.log_time, entry.json);
  }
}

void WebServer::Impl::broadcast(Kind kind, const Outgoing& out) {
  // Copy: send() may cut a client off, which erases it from the set.
  const std::vector<std::shared_ptr<WsSession>> targets(sessions.begin(), sessions.end());
  for (const auto& s : targets) {
    if (s->kind() == kind) s->send(out);
  }
}

void WebServer::Impl::foxglove_send(std::uint32_t channel, std::int64_t log_time,
                                    const std::string& json_text) {
  const std::vector<std::shared_ptr<WsSession>> targets(sessions.begin(), sessions.end());
  for (const auto& s : targets) {
    if (s->kind() != Kind::Foxglove) continue;
    for (const auto& [sub, ch] : s->subscriptions) {
      if (ch == channel) s->send_data(sub, log_time, json_text);
    }
  }
}

std::string WebServer::Impl::hello_text() const {
  return R"({"type":"hello","protocol":"heed.dashboard.v1","rate_hz":)" +
         json(options.stream_rate_hz).dump() + R"(,"queue_frames":)" +
         std::to_string(options.client_queue_frames) + R"(,"unacked_frames":)" +
         std::to_string(options.client_unacked_frames) + R"(,"max_message_bytes":)" +
         std::to_string(options.max_message_bytes) + R"(,"info":)" + info + "}";
}

std::string WebServer::Impl::server_info_text() const {
  return json{{"op", "serverInfo"},
              {"name", options.server_name},
              {"capabilities", json::array()},
              {"supportedEncodings", json::array()},
              {"metadata", json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string WebServer::Impl::advertise_text() const {
  json channels = json::array();
  for (const auto& c : options.foxglove_channels) {
    channels.push_back({{"id", c.id},
                        {"topic", c.topic},
                        {"encoding", "json"},
                        {"schemaName", c.schema_name},
                        {"schema", c.schema},
                        {"schemaEncoding", "jsonschema"}});
  }
  return json{{"op", "advertise"}, {"channels", channels}}.dump();
}

// --- WebServer ------------------------------------------------------------------------

WebServer::WebServer(ServerOptions options) : impl_(std::make_shared<Impl>(std::move(options))) {
  for (const auto& c : impl_->options.foxglove_channels) impl_->fox_channels[c.id] = &c;
  impl_->session_id = std::to_string(wall_ns());
}

WebServer::~WebServer() { stop(); }

void WebServer::set_message_handler(MessageHandler handler) { impl_->handler = std::move(handler); }

std::optional<std::string> WebServer::start() {
  if (impl_->running) return "already started";
  if (auto error = impl_->options.validate()) return error;
  auto& impl = *impl_;
  const auto address = net::ip::make_address(impl.options.bind_address);
  auto open = [&](std::optional<tcp::acceptor>& acceptor, int port,
                  const char* what) -> std::optional<std::string> {
    beast::error_code ec;
    acceptor.emplace(impl.ioc);
    const tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
    if (acceptor->open(endpoint.protocol(), ec); ec) return std::string(what) + ": " + ec.message();
    acceptor->set_option(net::socket_base::reuse_address(true), ec);
    if (acceptor->bind(endpoint, ec); ec)
      return std::string(what) + " " + impl.options.bind_address + ":" + std::to_string(port) +
             ": " + ec.message();
    if (acceptor->listen(net::socket_base::max_listen_connections, ec); ec)
      return std::string(what) + ": " + ec.message();
    return std::nullopt;
  };
  if (auto e = open(impl.http_acceptor, impl.options.http_port, "dashboard port")) return e;
  impl.http_port = impl.http_acceptor->local_endpoint().port();
  if (impl.options.foxglove_port >= 0) {
    if (auto e = open(impl.foxglove_acceptor, impl.options.foxglove_port, "Foxglove port")) return e;
    impl.fox_port = impl.foxglove_acceptor->local_endpoint().port();
  }
  accept_loop(impl, *impl.http_acceptor, Kind::Dashboard, impl.http_port);
  if (impl.foxglove_acceptor) accept_loop(impl, *impl.foxglove_acceptor, Kind::Foxglove, impl.fox_port);
  impl.frame_timer.expires_after(std::chrono::milliseconds(1));
  impl.schedule_frame();
  impl.running = true;
  impl.thread = std::thread([&impl] { impl.ioc.run(); });
  return std::nullopt;
}

void WebServer::stop() {
  auto& impl = *impl_;
  if (!impl.running) return;
  impl.running = false;
  net::post(impl.ioc, [&impl] {
    beast::error_code ec;
    impl.frame_timer.cancel();
    if (impl.http_acceptor) impl.http_acceptor->close(ec);
    if (impl.foxglove_acceptor) impl.foxglove_acceptor->close(ec);
    impl.sessions.clear();
    impl.ioc.stop();
  });
  impl.thread.join();
}

int WebServer::http_port() const { return impl_->http_port; }
int WebServer::foxglove_port() const { return impl_->fox_port; }

void WebServer::update(Stream stream, std::string json_text) {
  net::post(impl_->ioc, [impl = impl_, stream, j = std::move(json_text)]() mutable {
    const auto i = static_cast<std::size_t>(stream);
    impl->latest[i] = std::move(j);
    impl->changed[i] = true;
  });
}

void WebServer::append_tick(std::string json_text) {
  net::post(impl_->ioc, [impl = impl_, j = std::move(json_text)]() mutable {
    // Bound the backlog if frames are not being built (no timer): keep the newest.
    if (impl->ticks.size() > 4096) impl->ticks.erase(impl->ticks.begin());
    impl->ticks.push_back(std::move(j));
  });
}

void WebServer::event(std::string json_text) {
  net::post(impl_->ioc, [impl = impl_, j = std::move(json_text)] {
    impl->broadcast(Kind::Dashboard,
                    {std::make_shared<const std::string>(R"({"type":"event","event":)" + j + "}"),
                     false, false});
  });
}

void WebServer::status(std::string json_text) {
  net::post(impl_->ioc, [impl = impl_, j = std::move(json_text)]() mutable {
    impl->last_status = std::move(j);
    impl->broadcast(Kind::Dashboard,
                    {std::make_shared<const std::string>(R"({"type":"status","status":)" +
                                                         impl->last_status + "}"),
                     false, false});
  });
}

void WebServer::set_info(std::string json_text) {
  net::post(impl_->ioc, [impl = impl_, j = std::move(json_text)]() mutable { impl->info = std::move(j); });
}

void WebServer::set_schemas(std::string json_text) {
  net::post(impl_->ioc,
            [impl = impl_, j = std::move(json_text)]() mutable { impl->schemas = std::move(j); });
}

void WebServer::foxglove_publish(std::uint32_t channel, std::int64_t log_time_ns, std::string json_text) {
  net::post(impl_->ioc, [impl = impl_, channel, log_time_ns, j = std::move(json_text)]() mutable {
    const auto it = impl->fox_channels.find(channel);
    if (it == impl->fox_channels.end()) return;
    if (it->second->latest_only) {
      auto& entry = impl->fox_latest[channel];
      entry = {log_time_ns, std::move(j), true};
    } else {
      impl->fox_latest[channel] = {log_time_ns, j, false};
      impl->foxglove_send(channel, log_time_ns, j);
    }
  });
}

void WebServer::foxglove_new_session(std::string session_id) {
  net::post(impl_->ioc, [impl = impl_, id = std::move(session_id)]() mutable {
    if (id == impl->session_id) return;
    impl->session_id = std::move(id);
    impl->fox_latest.clear();
    impl->broadcast(Kind::Foxglove,
                    {std::make_shared<const std::string>(impl->server_info_text()), false, false});
  });
}

ServerStats WebServer::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  return impl_->stats;
}

}  // namespace heed::web

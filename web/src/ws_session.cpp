// Boost.Beast side of WsSession (ws_session.hpp): the handshake, reads, and the
// writes of its queue, one at a time.
#include "ws_session.hpp"

#include <algorithm>
#include <cstdio>

#include "ws_upgrade.hpp"

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket.hpp>

namespace heed::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;

bool WsAcceptPolicy::origin_allowed(std::string_view origin, int port) const {
  if (origin.empty()) return true;
  const std::string p = std::to_string(port);
  if (origin == "http://127.0.0.1:" + p || origin == "http://localhost:" + p) return true;
  if (any_local_port && (origin.starts_with("http://127.0.0.1") || origin.starts_with("http://localhost")))
    return true;
  return std::find(origins.begin(), origins.end(), origin) != origins.end();
}

namespace {

// True when the comma-separated list `offered` holds `protocol` as a whole token.
bool offers(std::string_view offered, std::string_view protocol) {
  while (!offered.empty()) {
    const auto comma = offered.find(',');
    std::string_view token = offered.substr(0, comma);
    offered = comma == std::string_view::npos ? std::string_view{} : offered.substr(comma + 1);
    while (!token.empty() && (token.front() == ' ' || token.front() == '\t')) token.remove_prefix(1);
    while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.remove_suffix(1);
    if (token == protocol) return true;
  }
  return false;
}

}  // namespace

WsAcceptance check_upgrade(const WsAcceptPolicy& policy, int port, std::string_view target,
                           std::string_view origin, std::string_view offered) {
  WsAcceptance result;
  if (!policy.origin_allowed(origin, port)) {
    result.refusal = "origin \"" + std::string(origin) + "\" is not allowed";
    return result;
  }
  if (!policy.path.empty() && target != policy.path) {
    result.refusal = "no WebSocket at " + std::string(target) + " (use " + policy.path + ")";
    return result;
  }
  if (!policy.subprotocols.empty()) {
    const auto chosen = std::find_if(policy.subprotocols.begin(), policy.subprotocols.end(),
                                     [offered](const std::string& p) { return offers(offered, p); });
    if (chosen == policy.subprotocols.end()) {
      result.refusal = "subprotocol";
      for (std::size_t i = 0; i < policy.subprotocols.size(); ++i)
        result.refusal += (i == 0 ? " " : " or ") + policy.subprotocols[i];
      result.refusal += " required";
      return result;
    }
    result.subprotocol = *chosen;
  }
  result.accepted = true;
  return result;
}

struct WsSession::Io {
  explicit Io(boost::asio::ip::tcp::socket socket) : ws(std::move(socket)) {}
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buffer;
};

WsSession::WsSession(WsLimits limits, SharedStats& stats) : limits_(limits), stats_(stats) {}

WsSession::~WsSession() = default;

void WsSession::start(Upgrade&& upgrade, const std::string& subprotocol) {
  io_ = std::make_unique<Io>(std::move(upgrade.socket));
  auto& ws = io_->ws;
  ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws.set_option(websocket::stream_base::decorator([subprotocol](websocket::response_type& res) {
    res.set(http::field::server, "heed-web");
    if (!subprotocol.empty()) res.set(http::field::sec_websocket_protocol, subprotocol);
  }));
  ws.read_message_max(limits_.max_frame_bytes);
  // Beast builds the response from the request at once: it need not outlive this call.
  ws.async_accept(upgrade.request,
                  [self = shared_from_this()](beast::error_code ec) { self->on_accept(!ec); });
}

bool WsSession::take_unmetered(const std::string&, bool) { return false; }

std::string WsSession::drop_notice(std::int64_t, std::int64_t) { return {}; }

void WsSession::on_accept(bool ok) {
  if (!ok) return;
  open_ = true;
  on_open();
  do_read();
}

void WsSession::do_read() {
  io_->ws.async_read(io_->buffer, [self = shared_from_this()](beast::error_code ec, std::size_t bytes) {
    self->on_read(!ec, bytes);
  });
}

void WsSession::on_read(bool ok, std::size_t bytes) {
  if (!ok) {
    end();
    return;
  }
  const std::string text = beast::buffers_to_string(io_->buffer.data());
  io_->buffer.consume(bytes);
  const bool is_text = io_->ws.got_text();
  if (open_ && take_unmetered(text, is_text)) {
    // Flow control: handled, and not counted against the rate limit.
  } else if (open_ && admit()) {
    on_message(text, is_text);
  }
  if (open_) do_read();
}

// The rate limit (server.hpp): a token bucket of `burst` messages refilled at
// `rate_hz`; true when this message may be handled.
bool WsSession::admit() {
  const double rate = limits_.rate_hz;
  if (rate <= 0) return true;
  const double burst = limits_.burst;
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
  stats_.add(&ServerStats::rate_limited);
  char why[128];
  std::snprintf(why, sizeof why, "rate limited: more than %g messages/s (burst %d)", rate, limits_.burst);
  if (refused_in_row_ > limits_.burst) {
    stats_.add(&ServerStats::clients_rate_limited);
    close(why);
  } else if (refused_in_row_ == 1) {
    on_rate_limited(why);
  }
  return false;
}

void WsSession::send(WsMessage message) {
  if (!open_) return;
  const std::size_t limit = limits_.queue_messages;
  const auto first = queue_.begin() + (writing_ ? 1 : 0);  // the front is being written
  if (message.droppable) {
    const auto droppable = std::count_if(first, queue_.end(), [](const WsMessage& m) { return m.droppable; });
    if (static_cast<std::size_t>(droppable) >= limit) {
      queue_.erase(std::find_if(first, queue_.end(), [](const WsMessage& m) { return m.droppable; }));
      count_dropped();
    }
  } else if (queue_.size() > 16 * limit + 16) {
    stats_.add(&ServerStats::clients_cut_off);
    close("too slow: send queue overflow");
    return;
  }
  queue_.push_back(std::move(message));
  if (!writing_) do_write();
}

void WsSession::count_dropped() {
  ++dropped_since_notice_;
  ++dropped_total_;
  stats_.add(&ServerStats::frames_dropped);
}

void WsSession::close(const std::string& reason) {
  if (!open_) return;
  auto self = shared_from_this();
  end();
  io_->ws.async_close(websocket::close_reason(websocket::close_code::policy_error, reason),
                      [self](beast::error_code) {});
}

void WsSession::end() {
  if (!open_) return;
  open_ = false;
  // Everything but a message being written, whose bytes the write still reads.
  queue_.erase(queue_.begin() + (writing_ ? 1 : 0), queue_.end());
  on_closed();
}

void WsSession::do_write() {
  if (queue_.empty() || !open_) return;
  if (dropped_since_notice_ > 0) {
    auto notice = drop_notice(dropped_since_notice_, dropped_total_);
    if (!notice.empty()) {
      queue_.push_front({std::make_shared<const std::string>(std::move(notice)), false, false});
      dropped_since_notice_ = 0;
    }
  }
  writing_ = true;
  const auto& front = queue_.front();
  io_->ws.text(!front.binary);
  io_->ws.async_write(boost::asio::buffer(*front.data),
                      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(!ec); });
}

void WsSession::on_write(bool ok) {
  writing_ = false;
  if (!ok) {
    end();
    return;
  }
  stats_.add(&ServerStats::messages_sent);
  if (!queue_.empty()) queue_.pop_front();
  if (!queue_.empty()) do_write();
}

}  // namespace heed::web

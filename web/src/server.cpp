// WebServer (server.hpp): the io thread, the two ports and the frame timer. The units
// it wires together: http_static (the HTTP side of both ports), ws_session (one
// WebSocket connection: back pressure, rate limit, accept checks), dashboard_protocol
// and foxglove_protocol (what each port serves). The public methods post into the io
// thread, where everything else runs.
#include "heed/web/server.hpp"

#include <chrono>
#include <thread>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>

#include "dashboard_protocol.hpp"
#include "foxglove_protocol.hpp"
#include "http_static.hpp"
#include "server_stats.hpp"

namespace heed::web {

namespace net = boost::asio;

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

Status ServerOptions::validate() const {
  boost::system::error_code ec;
  (void)net::ip::make_address(bind_address, ec);
  if (ec) return Error{"web.bind_address = \"" + bind_address + "\": not an IP address"};
  if (http_port < 0 || http_port > 65535)
    return Error{"web.http_port = " + std::to_string(http_port) + ": must be in [0, 65535]"};
  if (foxglove_port < -1 || foxglove_port > 65535)
    return Error{"web.foxglove_port = " + std::to_string(foxglove_port) + ": must be in [-1, 65535]"};
  if (!(stream_rate_hz > 0 && stream_rate_hz <= 1000))
    return Error{"web.stream_rate_hz = " + std::to_string(stream_rate_hz) + ": must be in (0, 1000]"};
  if (client_unacked_frames < 0)
    return Error{"web.client_unacked_frames = " + std::to_string(client_unacked_frames) + ": must be >= 0"};
  if (client_queue_frames < 1)
    return Error{"web.client_queue_frames = " + std::to_string(client_queue_frames) + ": must be >= 1"};
  if (max_message_bytes < 64 || max_frame_bytes < max_message_bytes)
    return Error{"max_message_bytes must be >= 64 and <= max_frame_bytes"};
  if (!(client_rate_hz >= 0))
    return Error{"web.client_rate_hz = " + std::to_string(client_rate_hz) + ": must be >= 0"};
  if (client_burst < 1) return Error{"web.client_burst = " + std::to_string(client_burst) + ": must be >= 1"};
  return {};
}

// Members in destruction order: the listeners and protocols (which hold sessions)
// go before the io_context they use.
struct WebServer::Impl {
  explicit Impl(ServerOptions o)
      : options(std::move(o)),
        frame_timer(ioc),
        dashboard(options, stats),
        foxglove(options, stats),
        http_listener(ioc, dashboard, stats),
        foxglove_listener(ioc, foxglove, stats) {}

  // Every 1 / stream_rate_hz: a dashboard frame, and the latest Foxglove samples.
  void schedule_frame() {
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / options.stream_rate_hz));
    frame_timer.expires_at(frame_timer.expiry() + period);
    frame_timer.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      dashboard.send_frame();
      foxglove.send_latest();
      schedule_frame();
    });
  }

  ServerOptions options;
  SharedStats stats;
  net::io_context ioc;
  net::steady_timer frame_timer;
  DashboardProtocol dashboard;
  FoxgloveProtocol foxglove;
  HttpListener http_listener;
  HttpListener foxglove_listener;  // opened when foxglove_port >= 0
  std::thread thread;
  std::atomic<int> http_port{-1};
  std::atomic<int> foxglove_port{-1};
  bool running = false;
};

WebServer::WebServer(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

WebServer::~WebServer() { stop(); }

void WebServer::set_message_handler(MessageHandler handler) { impl_->dashboard.set_handler(std::move(handler)); }

Status WebServer::start() {
  auto& impl = *impl_;
  if (impl.running) return Error{"already started"};
  if (auto s = impl.options.validate(); !s) return s;
  const auto& address = impl.options.bind_address;
  if (auto s = impl.http_listener.open(address, impl.options.http_port, "dashboard port"); !s) return s;
  impl.http_port = impl.http_listener.port();
  if (impl.options.foxglove_port >= 0) {
    if (auto s = impl.foxglove_listener.open(address, impl.options.foxglove_port, "Foxglove port"); !s) return s;
    impl.foxglove_port = impl.foxglove_listener.port();
    impl.foxglove_listener.start();
  }
  impl.http_listener.start();
  impl.frame_timer.expires_after(std::chrono::milliseconds(1));
  impl.schedule_frame();
  impl.running = true;
  impl.thread = std::thread([&impl] { impl.ioc.run(); });
  return {};
}

void WebServer::stop() {
  auto& impl = *impl_;
  if (!impl.running) return;
  impl.running = false;
  net::post(impl.ioc, [&impl] {
    impl.frame_timer.cancel();
    impl.http_listener.close();
    impl.foxglove_listener.close();
    impl.dashboard.stop();
    impl.foxglove.stop();
    impl.ioc.stop();
  });
  impl.thread.join();
}

int WebServer::http_port() const { return impl_->http_port; }
int WebServer::foxglove_port() const { return impl_->foxglove_port; }

// The work posted below holds a plain pointer to the state: the io thread that runs it
// is joined (stop) before the state goes, and work it never ran (posted after stop, or
// to a server never started) is dropped with the io_context. A shared pointer there
// would keep the state alive from its own queue for ever.
void WebServer::update(Stream stream, std::string json) {
  net::post(impl_->ioc, [impl = impl_.get(), stream, j = std::move(json)]() mutable {
    impl->dashboard.update(stream, std::move(j));
  });
}

void WebServer::append_tick(std::string json) {
  net::post(impl_->ioc, [impl = impl_.get(), j = std::move(json)]() mutable { impl->dashboard.append_tick(std::move(j)); });
}

void WebServer::event(std::string json) {
  net::post(impl_->ioc, [impl = impl_.get(), j = std::move(json)] { impl->dashboard.event(j); });
}

void WebServer::status(std::string json) {
  net::post(impl_->ioc, [impl = impl_.get(), j = std::move(json)]() mutable { impl->dashboard.status(std::move(j)); });
}

void WebServer::set_info(std::string json) {
  net::post(impl_->ioc, [impl = impl_.get(), j = std::move(json)]() mutable { impl->dashboard.set_info(std::move(j)); });
}

void WebServer::set_schemas(std::string json) {
  net::post(impl_->ioc, [impl = impl_.get(), j = std::move(json)]() mutable { impl->dashboard.set_schemas(std::move(j)); });
}

void WebServer::foxglove_publish(std::uint32_t channel, std::int64_t log_time_ns, std::string json) {
  net::post(impl_->ioc, [impl = impl_.get(), channel, log_time_ns, j = std::move(json)]() mutable {
    impl->foxglove.publish(channel, log_time_ns, std::move(j));
  });
}

void WebServer::foxglove_new_session(std::string session_id) {
  net::post(impl_->ioc, [impl = impl_.get(), id = std::move(session_id)]() mutable {
    impl->foxglove.new_session(std::move(id));
  });
}

ServerStats WebServer::stats() const { return impl_->stats.get(); }

}  // namespace heed::web

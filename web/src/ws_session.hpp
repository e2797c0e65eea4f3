// One WebSocket connection, whatever protocol it speaks: the accept checks (origin,
// path, subprotocol), the send queue and its back-pressure policy, and the inbound
// rate limit, as server.hpp describes them. A protocol derives from WsSession and
// fills in the hooks (dashboard_protocol.cpp, foxglove_protocol.cpp). Everything here
// runs in the server's io thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "heed/web/server.hpp"
#include "server_stats.hpp"

namespace heed::web {

// One outgoing message.
struct WsMessage {
  std::shared_ptr<const std::string> data;
  bool binary = false;
  bool droppable = false;  // a high-rate sample: back pressure may drop it
};

// Who may open a session on a port, checked on the HTTP upgrade request.
struct WsAcceptPolicy {
  // Besides http://127.0.0.1:<port> and http://localhost:<port> (and a request without
  // Origin, not a browser): local origins on any port, and these exact origins.
  bool any_local_port = false;
  std::vector<std::string> origins;
  std::string path;                       // the only target accepted; empty: any
  std::vector<std::string> subprotocols;  // one must be offered, first preferred; empty: none answered

  [[nodiscard]] bool origin_allowed(std::string_view origin, int port) const;
};

// An upgrade request checked against a policy: accepted with the subprotocol to
// answer (empty: none), or refused with the reason.
struct WsAcceptance {
  bool accepted = false;
  std::string subprotocol;
  std::string refusal;
};
// `offered`: the request's Sec-WebSocket-Protocol value (comma-separated).
[[nodiscard]] WsAcceptance check_upgrade(const WsAcceptPolicy& policy, int port, std::string_view target,
                                         std::string_view origin, std::string_view offered);

// Per-session limits.
struct WsLimits {
  std::size_t queue_messages = 64;  // droppable messages queued at most
  std::size_t max_frame_bytes = 1 << 20;  // a larger inbound message closes the connection (1009)
  double rate_hz = 100.0;  // inbound messages per second; 0 = no limit
  int burst = 200;

  // client_queue_frames, max_frame_bytes, client_rate_hz, client_burst.
  static WsLimits from(const ServerOptions& options) {
    return {static_cast<std::size_t>(options.client_queue_frames), options.max_frame_bytes, options.client_rate_hz,
            options.client_burst};
  }
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  struct Upgrade;  // the socket and its upgrade request (ws_upgrade.hpp)

  WsSession(WsLimits limits, SharedStats& stats);
  virtual ~WsSession();
  WsSession(const WsSession&) = delete;
  WsSession& operator=(const WsSession&) = delete;

  // Completes the handshake, answering with `subprotocol` (empty: none); then calls
  // on_open() and reads.
  void start(Upgrade&& upgrade, const std::string& subprotocol);

  // Queues a message. Back pressure: a droppable message beyond limits.queue_messages
  // replaces the oldest queued droppable one (the client is told with drop_notice());
  // a backlog of others beyond 16 times the bound closes the session.
  void send(WsMessage message);
  // Closes with a policy error carrying `reason`.
  void close(const std::string& reason);
  bool is_open() const { return open_; }

 protected:
  // The protocol's hooks, called in the io thread.
  virtual void on_open() = 0;    // the handshake is done
  virtual void on_closed() = 0;  // the session ended (closed, lost, too slow); once, after on_open
  // A message taken before the rate limit (flow control bounded by what the server
  // sent); true when handled.
  virtual bool take_unmetered(const std::string& text, bool is_text);
  virtual void on_message(const std::string& text, bool is_text) = 0;  // admitted by the rate limit
  virtual void on_rate_limited(const std::string& reason) = 0;  // the first refusal of a run
  // The message telling the client it lost `since` messages since the last notice
  // (`total` in all), sent ahead of the queue; empty: the protocol has none.
  virtual std::string drop_notice(std::int64_t since, std::int64_t total);

  // Counts a message lost to this client outside the queue (the protocol's own
  // coalescing), so the next drop notice includes it.
  void count_dropped();
  const WsLimits& limits() const { return limits_; }
  SharedStats& stats() { return stats_; }

 private:
  struct Io;  // the Beast stream and read buffer (ws_session.cpp)

  void on_accept(bool ok);
  void do_read();
  void on_read(bool ok, std::size_t bytes);
  [[nodiscard]] bool admit();
  void do_write();
  void on_write(bool ok);
  void end();

  std::unique_ptr<Io> io_;
  WsLimits limits_;
  SharedStats& stats_;
  std::deque<WsMessage> queue_;  // the front is being written while writing_
  bool writing_ = false;
  bool open_ = false;
  std::int64_t dropped_since_notice_ = 0;
  std::int64_t dropped_total_ = 0;
  // Rate limit (admit()).
  bool bucket_started_ = false;
  double tokens_ = 0.0;
  std::chrono::steady_clock::time_point refilled_at_{};
  int refused_in_row_ = 0;
};

}  // namespace heed::web

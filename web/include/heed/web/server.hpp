// The web process's network side: the dashboard's HTTP + WebSocket server and the
// Foxglove WebSocket server, both on one Asio io_context run by one thread.
//
// The dashboard port serves the static front end (GET /, /www files, /vendor/<npm
// package>/...), /api/info and /api/schemas, and a WebSocket at /ws that streams
// JSON (protocol "heed.dashboard.v1", documented in web/www/protocol.md):
//   server -> client: hello, frame (latest of each high-rate stream plus every
//                     attention tick since the last frame, at most stream_rate_hz),
//                     event and status (sent at once, never dropped), dropped (how
//                     many frames this client lost), reply (answer to a command);
//   client -> server: any text message goes to the MessageHandler (commands).
// The Foxglove port speaks the Foxglove WebSocket protocol (JSON encoding, jsonschema):
// serverInfo, advertise, subscribe/unsubscribe and binary message data. It answers to
// either name of it: foxglove.sdk.v1 (the current Foxglove SDK, ros-foxglove-bridge
// 3.x; preferred when both are offered) or foxglove.websocket.v1.
//
// Back pressure: every client has a bounded queue. A frame that would overflow it
// replaces the oldest queued frame of a high-rate stream (events and status are never
// dropped; a client whose never-dropped backlog exceeds 16 times the bound is cut
// off), and the client is told how many it lost. Writes are asynchronous, so a slow
// client never delays the others or the caller.
//
// Rate limit: every client's inbound messages (both ports) pass a token bucket of
// client_burst messages refilled at client_rate_hz. A message beyond it is not
// handled: the first of a run is answered "rate limited" (dashboard: a reply with
// ok false; Foxglove: a status), and a client that sends more than client_burst
// messages in a row beyond its allowance is closed (policy error "rate limited").
// Each client has its own bucket, so a flooder never uses up another's allowance.
//
// Threading: every public method may be called from any thread; data is handed to
// the io thread with asio::post. The MessageHandler runs in the io thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/status.hpp"

namespace heed::web {

// The high-rate streams of a dashboard frame; each keeps only its latest value.
enum class Stream : std::uint8_t { Attention, Joints, World, Facts, Divergence, Count };
inline constexpr int kStreamCount = static_cast<int>(Stream::Count);
std::string_view stream_key(Stream stream);  // the frame's field: "attention", ...

// A Foxglove channel the server advertises.
struct FoxgloveChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string schema_name;
  std::string schema;    // JSON Schema text
  bool latest_only = true;  // rate-limited to stream_rate_hz (false: forwarded at once)
};

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  int http_port = 8080;      // 0 = any free port
  int foxglove_port = 8765;  // 0 = any free port, -1 = no Foxglove server
  double stream_rate_hz = 60.0;
  int client_queue_frames = 64;
  // Flow control for dashboard clients that acknowledge frames ({"type":"ack","seq":N},
  // as the dashboard does): a new frame is held back while the client has not
  // acknowledged any of the last `client_unacked_frames` frames sent to it; the next
  // frame it gets then carries every stream's latest value and all the held-back
  // ticks. A slow browser so sees the latest state a few frames late, with no tick
  // lost, instead of a backlog in the socket buffers that grows to tens of seconds.
  // 0 = off. A client that never acknowledges keeps the queue policy alone.
  int client_unacked_frames = 6;
  std::filesystem::path static_root;  // the dashboard's files (web/www)
  std::filesystem::path vendor_root;  // web/node_modules: /vendor/three, /vendor/uplot
  std::size_t max_message_bytes = 16 * 1024;  // larger client messages: refused, reason sent
  std::size_t max_frame_bytes = 1 << 20;      // larger: connection closed (code 1009)
  double client_rate_hz = 100.0;  // inbound messages per second per client; 0 = no limit
  int client_burst = 200;         // messages a client may send at once; see "Rate limit"
  // Origins allowed to open the dashboard WebSocket besides http://127.0.0.1:<port>
  // and http://localhost:<port>. A request without Origin (not a browser) is allowed.
  std::vector<std::string> allowed_origins;
  // Origins allowed on the Foxglove port besides local ones (read-only data).
  std::vector<std::string> foxglove_origins{"https://app.foxglove.dev",
                                            "https://studio.foxglove.dev"};
  std::vector<FoxgloveChannel> foxglove_channels;
  std::string server_name = "heed";

  // The error says what is wrong ("web.stream_rate_hz = 0: must be in (0, 1000]").
  Status validate() const;
};

// Cumulative counts since start().
struct ServerStats {
  std::int64_t dashboard_clients = 0;  // dashboard WebSocket connections accepted
  std::int64_t foxglove_clients = 0;   // Foxglove connections accepted
  std::int64_t frames_built = 0;
  std::int64_t messages_sent = 0;
  std::int64_t frames_dropped = 0;
  std::int64_t frames_coalesced = 0;  // held back by ack flow control (their ticks sent later)
  std::int64_t clients_cut_off = 0;
  std::int64_t refused_upgrades = 0;
  std::int64_t rate_limited = 0;  // inbound messages refused by the rate limit
  std::int64_t clients_rate_limited = 0;  // clients closed for flooding
};

// Handles a text message from a dashboard client; returns the reply to send back to
// that client (empty: none). Runs in the io thread.
using MessageHandler = std::function<std::string(std::string_view text)>;

class WebServer {
 public:
  explicit WebServer(ServerOptions options);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Set before start().
  void set_message_handler(MessageHandler handler);

  // Binds both ports and starts the io thread. The error on failure (invalid options,
  // address in use).
  Status start();
  // Closes every connection and joins the io thread. Idempotent.
  void stop();

  int http_port() const;      // the bound port (after start)
  int foxglove_port() const;  // -1 when off

  // Dashboard data (JSON texts). Thread-safe.
  void update(Stream stream, std::string json);  // latest value, sent with the next frame
  void append_tick(std::string json);            // one attention tick record, all are sent
  void event(std::string json);                  // an Event, sent at once, never dropped
  void status(std::string json);                 // a ScenarioStatus, at once, kept for new clients
  void set_info(std::string json);               // the body of /api/info and of hello.info
  void set_schemas(std::string json);            // the body of /api/schemas

  // Foxglove data. Thread-safe.
  void foxglove_publish(std::uint32_t channel, std::int64_t log_time_ns, std::string json);
  void foxglove_new_session(std::string session_id);

  ServerStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::web

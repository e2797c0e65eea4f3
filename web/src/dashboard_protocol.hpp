// The dashboard port: its HTTP site (the static front end, /api/info, /api/schemas)
// and the WebSocket protocol heed.dashboard.v1 at /ws (web/www/protocol.md): what
// every client shares (the latest value of each stream, the ticks since the last
// frame, the last status) and the clients. io thread only.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "heed/web/server.hpp"
#include "http_static.hpp"
#include "ws_session.hpp"

namespace heed::web {

class DashboardSession;

class DashboardProtocol final : public HttpEndpoint {
 public:
  DashboardProtocol(const ServerOptions& options, SharedStats& stats);
  ~DashboardProtocol() override;

  void set_handler(MessageHandler handler) { handler_ = std::move(handler); }

  HttpReply get(std::string_view target) const override;
  const WsAcceptPolicy& websocket_policy() const override { return policy_; }
  std::shared_ptr<WsSession> make_session() override;

  void update(Stream stream, std::string json);  // latest value, sent with the next frame
  void append_tick(std::string json);            // every tick is sent
  void event(const std::string& json);           // to every client at once
  void status(std::string json);                 // to every client at once, kept for new ones
  void set_info(std::string json) { info_ = std::move(json); }
  void set_schemas(std::string json) { schemas_ = std::move(json); }

  // One frame to every client if a stream changed or ticks arrived since the last
  // (the server's frame timer, stream_rate_hz).
  void send_frame();
  void stop();  // forgets every client

 private:
  friend class DashboardSession;

  // A frame with the latest value of every stream and `ticks` (comma-joined records).
  std::string full_frame(std::int64_t seq, const std::string& ticks) const;
  std::string hello() const;
  void broadcast(const std::shared_ptr<const std::string>& text);

  const ServerOptions& options_;
  SharedStats& stats_;
  WsAcceptPolicy policy_;
  MessageHandler handler_;
  std::set<std::shared_ptr<DashboardSession>> sessions_;
  std::array<std::string, kStreamCount> latest_;
  std::array<bool, kStreamCount> changed_{};
  std::vector<std::string> ticks_;
  std::int64_t seq_ = 0;  // of the last frame built
  std::string last_status_;
  std::string info_ = "{}";
  std::string schemas_ = "{}";
};

}  // namespace heed::web

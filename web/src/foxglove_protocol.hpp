// The Foxglove port: the Foxglove WebSocket protocol (JSON encoding, jsonschema), under
// either subprotocol name Foxglove clients offer: foxglove.sdk.v1 (the current SDK,
// ros-foxglove-bridge 3.x) or foxglove.websocket.v1 (the same messages). The server
// sends serverInfo and advertise; clients subscribe and unsubscribe; samples go out
// as binary message data. io thread only.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "heed/web/server.hpp"
#include "http_static.hpp"
#include "ws_session.hpp"

namespace heed::web {

class FoxgloveSession;

class FoxgloveProtocol final : public HttpEndpoint {
 public:
  FoxgloveProtocol(const ServerOptions& options, SharedStats& stats);
  ~FoxgloveProtocol() override;

  HttpReply get(std::string_view target) const override;  // 426: this port only upgrades
  const WsAcceptPolicy& websocket_policy() const override { return policy_; }
  std::shared_ptr<WsSession> make_session() override;

  // A sample of a channel: sent at once, or with the next frame for latest_only ones.
  void publish(std::uint32_t channel, std::int64_t log_time_ns, std::string json);
  // A new session id: every client gets a new serverInfo; the kept samples are dropped.
  void new_session(std::string session_id);
  // Sends the latest sample of every latest_only channel that changed (the frame timer).
  void send_latest();
  void stop();  // forgets every client

 private:
  friend class FoxgloveSession;

  struct Latest {
    std::int64_t log_time = 0;
    std::string json;
    bool changed = false;
  };

  void send_to_subscribers(std::uint32_t channel, std::int64_t log_time, const std::string& json);
  std::string server_info() const;
  std::string advertise() const;

  const ServerOptions& options_;
  SharedStats& stats_;
  WsAcceptPolicy policy_;
  std::map<std::uint32_t, const FoxgloveChannel*> channels_;  // into options_.foxglove_channels
  std::map<std::uint32_t, Latest> latest_;
  std::string session_id_;
  std::set<std::shared_ptr<FoxgloveSession>> sessions_;
};

}  // namespace heed::web

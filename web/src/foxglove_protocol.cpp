// The Foxglove WebSocket protocol on a WsSession (foxglove_protocol.hpp).
#include "foxglove_protocol.hpp"

#include <chrono>
#include <vector>

#include <nlohmann/json.hpp>

namespace heed::web {

using nlohmann::json;

class FoxgloveSession final : public WsSession {
 public:
  explicit FoxgloveSession(FoxgloveProtocol& protocol)
      : WsSession(WsLimits::from(protocol.options_), protocol.stats_),
        protocol_(protocol) {}

  // Message data (op 0x01): subscription id (u32 LE), log time (u64 LE ns), payload.
  void send_data(std::uint32_t subscription, std::int64_t log_time, const std::string& payload) {
    auto data = std::make_shared<std::string>();
    data->resize(1 + 4 + 8);
    (*data)[0] = 0x01;
    for (std::size_t i = 0; i < 4; ++i) (*data)[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xff);
    const auto t = static_cast<std::uint64_t>(log_time);
    for (std::size_t i = 0; i < 8; ++i) (*data)[5 + i] = static_cast<char>((t >> (8 * i)) & 0xff);
    *data += payload;
    send({std::move(data), true, true});
  }

  // subscription id -> channel id
  std::map<std::uint32_t, std::uint32_t> subscriptions;

 private:
  std::shared_ptr<FoxgloveSession> self() {
    return std::static_pointer_cast<FoxgloveSession>(shared_from_this());
  }

  void send_text(std::string text) { send({std::make_shared<const std::string>(std::move(text)), false, false}); }

  void status(int level, const std::string& message) {
    send_text(json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  void on_open() override {
    protocol_.sessions_.insert(self());
    stats().add(&ServerStats::foxglove_clients);
    send_text(protocol_.server_info());
    send_text(protocol_.advertise());
  }

  void on_closed() override { protocol_.sessions_.erase(self()); }

  void on_message(const std::string& text, bool is_text) override {
    if (!is_text) {
      status(2, "binary client messages are not supported");
      return;
    }
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      status(2, "malformed message: expected a JSON object with \"op\"");
      return;
    }
    const std::string op = j["op"];
    try {
      if (op == "subscribe") {
        for (const auto& s : j.at("subscriptions")) {
          const auto id = s.at("id").get<std::uint32_t>();
          const auto channel = s.at("channelId").get<std::uint32_t>();
          if (!protocol_.channels_.contains(channel)) {
            status(2, "subscribe: no channel " + std::to_string(channel));
            continue;
          }
          subscriptions[id] = channel;
          // The channel's latest sample at once.
          const auto it = protocol_.latest_.find(channel);
          if (it != protocol_.latest_.end() && !it->second.json.empty())
            send_data(id, it->second.log_time, it->second.json);
        }
      } else if (op == "unsubscribe") {
        for (const auto& id : j.at("subscriptionIds")) subscriptions.erase(id.get<std::uint32_t>());
      } else {
        status(1, "unsupported op \"" + op + "\"");
      }
    } catch (const json::exception& e) {
      status(2, op + ": " + e.what());
    }
  }

  void on_rate_limited(const std::string& reason) override { status(1, reason); }

  FoxgloveProtocol& protocol_;
};

FoxgloveProtocol::FoxgloveProtocol(const ServerOptions& options, SharedStats& stats)
    : options_(options), stats_(stats) {
  policy_.any_local_port = true;
  policy_.origins = options.foxglove_origins;
  policy_.subprotocols = {"foxglove.sdk.v1", "foxglove.websocket.v1"};
  for (const auto& c : options_.foxglove_channels) channels_[c.id] = &c;
  session_id_ = std::to_string(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

FoxgloveProtocol::~FoxgloveProtocol() = default;

HttpReply FoxgloveProtocol::get(std::string_view) const {
  return {426, "text/plain; charset=utf-8", "Foxglove WebSocket server (foxglove.sdk.v1, foxglove.websocket.v1)\n"};
}

std::shared_ptr<WsSession> FoxgloveProtocol::make_session() { return std::make_shared<FoxgloveSession>(*this); }

void FoxgloveProtocol::publish(std::uint32_t channel, std::int64_t log_time_ns, std::string json_text) {
  const auto it = channels_.find(channel);
  if (it == channels_.end()) return;
  if (it->second->latest_only) {
    latest_[channel] = {log_time_ns, std::move(json_text), true};
  } else {
    auto& entry = latest_[channel];
    entry = {log_time_ns, std::move(json_text), false};
    send_to_subscribers(channel, log_time_ns, entry.json);
  }
}

void FoxgloveProtocol::new_session(std::string session_id) {
  if (session_id == session_id_) return;
  session_id_ = std::move(session_id);
  latest_.clear();
  const auto info = std::make_shared<const std::string>(server_info());
  const std::vector<std::shared_ptr<FoxgloveSession>> targets(sessions_.begin(), sessions_.end());
  for (const auto& s : targets) s->send({info, false, false});
}

void FoxgloveProtocol::send_latest() {
  for (auto& [channel, entry] : latest_) {
    if (!entry.changed) continue;
    entry.changed = false;
    send_to_subscribers(channel, entry.log_time, entry.json);
  }
}

void FoxgloveProtocol::stop() { sessions_.clear(); }

void FoxgloveProtocol::send_to_subscribers(std::uint32_t channel, std::int64_t log_time, const std::string& json_text) {
  // A copy: a send may cut a client off, which erases it from the set.
  const std::vector<std::shared_ptr<FoxgloveSession>> targets(sessions_.begin(), sessions_.end());
  for (const auto& s : targets) {
    for (const auto& [subscription, subscribed] : s->subscriptions) {
      if (subscribed == channel) s->send_data(subscription, log_time, json_text);
    }
  }
}

std::string FoxgloveProtocol::server_info() const {
  return json{{"op", "serverInfo"},
              {"name", options_.server_name},
              {"capabilities", json::array()},
              {"supportedEncodings", json::array()},
              {"metadata", json::object()},
              {"sessionId", session_id_}}
      .dump();
}

std::string FoxgloveProtocol::advertise() const {
  json channels = json::array();
  for (const auto& c : options_.foxglove_channels) {
    channels.push_back({{"id", c.id},
                        {"topic", c.topic},
                        {"encoding", "json"},
                        {"schemaName", c.schema_name},
                        {"schema", c.schema},
                        {"schemaEncoding", "jsonschema"}});
  }
  return json{{"op", "advertise"}, {"channels", channels}}.dump();
}

}  // namespace heed::web

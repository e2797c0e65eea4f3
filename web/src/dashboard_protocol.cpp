// heed.dashboard.v1 on a WsSession (dashboard_protocol.hpp, protocol in
// web/www/protocol.md), with the ack flow control of server.hpp.
#include "dashboard_protocol.hpp"

#include <algorithm>
#include <chrono>

#include <nlohmann/json.hpp>

namespace heed::web {

using nlohmann::json;

namespace {

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::shared_ptr<const std::string> shared_text(std::string text) {
  return std::make_shared<const std::string>(std::move(text));
}

}  // namespace

// A dashboard frame as built once for every client.
struct DashboardFrame {
  std::shared_ptr<const std::string> text;
  std::int64_t seq = 0;                      // 0: not a numbered frame (no ack flow control)
  std::shared_ptr<const std::string> ticks;  // its ticks, comma-joined (for a coalesced frame)
};

class DashboardSession final : public WsSession {
 public:
  explicit DashboardSession(DashboardProtocol& protocol)
      : WsSession(WsLimits::from(protocol.options_), protocol.stats_),
        protocol_(protocol) {}

  // Queues a frame, unless the client is acknowledging frames and has fallen more
  // than client_unacked_frames behind: then the frame is held back and the next one
  // this client gets carries every stream's latest value and all the held-back ticks.
  void send_frame(const DashboardFrame& frame) {
    if (!is_open()) return;
    const int window = protocol_.options_.client_unacked_frames;
    if (frame.seq > 0 && acked_seq_ >= 0 && window > 0 && sent_seq_ - acked_seq_ >= window) {
      if (frame.ticks && !frame.ticks->empty()) {
        if (held_ticks_.size() + frame.ticks->size() > kMaxHeldTicksBytes) {
          held_ticks_.clear();  // a client stalled this long loses the oldest ticks
          count_dropped();
        }
        held_ticks_ += (held_ticks_.empty() ? "" : ",") + *frame.ticks;
      }
      held_back_ = true;
      stats().add(&ServerStats::frames_coalesced);
      return;
    }
    if (frame.seq > 0) sent_seq_ = frame.seq;
    if (frame.seq > 0 && held_back_) {
      std::string ticks = std::move(held_ticks_);
      if (frame.ticks && !frame.ticks->empty()) ticks += (ticks.empty() ? "" : ",") + *frame.ticks;
      held_ticks_.clear();
      held_back_ = false;
      send({shared_text(protocol_.full_frame(frame.seq, ticks)), false, true});
      return;
    }
    send({frame.text, false, true});
  }

 private:
  std::shared_ptr<DashboardSession> self() {
    return std::static_pointer_cast<DashboardSession>(shared_from_this());
  }

  void reply(std::string text) { send({shared_text(std::move(text)), false, false}); }

  void on_open() override {
    protocol_.sessions_.insert(self());
    stats().add(&ServerStats::dashboard_clients);
    reply(protocol_.hello());
    if (!protocol_.last_status_.empty()) reply(R"({"type":"status","status":)" + protocol_.last_status_ + "}");
    // The latest of every stream at once, so a new page draws immediately. It carries
    // the current seq, so the client's acknowledgement of it counts.
    send_frame({shared_text(protocol_.full_frame(protocol_.seq_, "")), protocol_.seq_, nullptr});
  }

  void on_closed() override { protocol_.sessions_.erase(self()); }

  // An ack ({"type":"ack","seq":N}) of a frame sent and not yet acknowledged: records
  // it. Anything else (a stale or malformed ack too) goes the way of every message.
  bool take_unmetered(const std::string& text, bool is_text) override {
    if (!is_text || text.size() > 64 || text.find("\"ack\"") == std::string::npos) return false;
    const json j = json::parse(text, nullptr, false);
    if (!j.is_object() || j.value("type", "") != "ack") return false;
    const auto seq = j.find("seq");
    if (seq == j.end() || !seq->is_number_integer()) return false;
    const auto n = seq->get<std::int64_t>();
    if (n <= acked_seq_ || n > sent_seq_) return false;
    acked_seq_ = n;
    return true;
  }

  void on_message(const std::string& text, bool is_text) override {
    if (!is_text) {
      reply(R"({"type":"reply","ok":false,"reason":"binary messages are not accepted"})");
      return;
    }
    const std::size_t max_bytes = protocol_.options_.max_message_bytes;
    if (text.size() > max_bytes) {
      reply(json{{"type", "reply"},
                 {"ok", false},
                 {"reason", "message of " + std::to_string(text.size()) + " bytes exceeds the " +
                                std::to_string(max_bytes) + "-byte limit"}}
                .dump());
      return;
    }
    if (text.find("\"ack\"") != std::string::npos) {
      const json j = json::parse(text, nullptr, false);
      if (j.is_object() && j.value("type", "") == "ack") {
        // Flow control, not a command: no reply unless malformed.
        const auto seq = j.find("seq");
        if (seq == j.end() || !seq->is_number_integer() || seq->get<std::int64_t>() < 0) {
          reply(R"({"type":"reply","ok":false,"reason":"ack: \"seq\" must be the integer seq of a frame"})");
        } else {
          acked_seq_ = std::min(seq->get<std::int64_t>(), sent_seq_);
        }
        return;
      }
    }
    if (!protocol_.handler_) {
      reply(R"({"type":"reply","ok":false,"reason":"this server takes no commands"})");
      return;
    }
    auto answer = protocol_.handler_(text);
    if (!answer.empty()) reply(std::move(answer));
  }

  void on_rate_limited(const std::string& reason) override {
    reply(json{{"type", "reply"}, {"ok", false}, {"reason", reason}}.dump());
  }

  std::string drop_notice(std::int64_t since, std::int64_t total) override {
    return R"({"type":"dropped","frames":)" + std::to_string(since) + R"(,"total":)" + std::to_string(total) + "}";
  }

  static constexpr std::size_t kMaxHeldTicksBytes = 1 << 20;
  DashboardProtocol& protocol_;
  std::int64_t sent_seq_ = 0;    // seq of the last frame queued for this client
  std::int64_t acked_seq_ = -1;  // the client's last acknowledged frame; -1: it does not ack
  bool held_back_ = false;       // frames were held back since the last one queued
  std::string held_ticks_;       // their ticks, comma-joined
};

DashboardProtocol::DashboardProtocol(const ServerOptions& options, SharedStats& stats)
    : options_(options), stats_(stats) {
  policy_.origins = options.allowed_origins;
  policy_.path = "/ws";
}

DashboardProtocol::~DashboardProtocol() = default;

HttpReply DashboardProtocol::get(std::string_view target) const {
  if (target == "/api/info") return {200, "application/json", info_};
  if (target == "/api/schemas") return {200, "application/json", schemas_};
  return static_file(options_.static_root, options_.vendor_root, target);
}

std::shared_ptr<WsSession> DashboardProtocol::make_session() { return std::make_shared<DashboardSession>(*this); }

void DashboardProtocol::update(Stream stream, std::string json_text) {
  const auto i = static_cast<std::size_t>(stream);
  latest_[i] = std::move(json_text);
  changed_[i] = true;
}

void DashboardProtocol::append_tick(std::string json_text) {
  // Bound the backlog if frames are not being built (no timer): keep the newest.
  if (ticks_.size() > 4096) ticks_.erase(ticks_.begin());
  ticks_.push_back(std::move(json_text));
}

void DashboardProtocol::event(const std::string& json_text) {
  broadcast(shared_text(R"({"type":"event","event":)" + json_text + "}"));
}

void DashboardProtocol::status(std::string json_text) {
  last_status_ = std::move(json_text);
  broadcast(shared_text(R"({"type":"status","status":)" + last_status_ + "}"));
}

void DashboardProtocol::send_frame() {
  if (ticks_.empty() && std::none_of(changed_.begin(), changed_.end(), [](bool c) { return c; })) return;
  std::string frame = R"({"type":"frame","seq":)" + std::to_string(++seq_) + R"(,"sent_ns":)" + std::to_string(wall_ns());
  for (int s = 0; s < kStreamCount; ++s) {
    const auto i = static_cast<std::size_t>(s);
    if (!changed_[i]) continue;
    changed_[i] = false;
    frame += ",\"" + std::string(stream_key(static_cast<Stream>(s))) + "\":" + latest_[i];
  }
  auto joined = std::make_shared<std::string>();
  for (std::size_t i = 0; i < ticks_.size(); ++i) *joined += (i ? "," : "") + ticks_[i];
  frame += ",\"ticks\":[" + *joined + "]}";
  ticks_.clear();
  stats_.add(&ServerStats::frames_built);
  const DashboardFrame out{shared_text(std::move(frame)), seq_, std::move(joined)};
  // A copy: a send may cut a client off, which erases it from the set.
  const std::vector<std::shared_ptr<DashboardSession>> targets(sessions_.begin(), sessions_.end());
  for (const auto& s : targets) s->send_frame(out);
}

void DashboardProtocol::broadcast(const std::shared_ptr<const std::string>& text) {
  const std::vector<std::shared_ptr<DashboardSession>> targets(sessions_.begin(), sessions_.end());
  for (const auto& s : targets) s->send({text, false, false});
}

void DashboardProtocol::stop() { sessions_.clear(); }

std::string DashboardProtocol::full_frame(std::int64_t seq, const std::string& ticks) const {
  std::string frame = R"({"type":"frame","seq":)" + std::to_string(seq) + R"(,"sent_ns":)" + std::to_string(wall_ns());
  for (int s = 0; s < kStreamCount; ++s) {
    const auto& value = latest_[static_cast<std::size_t>(s)];
    if (value.empty()) continue;
    frame += ",\"" + std::string(stream_key(static_cast<Stream>(s))) + "\":" + value;
  }
  frame += ",\"ticks\":[" + ticks + "]}";
  return frame;
}

std::string DashboardProtocol::hello() const {
  return R"({"type":"hello","protocol":"heed.dashboard.v1","rate_hz":)" + json(options_.stream_rate_hz).dump() +
         R"(,"queue_frames":)" + std::to_string(options_.client_queue_frames) + R"(,"unacked_frames":)" +
         std::to_string(options_.client_unacked_frames) + R"(,"max_message_bytes":)" +
         std::to_string(options_.max_message_bytes) + R"(,"info":)" + info_ + "}";
}

}  // namespace heed::web

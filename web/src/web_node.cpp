// WebNode (see web_node.hpp).
#include "heed/web/web_node.hpp"
#include "heed/core/topic_readers.hpp"

#include <array>
#include <chrono>
#include <ctime>
#include <deque>
#include <fstream>
#include <iterator>
#include <mutex>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/message_json.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/mcap/mcap.hpp"
#include "heed/web/scene.hpp"

namespace heed::web {

using nlohmann::json;
using transport::Topic;
using transport::ReaderHolder;
using transport::ReaderHolderBase;
using transport::stamp_of;

namespace {

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}


std::string event_json(std::int64_t stamp, std::string kind, std::string detail,
                       msg::EventLevel level = msg::EventLevel::Info) {
  msg::Event e;
  e.stamp_ns = stamp;
  e.source = "web";
  e.kind = std::move(kind);
  e.detail = std::move(detail);
  e.level = level;
  return json(e).dump();
}

// The URDF's text; the model loaded from the same file first, so it exists and parses.
std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

std::vector<FoxgloveChannel> default_foxglove_channels() {
  std::vector<FoxgloveChannel> channels;
  for (const auto& info : transport::all_topics()) {
    channels.push_back({static_cast<std::uint32_t>(info.id) + 1, std::string(info.name),
                        std::string(info.type_name), msg::json_schema(info.id), info.nominal_rate_hz > 0});
  }
  channels.push_back({kSceneChannel, "/scene", "foxglove.SceneUpdate", scene_update_schema(), true});
  channels.push_back({kTransformChannel, "/tf", "foxglove.FrameTransforms", frame_transforms_schema(), true});
  channels.push_back({kRobotDescriptionChannel, "/robot_description", "std_msgs/msg/String", string_schema(), true});
  channels.push_back({kJointStatesChannel, "/joint_states", "foxglove.JointStates", joint_states_schema(), true});
  return channels;
}

std::string all_schemas_json() {
  json all = json::object();
  for (const auto& info : transport::all_topics())
    all[std::string(info.name)] = json::parse(msg::json_schema(info.id));
  return all.dump();
}

struct WebNode::Impl {
  Impl(transport::Transport& t, WebServer& s, WebNodeOptions o, const config::Config& c)
      : transport(t), server(s), options(std::move(o)), config(c) {
    rules.token = options.token;
    rules.scenarios = options.scenarios;
    rules.config = &validation_config;
    validation_config = config;
    interval_ns = static_cast<std::int64_t>(1e9 / options.stream_rate_hz);
  }

  transport::Transport& transport;
  WebServer& server;
  WebNodeOptions options;
  const config::Config& config;
  config::Config validation_config;  // used only in the server thread
  CommandRules rules;

  std::vector<std::unique_ptr<ReaderHolderBase>> readers;
  transport::Writer<msg::ScenarioControl> control_writer;

  std::mutex queue_mutex;
  std::deque<std::pair<ValidatedRequest, std::int64_t>> queue;
  std::atomic<std::int64_t> next_command_id{0};

  // node-thread state
  std::array<std::int64_t, transport::kTopicCount> last_sent{};  // steady ns, per topic
  std::int64_t interval_ns = 16'666'666;
  std::int64_t last_stamp = 0;
  std::string target;
  std::string session_id;
  msg::ExecutiveState last_state = msg::ExecutiveState::Idle;
  // The arm as the URDF describes it, for Foxglove's URDF layer; the base pose from
  // the latest WorldTruth (the root link's frame), identity until one arrives.
  model::RobotModel robot = model::RobotModel::load_default();
  RobotFrames robot_frames{robot};
  std::string robot_description = robot_description_json(read_text(model::default_robot_urdf()));
  msg::Pose robot_base;
  // The last switch or abort, kept until the next one: AttentionState names it only on
  // the tick where it happens, and that sample can be overwritten by a newer one
  // before a frame is built, so every attention frame carries it as `last_switch`.
  json last_switch;
  mcap::Writer recorder;
  std::array<std::uint16_t, transport::kTopicCount> record_channel{};
  std::atomic<std::int64_t> recorded{0};

  bool due(Topic topic) {
    const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::steady_clock::now().time_since_epoch())
                         .count();
    auto& last = last_sent[static_cast<std::size_t>(topic)];
    if (now - last < interval_ns) return false;
    last = now;
    return true;
  }

  void record(Topic topic, const std::string& text, std::int64_t stamp) {
    auto& channel = record_channel[static_cast<std::size_t>(topic)];
    if (channel == 0) {
      const auto schema = recorder.add_schema(std::string(msg::schema_name(topic)), "jsonschema",
                                              msg::json_schema(topic));
      channel = recorder.add_channel(schema, std::string(transport::topic_info(topic).name), "json");
    }
    if (recorder.write(channel, wall_ns(), stamp, text)) ++recorded;
  }

  template <class T> void on_sample(const T& sample) {
    constexpr Topic topic = transport::TopicOf<T>::value;
    const auto stamp = stamp_of(sample);
    if (stamp > 0) last_stamp = stamp;
    const bool event_like = transport::topic_info(topic).nominal_rate_hz <= 0;
    bool urgent = event_like;
    if constexpr (std::is_same_v<T, msg::AttentionState>) {
      // A switch is shown even if it falls between two frames.
      urgent = urgent || !sample.switch_reason.empty() || sample.state != last_state;
      last_state = sample.state;
    }
    const bool is_due = due(topic) || urgent;
    std::string text;
    if (recorder.is_open() || is_due) text = json(sample).dump();
    if (recorder.is_open()) record(topic, text, stamp);

    if constexpr (std::is_same_v<T, msg::AttentionState>) {
      target = sample.task_object;
      unsigned activated = 0, released = 0;
      json periods = json::array();
      for (std::size_t i = 0; i < sample.behaviours.size(); ++i) {
        activated |= sample.behaviours[i].activated ? 1u << i : 0u;
        released |= sample.behaviours[i].released ? 1u << i : 0u;
        periods.push_back(sample.behaviours[i].period);
      }
      server.append_tick(json::array({sample.tick, sample.stamp_ns, activated, released, periods,
                                      sample.alpha, sample.alpha_s, static_cast<int>(sample.state)})
                             .dump());
      if (!sample.switch_reason.empty())
        last_switch = json{{"reason", sample.switch_reason}, {"tick", sample.tick}, {"stamp_ns", sample.stamp_ns}};
      if (is_due) {
        if (last_switch.is_null()) {
          server.update(Stream::Attention, text);
        } else {
          // text is a JSON object: append the field before its closing brace.
          std::string framed = text.substr(0, text.size() - 1);
          framed += ",\"last_switch\":" + last_switch.dump() + "}";
          server.update(Stream::Attention, std::move(framed));
        }
      }
    } else if constexpr (std::is_same_v<T, msg::JointState>) {
      if (is_due) {
        server.update(Stream::Joints, text);
        server.foxglove_publish(kTransformChannel, wall_ns(), robot_frames.transforms_json(sample, robot_base));
        server.foxglove_publish(kJointStatesChannel, wall_ns(), robot_frames.joint_states_json(sample));
      }
    } else if constexpr (std::is_same_v<T, msg::WorldTruth>) {
      if (!sample.robot_links.empty()) robot_base = sample.robot_links.front();
      if (is_due) {
        server.update(Stream::World, text);
        server.foxglove_publish(kSceneChannel, wall_ns(), scene_update_json(sample, target));
      }
    } else if constexpr (std::is_same_v<T, msg::SpatialFacts>) {
      if (is_due) server.update(Stream::Facts, text);
    } else if constexpr (std::is_same_v<T, msg::TwinDivergence>) {
      if (is_due) server.update(Stream::Divergence, text);
    } else if constexpr (std::is_same_v<T, msg::Event>) {
      server.event(text);
    } else if constexpr (std::is_same_v<T, msg::ScenarioStatus>) {
      server.status(text);
      if (!sample.session_id.empty() && sample.session_id != session_id) {
        session_id = sample.session_id;
        server.foxglove_new_session(session_id);  // clears every channel's latest sample
        server.foxglove_publish(kRobotDescriptionChannel, wall_ns(), robot_description);
      }
    }
    if (is_due) server.foxglove_publish(static_cast<std::uint32_t>(topic) + 1, wall_ns(), std::move(text));
  }

  std::string info_json() const {
    json params = json::array();
    for (const auto& spec : config::registry()) {
      if (!spec.live) continue;
      json value;
      switch (spec.type) {
        case config::ParamType::Number: value = config.number(spec.key); break;
        case config::ParamType::Integer: value = config.integer(spec.key); break;
        case config::ParamType::Boolean: value = config.boolean(spec.key); break;
        case config::ParamType::String: value = config.string(spec.key); break;
      }
      static constexpr const char* kTypes[] = {"number", "integer", "boolean", "string"};
      params.push_back({{"key", spec.key}, {"type", kTypes[static_cast<int>(spec.type)]}, {"min", spec.min},
                        {"max", spec.max}, {"unit", spec.unit}, {"doc", spec.doc}, {"value", value}});
    }
    json behaviours = json::array();
    for (int i = 0; i < msg::kBehaviourCount; ++i) behaviours.push_back(msg::enum_name(static_cast<msg::BehaviourId>(i)));
    json states = json::array();
    for (int i = 0; i <= static_cast<int>(msg::ExecutiveState::Receive); ++i)
      states.push_back(msg::enum_name(static_cast<msg::ExecutiveState>(i)));
    return json{{"server", "heed-web"},
                {"token_required", true},
                {"scenarios", options.scenarios},
                {"event_kinds", rules.event_kinds},
                {"parameters", params},
                {"behaviours", behaviours},
                {"states", states},
                {"streams", {"attention", "joints", "world", "facts", "divergence"}},
                {"tick_fields", {"tick", "stamp_ns", "activated_mask", "released_mask", "periods", "alpha",
                                 "alpha_s", "state"}}}
        .dump();
  }
};

WebNode::WebNode(transport::Transport& transport, WebServer& server, WebNodeOptions options,
                 const config::Config& config)
    : impl_(std::make_unique<Impl>(transport, server, std::move(options), config)) {
  auto& impl = *impl_;
  for (int t = 0; t < transport::kTopicCount; ++t) {
    msg::visit_message_type(static_cast<Topic>(t), [&](auto type) {
      using T = typename decltype(type)::type;
      impl.readers.push_back(std::make_unique<ReaderHolder<T>>(
          transport.reader<T>([&impl](const T& sample) { impl.on_sample(sample); })));
      return 0;
    });
  }
  impl.control_writer = transport.writer<msg::ScenarioControl>();
  server.set_message_handler([this](std::string_view text) { return handle_message(text); });
  server.set_info(impl.info_json());
  server.set_schemas(all_schemas_json());
  // Kept as the channel's latest sample, so every subscriber gets it at once (as ROS's
  // transient-local /robot_description).
  server.foxglove_publish(kRobotDescriptionChannel, wall_ns(), impl.robot_description);
}

WebNode::~WebNode() {
  if (impl_->recorder.is_open()) (void)impl_->recorder.close();
}

void WebNode::on_clock(const msg::Clock& clock) { impl_->last_stamp = clock.stamp_ns; }

void WebNode::on_shutdown() {
  if (impl_->recorder.is_open()) (void)stop_recording();
}

std::string WebNode::handle_message(std::string_view text) {
  auto result = validate_request(text, impl_->rules);
  if (!result.request) return refused_reply(result.client_id_json, result.reason);
  const auto id = ++impl_->next_command_id;
  const auto kind = result.request->kind;
  {
    std::lock_guard lock(impl_->queue_mutex);
    impl_->queue.emplace_back(std::move(*result.request), id);
  }
  return accepted_reply(result.client_id_json, id,
                        kind == RequestKind::Scenario ? "forwarded as ScenarioControl" : "recording request queued");
}

void WebNode::pump() {
  std::deque<std::pair<ValidatedRequest, std::int64_t>> work;
  {
    std::lock_guard lock(impl_->queue_mutex);
    work.swap(impl_->queue);
  }
  for (auto& [request, id] : work) {
    switch (request.kind) {
      case RequestKind::Scenario: {
        auto control = request.control;
        control.stamp_ns = impl_->last_stamp;
        control.command_id = id;
        impl_->control_writer.publish(control);
        impl_->server.event(event_json(impl_->last_stamp, "command", "sent " + std::string(msg::enum_name(control.command)) +
                                                      (control.argument.empty() ? "" : " " + control.argument) +
                                                      " (command " + std::to_string(id) + ")"));
        break;
      }
      case RequestKind::RecordStart: {
        const auto now = std::time(nullptr);
        char name[64];
        std::strftime(name, sizeof name, "heed-%Y%m%d-%H%M%S.mcap", std::gmtime(&now));
        if (auto s = start_recording(impl_->options.record_dir / name); !s)
          impl_->server.event(event_json(impl_->last_stamp, "recording", s.message(), msg::EventLevel::Error));
        break;
      }
      case RequestKind::RecordStop:
        if (auto s = stop_recording(); !s)
          impl_->server.event(event_json(impl_->last_stamp, "recording", s.message(), msg::EventLevel::Warning));
        break;
    }
  }
}

Status WebNode::start_recording(const std::filesystem::path& file) {
  if (impl_->recorder.is_open()) return Error{"already recording to " + impl_->recorder.path().string()};
  if (auto s = impl_->recorder.open(file); !s) return s;
  impl_->record_channel.fill(0);
  impl_->recorded = 0;
  impl_->server.event(event_json(impl_->last_stamp, "recording", "recording to " + file.string()));
  return {};
}

Status WebNode::stop_recording() {
  if (!impl_->recorder.is_open()) return Error{"not recording"};
  const auto path = impl_->recorder.path();
  const auto n = impl_->recorder.message_count();
  if (auto s = impl_->recorder.close(); !s) return s;
  impl_->server.event(event_json(impl_->last_stamp, "recording", "saved " + std::to_string(n) + " messages to " + path.string()));
  return {};
}

bool WebNode::recording() const { return impl_->recorder.is_open(); }
std::int64_t WebNode::recorded_messages() const { return impl_->recorded; }

}  // namespace heed::web

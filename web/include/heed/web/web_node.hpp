// WebNode: the web process's node. It reads every topic through heed::transport and
// feeds the dashboard stream, the Foxglove bridge and the MCAP recorder; it forwards
// the dashboard's validated commands as msg::ScenarioControl.
//
// All transport work happens in the node thread: the owner polls the transport and
// calls pump() (which publishes queued commands and starts/stops recordings). The
// server thread only validates commands (commands.hpp) and queues them.
//
//   auto transport = heed::transport::make_default_transport("web", config);
//   heed::web::WebServer server(options);
//   heed::web::WebNode node(*transport, server, node_options, config);
//   server.start();
//   while (running) { transport->wait(2ms); node.pump(); }
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"
#include "heed/web/commands.hpp"
#include "heed/web/server.hpp"

namespace heed::config {
class Config;
}

namespace heed::web {

struct WebNodeOptions {
  std::string token;                       // required for commands
  std::vector<std::string> scenarios;      // offered by the dashboard, allowed for Load
  double stream_rate_hz = 60.0;            // conversion rate of high-rate topics
  std::filesystem::path record_dir = ".";  // where dashboard-started recordings go
};

// The Foxglove channels WebNode publishes: one per topic (id = topic index + 1),
// "/scene" (foxglove.SceneUpdate), and for the 3D panel's URDF layer
// "/robot_description" (the URDF, std_msgs/msg/String), "/tf" (foxglove.FrameTransforms
// of every URDF link) and "/joint_states" (foxglove.JointStates).
std::vector<FoxgloveChannel> default_foxglove_channels();
inline constexpr std::uint32_t kSceneChannel = 100;
inline constexpr std::uint32_t kTransformChannel = 101;
inline constexpr std::uint32_t kRobotDescriptionChannel = 102;
inline constexpr std::uint32_t kJointStatesChannel = 103;

// The /api/schemas body: {"<topic>": <JSON Schema>, ...} for every topic.
std::string all_schemas_json();

class WebNode final : public Node {
 public:
  // Subscribes to every topic on `transport` and installs the server's message
  // handler; call before server.start(). `config` validates SetParameter and must
  // outlive the node.
  WebNode(transport::Transport& transport, WebServer& server, WebNodeOptions options,
          const config::Config& config);
  ~WebNode() override;
  WebNode(const WebNode&) = delete;
  WebNode& operator=(const WebNode&) = delete;

  std::string_view name() const override { return "web"; }
  void on_clock(const msg::Clock& clock) override;
  void on_shutdown() override;

  // In the node thread: publishes queued commands, applies record start/stop.
  void pump();

  // Recording of every topic to MCAP (node thread). The error if it cannot start.
  Status start_recording(const std::filesystem::path& file);
  Status stop_recording();
  bool recording() const;
  std::int64_t recorded_messages() const;

  // The server's message handler (called in the server thread). Public for tests.
  std::string handle_message(std::string_view text);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::web

// The web process's main loop (see app.hpp).
#include "heed/web/app.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <random>

#include <nlohmann/json.hpp>

#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/web/server.hpp"
#include "heed/web/web_node.hpp"

namespace heed::web {
namespace {

std::atomic<bool> g_signalled{false};
extern "C" void on_signal(int) { g_signalled = true; }

std::filesystem::path default_static_root() {
#ifdef HEED_WEB_ROOT
  std::filesystem::path built = HEED_WEB_ROOT;
#else
  std::filesystem::path built;
#endif
  const auto from_data = config::data_root() / "web";
  std::error_code ec;
  if (std::filesystem::exists(from_data / "www" / "index.html", ec)) return from_data / "www";
  return built / "www";
}

}  // namespace

std::optional<int> parse_web_args(int argc, char** argv, WebAppOptions& options) {
  CLI::App app(
      "Serves the dashboard (default http://127.0.0.1:8080) and the Foxglove WebSocket (default "
      "ws://127.0.0.1:8765) from the heed topics; commands need the token (web.token, or a random one printed at "
      "start-up).",
      "heed-web");
  command_line::format(app);
  std::string config_file, record_file, record_dir, static_root;
  app.add_option("--config", config_file, "parameter file (default: config/heed.json)")->type_name("FILE");
  app.add_option("--set", options.sets, "override one parameter (repeatable), e.g. --set web.http_port=8081")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  app.add_option("--bind", options.bind_address, "address to listen on (default: web.bind_address, 127.0.0.1)")
      ->type_name("ADDR");
  app.add_option("--http-port", options.http_port, "dashboard port; 0: any free one (default: web.http_port, 8080)")
      ->type_name("PORT")
      ->check(CLI::Range(0, 65535));
  app.add_option("--foxglove-port", options.foxglove_port,
                 "Foxglove WebSocket port; 0: any free one, -1: off (default: web.foxglove_port, 8765)")
      ->type_name("PORT")
      ->check(CLI::Range(-1, 65535));
  app.add_option("--token", options.token, "the token commands must carry (default: web.token, else a random one)")
      ->type_name("T");
  app.add_option("--record", record_file, "record every topic to this MCAP file")->type_name("FILE.mcap");
  app.add_option("--record-dir", record_dir, "where recordings started from the dashboard go (default: .)")
      ->type_name("DIR");
  app.add_option("--www", static_root, "the dashboard's files (default: the built web/www)")->type_name("DIR");
  app.add_flag("--ready-json", options.print_ready_json,
               "print one JSON line with the bound ports once listening (for tests)");
  if (auto exit = command_line::parse(app, argc, argv)) return exit;
  if (!config_file.empty()) options.config_file = config_file;
  if (!record_file.empty()) options.record_file = record_file;
  if (!record_dir.empty()) options.record_dir = record_dir;
  if (!static_root.empty()) options.static_root = static_root;
  return std::nullopt;
}

std::vector<std::string> scenario_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(config::data_root() / "scenarios", ec)) {
    const auto ext = entry.path().extension();
    if (entry.is_regular_file() && (ext == ".json" || ext == ".yaml" || ext == ".yml"))
      names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string random_token() {
  std::random_device device;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 4; ++i) {
    auto v = device();
    for (int k = 0; k < 8; ++k, v >>= 4) token += kHex[v & 0xf];
  }
  return token;
}

int run_web(transport::Transport& transport, const config::Config& config, const WebAppOptions& app,
            std::atomic<bool>& stop, const std::function<void()>& each_loop, bool handle_signals) {
  ServerOptions options;
  options.bind_address = app.bind_address.value_or(config.string("web.bind_address"));
  options.http_port = app.http_port.value_or(config.integer("web.http_port"));
  options.foxglove_port = app.foxglove_port.value_or(config.integer("web.foxglove_port"));
  options.stream_rate_hz = config.number("web.stream_rate_hz");
  options.client_queue_frames = config.integer("web.client_queue_frames");
  options.client_unacked_frames = config.integer("web.client_unacked_frames");
  options.client_rate_hz = config.number("web.client_rate_hz");
  options.client_burst = config.integer("web.client_burst");
  options.static_root = app.static_root.empty() ? default_static_root() : app.static_root;
  options.vendor_root = options.static_root.parent_path() / "node_modules";
  options.foxglove_channels = default_foxglove_channels();
  std::string token = app.token.value_or(config.string("web.token"));
  if (token.empty()) token = random_token();

  WebServer server(options);
  WebNodeOptions node_options;
  node_options.token = token;
  node_options.scenarios = scenario_names();
  node_options.stream_rate_hz = options.stream_rate_hz;
  node_options.record_dir = app.record_dir;
  WebNode node(transport, server, node_options, config);
  if (auto s = server.start(); !s) {
    std::cerr << "heed-web: " << s.message() << "\n";
    return 1;
  }
  if (app.record_file) {
    if (auto s = node.start_recording(*app.record_file); !s) {
      std::cerr << "heed-web: --record: " << s.message() << "\n";
      server.stop();
      return 1;
    }
  }
  const std::string host = options.bind_address;
  if (app.print_ready_json) {
    std::cout << nlohmann::json{{"http_port", server.http_port()}, {"foxglove_port", server.foxglove_port()},
                                {"token", token}}
                     .dump()
              << std::endl;
  } else {
    std::cout << "heed-web: dashboard http://" << host << ":" << server.http_port() << "/#token=" << token
              << "\n";
    if (server.foxglove_port() >= 0)
      std::cout << "heed-web: Foxglove ws://" << host << ":" << server.foxglove_port() << "\n";
    std::cout << "heed-web: command token " << token << std::endl;
  }

  struct sigaction old_int {}, old_term {};
  if (handle_signals) {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  while (!stop && !(handle_signals && g_signalled)) {
    transport.wait(std::chrono::milliseconds(2));
    node.pump();
    if (each_loop) each_loop();
  }
  node.on_shutdown();  // closes the recording cleanly
  server.stop();
  if (handle_signals) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  return 0;
}

int web_main(int argc, char** argv) {
  WebAppOptions app;
  if (auto exit = parse_web_args(argc, argv, app)) return *exit;
  auto loaded = config::load_with_sets(app.config_file.value_or(std::filesystem::path()), app.sets);
  if (!loaded) {
    std::cerr << "heed-web: " << loaded.message() << "\n";
    return 2;
  }
  const auto& config = *loaded;
  try {
    auto transport = transport::make_default_transport("web", config);
    std::atomic<bool> stop{false};
    return run_web(*transport, config, app, stop);
  } catch (const std::exception& e) {
    std::cerr << "heed-web: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace heed::web

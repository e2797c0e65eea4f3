// The web process's main loop, shared by `heed-web`, `heed run` and the tests'
// scripted systems: options from the parameter file and the command line, the
// server, the WebNode, the token, recording, Ctrl-C.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/transport.hpp"

namespace heed::config {
class Config;
}

namespace heed::web {

struct WebAppOptions {
  std::optional<std::filesystem::path> config_file;  // default: config::default_config_path()
  std::optional<std::string> bind_address;            // overrides web.bind_address
  std::optional<int> http_port;                       // overrides web.http_port
  std::optional<int> foxglove_port;                   // overrides web.foxglove_port (-1: off)
  std::optional<std::string> token;                   // overrides web.token
  std::optional<std::filesystem::path> record_file;   // --record FILE.mcap
  std::filesystem::path record_dir = ".";
  std::filesystem::path static_root;  // default: the source tree's web/www
  bool print_ready_json = false;      // print one JSON line with the ports (tests)
  std::vector<std::string> sets;      // --set KEY=VALUE overrides, applied in order after the file
};

// Parses heed-web's arguments (see `heed-web --help`) into `options`. Returns
// nothing to go on, else the exit code (printed already): 0 after --help, 2 after a
// usage error that names the option and the value.
[[nodiscard]] std::optional<int> parse_web_args(int argc, char** argv, WebAppOptions& options);

// The scenario names under config::data_root()/scenarios (file stems, sorted).
std::vector<std::string> scenario_names();
// A random 128-bit token in hex.
std::string random_token();

// Runs the server and the node on `transport` until `stop` turns true (or SIGINT /
// SIGTERM when `handle_signals`). `each_loop` runs in the node thread after every
// poll (tests publish their script there). Returns the process exit code.
int run_web(transport::Transport& transport, const config::Config& config, const WebAppOptions& options,
            std::atomic<bool>& stop, const std::function<void()>& each_loop = {},
            bool handle_signals = true);

// heed-web's main: DDS transport from the parameter file.
int web_main(int argc, char** argv);

}  // namespace heed::web

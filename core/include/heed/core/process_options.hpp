// The options every heed process understands, parsed one way for all of them (with
// CLI11, heed/core/command_line.hpp), so that `heed run` can pass the same words to
// each (ARCHITECTURE.md):
//
//   --config FILE     parameter file (default config/heed.json)
//   --set KEY=VALUE   override one parameter (repeatable)
//   --lockstep        deterministic mode (node.hpp); --realtime is the default
//   --realtime
//   --seed N          seed of everything random in the process
//   --dds-config FILE Cyclone DDS configuration (default deploy/dds/loopback.xml)
//   --domain N        DDS domain (default transport.domain_id)
//   --help
//
// A process adds options of its own to the same CLI::App (`AddOptions`, from its own
// .cpp file, which includes CLI11). An unknown option, a bad value, a bad parameter
// file or a refused --set is printed, naming it, and gives exit code 2.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace heed {

struct ProcessOptions {
  config::Config config;  // the parameter file with every --set applied
  bool lockstep = false;
  std::optional<long> seed;
  std::string dds_config;   // empty: the loopback default
  std::optional<int> domain;
};

// Adds a process's own options to its command line.
using AddOptions = std::function<void(CLI::App& app)>;

// The options, or (printed already) the exit code to return: 0 after --help, 2 after
// a usage error or a refused configuration.
struct [[nodiscard]] ParsedProcessOptions {
  std::optional<ProcessOptions> options;
  int exit_code = 0;
};

// Parses argv for `program` (e.g. "heed-controller"); `description` heads its --help.
ParsedProcessOptions parse_process_options(int argc, char** argv, const std::string& program,
                                           const std::string& description, const AddOptions& add = {});

// The DDS transport options the common flags ask for: `node_name`, --domain (or
// transport.domain_id), --dds-config (or the loopback default), --lockstep.
transport::DdsOptions dds_options(const ProcessOptions& options, std::string node_name);

}  // namespace heed

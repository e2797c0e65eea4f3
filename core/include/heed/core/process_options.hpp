// The options every heed process understands, parsed one way for all of them, so
// that `heed run` can pass the same words to each (ARCHITECTURE.md):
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
// Options a process does not know are handed to its `extra` callback; an unknown
// option there is an error that names it. Errors are returned, not thrown.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"

namespace heed {

struct ProcessOptions {
  config::Config config;
  bool lockstep = false;
  std::optional<long> seed;
  std::string dds_config;   // empty: the loopback default
  std::optional<int> domain;
  bool help = false;
};

// `extra(argument, next)`: handle one option the common parser does not know.
// `next()` takes the option's value (nullopt when there is none). Return false for
// an unknown option; set `error` for a bad value.
using ExtraOption = std::function<bool(const std::string& argument,
                                       const std::function<std::optional<std::string>()>& next,
                                       std::string& error)>;

// Parses argv. On error returns nothing and `error` says what and where, e.g.
// "heed-controller: --seed = 'x': expected an integer in [0, 2147483647]".
std::optional<ProcessOptions> parse_process_options(int argc, char** argv, const std::string& program,
                                                    std::string& error, const ExtraOption& extra = {});

// The common part of every process's --help.
const char* process_options_help();

// The DDS transport options the common flags ask for: `node_name`, --domain (or
// transport.domain_id), --dds-config (or the loopback default), --lockstep.
transport::DdsOptions dds_options(const ProcessOptions& options, std::string node_name);

}  // namespace heed

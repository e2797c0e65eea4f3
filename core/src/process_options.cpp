#include "heed/core/process_options.hpp"

#include <cerrno>
#include <cstdlib>

namespace heed {

const char* process_options_help() {
  return "  --config FILE      parameter file (default config/heed.json)\n"
         "  --set KEY=VALUE    override one parameter (repeatable)\n"
         "  --lockstep         deterministic mode: react to every step, acknowledge it\n"
         "  --realtime         real-time mode (default)\n"
         "  --seed N           seed of everything random in this process\n"
         "  --dds-config FILE  Cyclone DDS configuration (default deploy/dds/loopback.xml)\n"
         "  --domain N         DDS domain (default transport.domain_id)\n"
         "  --help             this text\n";
}

std::optional<ProcessOptions> parse_process_options(int argc, char** argv, const std::string& program,
                                                    std::string& error, const ExtraOption& extra) {
  std::string config_file;
  std::vector<std::string> sets;
  ProcessOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      return std::string(argv[++i]);
    };
    const auto value = [&](std::string& out) {
      auto v = next();
      if (!v) {
        error = program + ": " + a + " needs a value";
        return false;
      }
      out = *v;
      return true;
    };
    const auto integer = [&](long lo, long hi, long& out) {
      std::string v;
      if (!value(v)) return false;
      char* end = nullptr;
      errno = 0;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (errno || end == v.c_str() || *end || n < lo || n > hi) {
        error = program + ": " + a + " = '" + v + "': expected an integer in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]";
        return false;
      }
      out = n;
      return true;
    };
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--config") {
      if (!value(config_file)) return std::nullopt;
    } else if (a == "--set") {
      std::string s;
      if (!value(s)) return std::nullopt;
      sets.push_back(s);
    } else if (a == "--lockstep") {
      o.lockstep = true;
    } else if (a == "--realtime") {
      o.lockstep = false;
    } else if (a == "--seed") {
      long n = 0;
      if (!integer(0, 2147483647, n)) return std::nullopt;
      o.seed = n;
    } else if (a == "--dds-config") {
      if (!value(o.dds_config)) return std::nullopt;
    } else if (a == "--domain") {
      long n = 0;
      if (!integer(0, 232, n)) return std::nullopt;
      o.domain = static_cast<int>(n);
    } else {
      std::string extra_error;
      if (extra && extra(a, next, extra_error)) continue;
      error = extra_error.empty() ? program + ": unknown option '" + a + "' (--help lists them)" : extra_error;
      return std::nullopt;
    }
  }
  if (o.help) return o;
  try {
    o.config = config_file.empty() ? config::Config::load_default() : config::Config::load(config_file);
  } catch (const config::ConfigError& e) {
    error = program + ": " + e.what();
    return std::nullopt;
  }
  for (const auto& s : sets)
    if (auto err = o.config.set(s)) {
      error = program + ": --set " + s + ": " + *err;
      return std::nullopt;
    }
  return o;
}

transport::DdsOptions dds_options(const ProcessOptions& options, std::string node_name) {
  transport::DdsOptions dds;
  dds.node_name = std::move(node_name);
  dds.domain_id = options.domain.value_or(options.config.integer("transport.domain_id"));
  if (!options.dds_config.empty()) dds.config_file = options.dds_config;
  dds.lockstep = options.lockstep;
  return dds;
}

}  // namespace heed

// heed config show | schema | check FILE
#include <cstdio>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "heed/core/config.hpp"

namespace heed::cli {
namespace {
const char* type_name(config::ParamType t) {
  switch (t) {
    case config::ParamType::Number: return "number";
    case config::ParamType::Integer: return "integer";
    case config::ParamType::Boolean: return "boolean";
    case config::ParamType::String: return "string";
  }
  return "?";
}
}  // namespace

int config_main(int argc, char** argv) {
  const std::string_view sub = argc > 1 ? argv[1] : "--help";
  if (sub == "--help" || sub == "-h") {
    std::printf(
        "usage: heed config show [FILE]     print the parameter set (default config/heed.json)\n"
        "       heed config schema          every parameter: key, type, range, unit, meaning\n"
        "       heed config check FILE      validate a parameter file; exit 0 if valid\n");
    return sub == "--help" || sub == "-h" ? 0 : 2;
  }
  try {
    if (sub == "show") {
      const auto c = argc > 2 ? config::Config::load(argv[2]) : config::Config::load_default();
      std::printf("%s\n", c.dump().c_str());
      return 0;
    }
    if (sub == "check") {
      if (argc < 3) {
        std::fprintf(stderr, "heed config check: needs a FILE\n");
        return 2;
      }
      (void)config::Config::load(argv[2]);
      std::printf("%s: valid\n", argv[2]);
      return 0;
    }
    if (sub == "schema") {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& s : config::registry()) {
        nlohmann::json row{{"key", s.key}, {"type", type_name(s.type)}, {"unit", s.unit},
                           {"doc", s.doc}, {"live", s.live}};
        if (s.type == config::ParamType::Number || s.type == config::ParamType::Integer) {
          row["min"] = s.min;
          row["max"] = s.max;
        }
        out.push_back(row);
      }
      std::printf("%s\n", out.dump(2).c_str());
      return 0;
    }
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "heed config: unknown subcommand '%.*s' (show | schema | check FILE)\n",
               static_cast<int>(sub.size()), sub.data());
  return 2;
}

}  // namespace heed::cli

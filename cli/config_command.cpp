// heed config show | schema | check FILE
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "heed/core/command_line.hpp"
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
  CLI::App app("The parameter file (config/heed.json) and the registry of every parameter (core/src/parameters.cpp).",
               "heed config");
  command_line::format_commands(app);
  std::string file;
  auto* show = app.add_subcommand("show", "print the parameter set, validated");
  show->add_option("FILE", file, "parameter file (default: config/heed.json)");
  app.add_subcommand("schema", "every parameter as JSON: key, type, range, unit, meaning, whether it is live");
  auto* check = app.add_subcommand(
      "check", "validate a parameter file; exit 0 if valid, else 1 with the file, the key, the value and the range");
  check->add_option("FILE", file, "the parameter file")->required();
  for (auto* sub : {show, check}) command_line::format(*sub);
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  const std::string sub = app.get_subcommands().front()->get_name();
  if (sub == "show" || sub == "check") {
    const auto c = config::load_with_sets(file);
    if (!c) {
      std::fprintf(stderr, "%s\n", c.message().c_str());
      return 1;
    }
    if (sub == "show") std::printf("%s\n", c->dump().c_str());
    else std::printf("%s: valid\n", file.c_str());
    return 0;
  }
  if (sub == "schema") {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : config::registry()) {
      nlohmann::json row{{"key", s.key}, {"type", type_name(s.type)}, {"unit", s.unit}, {"doc", s.doc}, {"live", s.live}};
      if (s.type == config::ParamType::Number || s.type == config::ParamType::Integer) {
        row["min"] = s.min;
        row["max"] = s.max;
      }
      out.push_back(row);
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  return command_line::usage_error(app, "unknown command '" + sub + "'");
}

}  // namespace heed::cli

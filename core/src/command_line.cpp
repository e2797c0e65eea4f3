#include "heed/core/command_line.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace heed::command_line {

void format(CLI::App& app) {
  app.get_formatter()->column_width(34);
  // Options take one value per occurrence ("--set A=1 --set B=2"), so that a vector
  // option never swallows a positional argument after it.
  app.allow_extras(false);
}

void format_commands(CLI::App& app) {
  format(app);
  app.require_subcommand(1);
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    return usage_error(app, e.what());
  }
  return std::nullopt;
}

namespace {

// A finite number >= min (strict: > min), or why not.
CLI::Validator bound(double min, bool strict) {
  char text[48];
  std::snprintf(text, sizeof text, "%s %g", strict ? ">" : ">=", min);
  const std::string bound_text = text;
  return CLI::Validator(
      [min, strict, bound_text](std::string& value) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        const bool number = !value.empty() && end == value.c_str() + value.size() && std::isfinite(v);
        if (number && (strict ? v > min : v >= min)) return {};
        return "'" + value + "': expected a number " + bound_text;
      },
      "NUMBER " + bound_text);
}

}  // namespace

CLI::Validator at_least(double min) { return bound(min, false); }
CLI::Validator above(double min) { return bound(min, true); }

void add_config_options(CLI::App& app, std::string& config_file, std::vector<std::string>& sets,
                        const std::string& set_help) {
  app.add_option("--config", config_file, "parameter file (default: config/heed.json)")->type_name("FILE");
  app.add_option("--set", sets, set_help)->type_name("KEY=VALUE")->allow_extra_args(false);
}

int usage_error(const CLI::App& app, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n(%s --help lists the options)\n", app.get_name().c_str(), message.c_str(),
               app.get_name().c_str());
  return kUsageError;
}

}  // namespace heed::command_line

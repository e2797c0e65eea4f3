#include "heed/core/command_line.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>

namespace heed::command_line {

void format(CLI::App& app) {
  app.get_formatter()->column_width(34);
  // Options take one value per occurrence ("--set A=1 --set B=2"), so that a vector
  // option never swallows a positional argument after it.
  app.allow_extras(false);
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

int usage_error(const CLI::App& app, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n(%s --help lists the options)\n", app.get_name().c_str(), message.c_str(),
               app.get_name().c_str());
  return kUsageError;
}

}  // namespace heed::command_line

// Command-line parsing for every heed executable and subcommand, with CLI11
// (https://github.com/CLIUtils/CLI11, Debian's libcli11-dev). Each command builds a
// CLI::App with its options in its own .cpp file (CLI11 is heavy to compile, so no
// heed header includes it; this one only declares CLI::App) and hands it here, so
// that all of them answer --help and bad arguments the same way:
//
//   --help, -h       the generated help (every option, its type, range and default)
//                    on stdout, exit code 0;
//   a usage error    "PROGRAM: MESSAGE" naming the option and the value (CLI11's
//                    message), then "(PROGRAM --help lists the options)", on stderr,
//                    exit code 2.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace heed::command_line {

// The exit code of a usage error (bad option or value, missing argument).
inline constexpr int kUsageError = 2;

// The layout every heed command's help uses (option column width, footer).
void format(CLI::App& app);
// The same for a command made of subcommands, which requires exactly one of them.
void format_commands(CLI::App& app);

// Parses argv (argv[0] is the program or subcommand name and is skipped). Returns
// nothing when the command should go on, else the exit code to return: 0 after
// --help (printed), kUsageError after a usage error (printed, named).
[[nodiscard]] std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);

// Checks for numeric options, whose refusals name the value and the bound, e.g.
// "--settle: '-1': expected a number >= 0".
CLI::Validator at_least(double min);  // value >= min
CLI::Validator above(double min);     // value > min

// The parameter file options every command that runs heed's nodes has:
// --config FILE (default: config/heed.json) and --set KEY=VALUE (repeatable; `set_help`
// says what it overrides), for config::load_with_sets.
void add_config_options(CLI::App& app, std::string& config_file, std::vector<std::string>& sets,
                        const std::string& set_help);

// A usage error found after parsing (e.g. two options that do not fit together),
// printed like CLI11's: "PROGRAM: MESSAGE" and the --help hint. Returns kUsageError.
int usage_error(const CLI::App& app, const std::string& message);

}  // namespace heed::command_line

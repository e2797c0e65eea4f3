// heed's one parameter file: loading, validation and typed access.
//
// Every tunable number is registered once in core/src/parameters.cpp with its key,
// type, range, unit and meaning; config/heed.json holds the values. Loading checks
// the file against the registry: a missing key, a key of the wrong type, a value out
// of its range or a key the registry does not know fails with a ConfigError whose
// message names the file, the key, what it got and what is allowed:
//
//   config/heed.json: attention.avoid.beta = "fast": expected a number in [0, 100]
//
// Overrides (a second file of the same shape but with only some keys, or
// "key=value" strings from the command line or the dashboard) are validated the
// same way. Reading a key that is not registered is a programming error (throws).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "heed/core/status.hpp"

namespace heed::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ParamType { Number, Integer, Boolean, String };

struct ParamSpec {
  std::string_view key;   // dotted path in the JSON file, e.g. "attention.avoid.beta"
  ParamType type;
  double min;             // inclusive range for Number and Integer
  double max;
  std::string_view unit;  // "m", "s", "ticks", "1", ...
  std::string_view doc;   // one line: what it means and where it comes from
  bool live = false;      // may be changed while running (dashboard editor)
};

// Every registered parameter, in file order.
std::span<const ParamSpec> registry();
const ParamSpec* find_spec(std::string_view key);

// The root folder of heed's data (config/, scenarios/, models): $HEED_ROOT if set,
// else the source tree the binary was built from.
std::filesystem::path data_root();
std::filesystem::path default_config_path();  // data_root()/config/heed.json

class Config {
 public:
  Config();
  ~Config();
  Config(const Config&);
  Config& operator=(const Config&);
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;

  // Loads and validates a full parameter file. Throws ConfigError.
  static Config load(const std::filesystem::path& file);
  // Loads config/heed.json from data_root().
  static Config load_default();
  // Parses and validates text (for tests and fuzzing); `origin` names it in errors.
  static Config parse(std::string_view text, std::string_view origin);

  // Applies a partial file of the same shape; every key must be registered and valid.
  void apply_overrides(const std::filesystem::path& file);
  // Applies "key=value" (value in JSON syntax, or a bare string). Returns the error
  // instead of throwing: it is the path of live edits.
  Status set(std::string_view assignment);
  Status set(std::string_view key, const nlohmann::json& value);

  double number(std::string_view key) const;
  int integer(std::string_view key) const;
  bool boolean(std::string_view key) const;
  std::string string(std::string_view key) const;

  // The whole parameter set as JSON text (what `heed config show` prints).
  std::string dump(int indent = 2) const;
  const std::string& origin() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The parameter file `file` (config/heed.json from data_root() when empty) with each
// "key=value" of `sets` applied in order: what every executable's --config and --set
// do. The error names the file, the key, the value and what is allowed ("--set
// KEY=VALUE: ..." for a refused set).
Result<Config> load_with_sets(const std::filesystem::path& file, const std::vector<std::string>& sets = {});

// "file: key = value: expected ..." — the one format for every validation message.
std::string describe_error(std::string_view origin, std::string_view key, std::string_view got,
                           std::string_view expected);

}  // namespace heed::config

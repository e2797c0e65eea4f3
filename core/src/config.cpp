#include "heed/core/config.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#ifndef HEED_SOURCE_ROOT
#define HEED_SOURCE_ROOT "."
#endif

namespace heed::config {

using nlohmann::json;

std::string describe_error(std::string_view origin, std::string_view key, std::string_view got,
                           std::string_view expected) {
  std::string out(origin);
  out += ": ";
  out += key;
  if (!got.empty()) {
    out += " = ";
    out += got;
  }
  out += ": ";
  out += expected;
  return out;
}

namespace {

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string expected_text(const ParamSpec& spec) {
  switch (spec.type) {
    case ParamType::Number:
      return "expected a number in [" + format_number(spec.min) + ", " + format_number(spec.max) +
             "]" + (spec.unit.empty() ? "" : " " + std::string(spec.unit));
    case ParamType::Integer:
      return "expected an integer in [" + format_number(spec.min) + ", " +
             format_number(spec.max) + "]" + (spec.unit.empty() ? "" : " " + std::string(spec.unit));
    case ParamType::Boolean: return "expected true or false";
    case ParamType::String: return "expected a string";
  }
  return "";
}

// The error when `value` does not fit `spec`.
Status check(const ParamSpec& spec, const json& value, std::string_view origin) {
  // dump() with replacement: a bare string from `set` may hold invalid UTF-8 (found by fuzzing).
  const auto bad = [&]() -> Status {
    return Error{describe_error(origin, spec.key, value.dump(-1, ' ', false, json::error_handler_t::replace),
                                expected_text(spec))};
  };
  switch (spec.type) {
    case ParamType::Number: {
      if (!value.is_number()) return bad();
      const double v = value.get<double>();
      if (!std::isfinite(v) || v < spec.min || v > spec.max) return bad();
      return {};
    }
    case ParamType::Integer: {
      if (!value.is_number_integer() && !(value.is_number_float() && std::floor(value.get<double>()) == value.get<double>()))
        return bad();
      const double v = value.get<double>();
      if (v < spec.min || v > spec.max) return bad();
      return {};
    }
    case ParamType::Boolean:
      if (!value.is_boolean()) return bad();
      return {};
    case ParamType::String:
      if (!value.is_string()) return bad();
      try {
        (void)value.dump();  // invalid UTF-8 would make every later dump() throw
      } catch (const json::type_error&) {
        return Error{describe_error(origin, spec.key, value.dump(-1, ' ', false, json::error_handler_t::replace),
                                    "expected valid UTF-8 text")};
      }
      return {};
  }
  return bad();
}

json::json_pointer pointer_of(std::string_view key) {
  std::string p = "/";
  for (char c : key) p += (c == '.') ? '/' : c;
  return json::json_pointer(p);
}

// Collects the dotted keys of every leaf of `j`.
void leaves(const json& j, const std::string& prefix, std::vector<std::pair<std::string, const json*>>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      leaves(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out.emplace_back(prefix, &j);
  }
}

json parse_text(std::string_view text, std::string_view origin) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // e.byte is the offset; turn it into line:column for the person fixing the file.
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') { ++line; column = 1; } else { ++column; }
    }
    throw ConfigError(std::string(origin) + ":" + std::to_string(line) + ":" +
                      std::to_string(column) + ": not valid JSON: " + e.what());
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    throw ConfigError(std::string(origin) + ": not valid JSON: " + e.what());
  }
}

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string() + ": cannot open the parameter file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

struct Config::Impl {
  json values;
  std::string origin;
};

Config::Config() : impl_(std::make_unique<Impl>()) {}
Config::~Config() = default;
Config::Config(const Config& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
Config& Config::operator=(const Config& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;

std::filesystem::path data_root() {
  if (const char* env = std::getenv("HEED_ROOT"); env && *env) return env;
  return HEED_SOURCE_ROOT;
}

std::filesystem::path default_config_path() { return data_root() / "config" / "heed.json"; }

Config Config::parse(std::string_view text, std::string_view origin) {
  json j = parse_text(text, origin);
  if (!j.is_object()) throw ConfigError(std::string(origin) + ": the parameter file must be a JSON object");
  std::vector<std::pair<std::string, const json*>> found;
  leaves(j, "", found);
  for (const auto& [key, value] : found) {
    if (!find_spec(key))
      throw ConfigError(describe_error(origin, key, "", "unknown parameter (misspelt? `heed config schema` lists them)"));
  }
  for (const auto& spec : registry()) {
    const auto ptr = pointer_of(spec.key);
    if (!j.contains(ptr))
      throw ConfigError(describe_error(origin, spec.key, "", "missing; " + expected_text(spec)));
    if (auto s = check(spec, j.at(ptr), origin); !s) throw ConfigError(s.message());
  }
  if (j.at(pointer_of("attention.period_min")).get<int>() > j.at(pointer_of("attention.period_max")).get<int>())
    throw ConfigError(describe_error(origin, "attention.period_min", j.at(pointer_of("attention.period_min")).dump(),
                                     "must not exceed attention.period_max"));
  Config c;
  c.impl_->values = std::move(j);
  c.impl_->origin = origin;
  return c;
}

Config Config::load(const std::filesystem::path& file) { return parse(read_file(file), file.string()); }

Config Config::load_default() { return load(default_config_path()); }

Result<Config> load_with_sets(const std::filesystem::path& file, const std::vector<std::string>& sets) {
  Config config;
  try {
    config = file.empty() ? Config::load_default() : Config::load(file);
  } catch (const ConfigError& e) {
    return Error{e.what()};
  }
  for (const auto& s : sets)
    if (auto set = config.set(s); !set) return Error{"--set " + s + ": " + set.message()};
  return config;
}

void Config::apply_overrides(const std::filesystem::path& file) {
  const std::string origin = file.string();
  json j = parse_text(read_file(file), origin);
  if (!j.is_object()) throw ConfigError(origin + ": an override file must be a JSON object");
  std::vector<std::pair<std::string, const json*>> found;
  leaves(j, "", found);
  json candidate = impl_->values;
  for (const auto& [key, value] : found) {
    const ParamSpec* spec = find_spec(key);
    if (!spec) throw ConfigError(describe_error(origin, key, "", "unknown parameter"));
    if (auto s = check(*spec, *value, origin); !s) throw ConfigError(s.message());
    candidate[pointer_of(key)] = *value;
  }
  impl_->values = std::move(candidate);
}

Status Config::set(std::string_view key, const json& value) {
  const ParamSpec* spec = find_spec(key);
  if (!spec) return Error{describe_error("set", key, "", "unknown parameter")};
  if (auto s = check(*spec, value, "set"); !s) return s;
  impl_->values[pointer_of(key)] = value;
  return {};
}

Status Config::set(std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    return Error{describe_error("set", assignment, "", "expected key=value")};
  const auto key = assignment.substr(0, eq);
  const auto text = assignment.substr(eq + 1);
  json value = json::parse(text.begin(), text.end(), nullptr, false);
  if (value.is_discarded()) value = std::string(text);  // a bare string
  return set(key, value);
}

namespace {
const json& lookup(const json& values, std::string_view key, ParamType type) {
  const ParamSpec* spec = find_spec(key);
  if (!spec) throw std::logic_error("heed::config: parameter '" + std::string(key) + "' is not registered");
  if (spec->type != type) throw std::logic_error("heed::config: parameter '" + std::string(key) + "' read as the wrong type");
  return values.at(pointer_of(key));
}
}  // namespace

double Config::number(std::string_view key) const { return lookup(impl_->values, key, ParamType::Number).get<double>(); }
int Config::integer(std::string_view key) const {
  return static_cast<int>(lookup(impl_->values, key, ParamType::Integer).get<double>());
}
bool Config::boolean(std::string_view key) const { return lookup(impl_->values, key, ParamType::Boolean).get<bool>(); }
std::string Config::string(std::string_view key) const {
  return lookup(impl_->values, key, ParamType::String).get<std::string>();
}
std::string Config::dump(int indent) const { return impl_->values.dump(indent); }
const std::string& Config::origin() const { return impl_->origin; }

}  // namespace heed::config

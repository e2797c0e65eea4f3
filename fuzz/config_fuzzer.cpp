// Fuzz target: the parameter file loader (config::Config::parse) and the live edit
// path (Config::set, what the dashboard's SetParameter reaches). parse may refuse a
// file only with ConfigError; set returns its error as a value.
#include <string>
#include <string_view>

#include "fuzz_target.hpp"
#include "heed/core/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    auto config = heed::config::Config::parse(text, "fuzz");
    (void)config.dump();
  } catch (const heed::config::ConfigError&) {
    // refused with a reason: fine
  }
  static const heed::config::Config defaults = heed::config::Config::load_default();
  heed::config::Config edited = defaults;
  (void)edited.set(text);
  return 0;
}

// Fuzz target: the twin's scenario parser (twin::parse_scenario). Any text must give
// a scenario or a reason, never a crash, a hang or an escaping exception.
#include <string_view>

#include "fuzz_target.hpp"
#include "heed/twin/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto result = heed::twin::parse_scenario(text, "fuzz");
  // A value or a reason, exactly one of them.
  if (result.ok() == !result.message().empty()) __builtin_trap();
  return 0;
}

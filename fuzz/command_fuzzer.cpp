// Fuzz target: the dashboard's command parser (web::validate_request), which sees
// every text frame a WebSocket client sends. Any frame must be accepted or refused
// with a reason; the reply texts built from it must be valid JSON.
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "fuzz_target.hpp"
#include "heed/core/config.hpp"
#include "heed/web/commands.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const heed::config::Config config = heed::config::Config::load_default();
  static const heed::web::CommandRules rules = [] {
    heed::web::CommandRules r;
    r.token = "fuzz-token";
    r.config = &config;
    return r;
  }();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto result = heed::web::validate_request(text, rules);
  if (result.request.has_value() == !result.reason.empty()) __builtin_trap();
  const std::string reply = result.request ? heed::web::accepted_reply(result.client_id_json, 1)
                                           : heed::web::refused_reply(result.client_id_json, result.reason);
  if (!nlohmann::json::accept(reply)) __builtin_trap();
  return 0;
}

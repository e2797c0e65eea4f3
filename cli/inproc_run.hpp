// heed run --inproc (inproc_run.cpp).
#pragma once

#include <optional>
#include <string>

#include "heed/core/config.hpp"

namespace heed::cli {

struct InprocRunOptions {
  std::string scenario;
  config::Config config;  // with --config, --set and --attention applied
  std::optional<long> seed;
  bool realtime = false;
  bool until_done = false;
  bool json = false;
};

int run_inproc(const InprocRunOptions& options);

#ifdef HEED_HAVE_TWIN
}  // namespace heed::cli
namespace heed::twin { struct Scenario; }
namespace heed::cli {
struct Expectations;
// The scenario's expect block as the observer's expectations.
Expectations expectations_of(const twin::Scenario& scenario);
#endif

}  // namespace heed::cli

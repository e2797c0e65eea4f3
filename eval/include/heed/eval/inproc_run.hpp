// heed run --inproc (inproc_run.cpp).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "heed/core/config.hpp"

namespace heed {
class InprocSystem;
}

namespace heed::eval {

class RunObserver;

struct InprocRunOptions {
  std::string scenario;
  config::Config config;  // with --config, --set and --attention applied
  std::optional<long> seed;
  bool realtime = false;
  bool until_done = false;
  bool json = false;
  // Every topic of the run into this MCAP file (heed/eval/mcap_trial_recorder.hpp),
  // the 1 kHz topics thinned to record_rate_hz (0: every sample); "" records nothing.
  std::string record;
  double record_rate_hz = 0;
  // For callers that drive many runs (heed eval, eval/src/campaign.cpp): called once the
  // cell's nodes and the observer are on the system, before the first step (to add
  // nodes of their own, or switch the observer's safety checks on); the observer's
  // JSON written here instead of printed; the event log on stderr off.
  std::function<void(InprocSystem&, RunObserver&, const config::Config&)> attach;
  std::string* result_json = nullptr;
  bool print_events = true;
};

int run_inproc(const InprocRunOptions& options);

}  // namespace heed::eval
namespace heed::twin { struct Scenario; }
namespace heed::eval {
struct Expectations;
// The scenario's expect block as the observer's expectations.
Expectations expectations_of(const twin::Scenario& scenario);

}  // namespace heed::eval

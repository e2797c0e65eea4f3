// RunObserver: watches a running system through its topics and measures the run
// (SPEC §8, ARCHITECTURE.md's `heed run --json`): per task phase the activation rate
// of the dominant behaviour and of AVOID, the velocity attenuation mean(1 − α), the
// duration and the outcome; per run the activations per behaviour, the minimum
// human–robot separation, contacts, task switches, and success against the
// scenario's `expect` block.
//
// It only reads topics (AttentionState, SpatialFacts, Event, ScenarioStatus), so the
// same observer measures an in-process run and a multi-process run over DDS.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"

namespace heed::cli {

struct Expectations {
  std::vector<std::string> tasks;  // completed tasks in order, e.g. {"pick", "give"}
  std::optional<bool> success;     // false: the scenario is expected to fail
  std::optional<double> min_separation_m;
  std::optional<double> max_contacts;
  std::optional<double> max_task_switches;
};

struct PhaseFigures {
  std::string task;  // "pick", "place", "give", "receive", "idle"
  std::string human, object;
  double start_s = 0;
  double duration_s = 0;
  std::int64_t ticks = 0;
  std::array<std::int64_t, msg::kBehaviourCount> activations{};
  double attenuation_sum = 0;
  std::string outcome = "running";  // done | switched | aborted | failed | running
};

class RunObserver final : public Node {
 public:
  RunObserver(transport::Transport& transport, std::string scenario, long seed, Expectations expect,
              double duration_limit_s);
  std::string_view name() const override { return "observer"; }
  void on_clock(const msg::Clock& clock) override;

  // The run can stop: every expected task completed (and 1 s passed to let the arm
  // settle), a task failed for good, or the duration limit passed.
  bool done() const;
  bool success() const;
  std::string failure() const;  // "" on success
  // The JSON object of `heed run --json`.
  std::string json() const;
  double now_s() const { return now_s_; }
  // Print every Event to stderr as it arrives (the run's log for a person).
  void set_print_events(bool on) { print_events_ = on; }

 private:
  void on_attention(const msg::AttentionState& s);
  void on_facts(const msg::SpatialFacts& f);
  void on_event(const msg::Event& e);

  std::string scenario_;
  long seed_;
  Expectations expect_;
  double duration_limit_s_;
  transport::Reader<msg::AttentionState> attention_;
  transport::Reader<msg::SpatialFacts> facts_;
  transport::Reader<msg::Event> events_;
  transport::Reader<msg::ScenarioStatus> status_;

  double now_s_ = 0;
  std::int64_t ticks_ = 0;
  std::array<std::int64_t, msg::kBehaviourCount> activations_{};
  std::vector<PhaseFigures> phases_;
  double min_separation_ = 1e9;
  bool in_contact_ = false;
  std::int64_t contacts_ = 0;
  std::int64_t task_switches_ = 0;
  std::vector<std::string> completed_;  // task names in order of completion
  std::vector<std::string> failures_;
  double expected_done_at_ = -1;  // when the last expected task completed
  std::string twin_state_;
  bool print_events_ = false;
};

}  // namespace heed::cli

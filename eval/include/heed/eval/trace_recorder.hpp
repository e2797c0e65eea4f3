// TraceRecorder: a node that keeps one row per attention tick of a run, for the
// evaluation's plots (a Fig. 6-style trace of a trial, α against the human's
// distance) and its raw traces. It only reads AttentionState and SpatialFacts.
//
// Columns (trace CSV, one row per AttentionState): t_s, state (executive), alpha,
// alpha_s, tau, per behaviour (search, track, avoid, pick, place, give, receive) its
// period, activated and released, then of the nearest tracked human (from the last
// SpatialFacts) the pelvis distance c_dist(r, p), the body–robot distance c_dist(h, r),
// the visibility of the end effector, and the end effector's speed.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/status.hpp"
#include "heed/core/transport.hpp"

namespace heed::eval {

struct TraceRow {
  double t_s = 0;
  std::uint8_t state = 0;  // msg::ExecutiveState
  double alpha = 1, alpha_s = 1, tau = 0;
  std::array<std::int16_t, msg::kBehaviourCount> period{};
  std::array<std::uint8_t, msg::kBehaviourCount> activated{}, released{};
  double pelvis_distance_m = -1;  // −1: nobody tracked
  double body_distance_m = -1;
  double visibility = 1;
  double ee_speed_mps = 0;
};

class TraceRecorder final : public Node {
 public:
  explicit TraceRecorder(transport::Transport& transport);
  std::string_view name() const override { return "trace"; }
  void on_clock(const msg::Clock&) override {}
  const std::vector<TraceRow>& rows() const { return rows_; }
  // Writes the rows as CSV (header first); the error names the file it cannot write.
  Status write_csv(const std::string& path) const;

 private:
  transport::Reader<msg::AttentionState> attention_;
  transport::Reader<msg::SpatialFacts> facts_;
  TraceRow last_facts_;
  std::vector<TraceRow> rows_;
};

// Reads a trace CSV written by write_csv (for the report); empty on error.
std::vector<TraceRow> read_trace_csv(const std::string& path);

}  // namespace heed::eval

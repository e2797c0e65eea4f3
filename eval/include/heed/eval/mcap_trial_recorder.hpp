// McapTrialRecorder: a node that writes one evaluation run's topics to an MCAP file,
// so that a researcher can replay the trial (`heed replay FILE.mcap` into the
// dashboard, or open it in Foxglove) and read it back in tests.
//
// The file has the web recorder's layout (web/src/web_node.cpp): one channel per heed
// topic named as the topic ("heed/JointState"), its JSON Schema as the schema
// (msg::json_schema), messages as JSON (core/message_json.hpp). Log and publish times
// are the run's simulated time in ns (the sample's stamp when it has one, else the
// last clock), kept non-decreasing, so a replay plays the trial at its simulated pace.
// Chunks are zstd-compressed (Foxglove, @mcap/core and heed's reader read them).
//
// Recorded: joint state and commands, world truth, skeletons, object poses, spatial
// facts, attention state (every attention tick), plan requests and results, gripper
// commands, scenario control and status, twin divergence, safety scans and events.
// Not recorded: Clock, StepAck and Heartbeat (lock-step bookkeeping). Topics published
// faster than `max_rate_hz` (JointState, JointCommand at 1 kHz) are thinned to that
// rate in simulated time; event-like topics are never thinned.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/status.hpp"
#include "heed/core/transport.hpp"

namespace heed::eval {

struct McapTrialOptions {
  double max_rate_hz = 100;  // thinning of the 1 kHz topics; 0 = keep every sample
};

// The topics McapTrialRecorder writes, in topic order.
std::vector<transport::Topic> mcap_trial_topics();

class McapTrialRecorder final : public Node {
 public:
  // Subscribes to the recorded topics on `transport` (which must outlive the recorder).
  explicit McapTrialRecorder(transport::Transport& transport, McapTrialOptions options = {});
  ~McapTrialRecorder() override;
  McapTrialRecorder(const McapTrialRecorder&) = delete;
  McapTrialRecorder& operator=(const McapTrialRecorder&) = delete;

  std::string_view name() const override { return "mcap"; }
  void on_clock(const msg::Clock& clock) override;

  // Starts the file; the error if it cannot be created. Samples before open() are lost.
  Status open(const std::filesystem::path& file);
  // Writes the summary and closes the file; the error if a write failed.
  Status close();
  std::int64_t messages() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::eval

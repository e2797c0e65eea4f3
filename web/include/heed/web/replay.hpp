// Replay: plays an MCAP recording back onto the transport, at any speed, so the
// dashboard (or any node) can review a past run. `heed replay FILE.mcap` calls
// replay_main. Messages are published on the topic named by their channel (heed/...);
// channels that are not heed topics (e.g. /scene) are skipped. A truncated file is
// played up to its last complete chunk.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "heed/core/status.hpp"
#include "heed/core/transport.hpp"

namespace heed::web {

struct ReplayOptions {
  double speed = 1.0;               // 2 = twice as fast; 0 = as fast as possible
  bool loop = false;
  std::vector<std::string> topics;  // only these (short or full names); empty = all
};

struct ReplayResult {
  std::int64_t published = 0;
  std::int64_t skipped = 0;   // not a heed topic, filtered out, or not decodable
  bool complete = false;      // the file ended with Data End
  std::string stop_reason;    // why reading stopped early (truncated file)
};

// Plays `file` onto `transport`; the error when it cannot be played (no such file, not
// MCAP, an unknown --topic).
Result<ReplayResult> replay(const std::filesystem::path& file, transport::Transport& transport,
                            const ReplayOptions& options, const std::atomic<bool>* stop = nullptr);

// `heed replay FILE.mcap [--speed X] [--loop] [--topic NAME]... [--config FILE]`.
int replay_main(int argc, char** argv);

}  // namespace heed::web

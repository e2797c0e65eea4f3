// The server's cumulative counters (ServerStats), written by every unit of the server
// from the io thread and read by WebServer::stats() from any thread.
#pragma once

#include <cstdint>
#include <mutex>

#include "heed/web/server.hpp"

namespace heed::web {

class SharedStats {
 public:
  void add(std::int64_t ServerStats::*field, std::int64_t n = 1) {
    std::lock_guard lock(mutex_);
    stats_.*field += n;
  }
  ServerStats get() const {
    std::lock_guard lock(mutex_);
    return stats_;
  }

 private:
  mutable std::mutex mutex_;
  ServerStats stats_;
};

}  // namespace heed::web

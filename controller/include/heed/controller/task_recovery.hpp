// Recovery from a failed task (SPEC §4): which (task, human, object) triples failed,
// and when each may be tried again.
//
// A task that fails (no plan after its retries, a grasp on nothing, a handover not
// completed) is not given up for good while its stimulus persists: its triple
//  - ranks below other work: a behaviour choosing among several targets takes one
//    that has not failed first, then a failed one that is due, then one still waiting
//    (rank()), so a second object is picked while the first waits;
//  - waits (waiting()) until its back-off has passed, executive.recovery.backoff_s
//    doubled at each further failure of the same triple up to
//    executive.recovery.backoff_max_s, or until the scene changed since the failure:
//    an object or a tracked person moved more than executive.recovery.scene_change_m,
//    appeared or went (what blocked the task may be gone);
//  - is forgotten when it completes (succeeded()).
// The executive does not start a waiting triple; once due it is started as any task,
// and its ExecutiveOutput::retry says how many times it failed before.
//
//   TaskRecovery recovery(params);
//   recovery.failed(state, human, object, facts, now_s);  // the task layer reported it
//   every tick: recovery.update(facts, now_s);            // back-offs end, scenes change
//
// Real-time safe after construction: at most kCapacity triples (the oldest is dropped
// beyond that), each with a snapshot of up to kSnapshot objects and people; ids are
// compared by hash in the snapshot. Not thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "heed/controller/attention_params.hpp"
#include "heed/core/messages.hpp"

namespace heed::controller {

class TaskRecovery {
 public:
  static constexpr std::size_t kCapacity = 16;  // failed triples remembered at once
  static constexpr std::size_t kSnapshot = 24;  // objects and people in a scene snapshot

  explicit TaskRecovery(const ExecutiveParams& params = {});
  void set_params(const ExecutiveParams& params) { params_ = params; }

  // The task layer reports a failure of this triple at `now_s`, in the scene `facts`.
  void failed(msg::ExecutiveState state, std::string_view human, std::string_view object,
              const msg::SpatialFacts& facts, double now_s);
  // The triple completed: forgotten.
  void succeeded(msg::ExecutiveState state, std::string_view human, std::string_view object);
  // Each attention tick: an entry whose back-off has passed or whose scene changed is due.
  void update(const msg::SpatialFacts& facts, double now_s);

  // How a behaviour ranks the triple among its candidates: 0 never failed (or
  // completed since), 1 failed and due, 2 failed and waiting. Lower first.
  int rank(msg::ExecutiveState state, std::string_view human, std::string_view object) const;
  // Failed at least once and not yet completed (rank > 0).
  bool deferred(msg::ExecutiveState state, std::string_view human, std::string_view object) const;
  // Failed and not yet due: not started.
  bool waiting(msg::ExecutiveState state, std::string_view human, std::string_view object) const;
  // Failures so far of the triple (0 if none).
  int failures(msg::ExecutiveState state, std::string_view human, std::string_view object) const;
  // The back-off after `failures` failures: backoff_s · 2^(failures − 1), at most backoff_max_s.
  double backoff_s(int failures) const;

  void reset();

 private:
  struct Thing {
    std::uint64_t id = 0;  // hash of "o:" + object id or "h:" + human id
    msg::Vec3 position{};
    bool person = false;
  };
  struct Entry {
    bool used = false;
    msg::ExecutiveState state = msg::ExecutiveState::Idle;
    std::string human, object;
    int failures = 0;
    double failed_at_s = 0;
    double retry_at_s = 0;
    bool due = false;
    std::array<Thing, kSnapshot> scene{};
    std::size_t scene_size = 0;
  };

  Entry* find(msg::ExecutiveState state, std::string_view human, std::string_view object);
  const Entry* find(msg::ExecutiveState state, std::string_view human, std::string_view object) const;
  static std::size_t snapshot(const msg::SpatialFacts& facts, std::array<Thing, kSnapshot>& out);
  bool changed(const Entry& e, const msg::SpatialFacts& facts) const;

  ExecutiveParams params_;
  std::array<Entry, kCapacity> entries_;
  std::array<Thing, kSnapshot> scratch_{};
};

}  // namespace heed::controller

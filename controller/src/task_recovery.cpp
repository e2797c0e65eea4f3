// Which failed tasks wait, and until when (see task_recovery.hpp).
#include "heed/controller/task_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "heed/controller/behaviour.hpp"

namespace heed::controller {
namespace {

std::uint64_t id_of(char kind, std::string_view id) {
  return std::hash<std::string_view>{}(id) * 31u + static_cast<std::uint64_t>(kind);
}

double distance(const msg::Vec3& a, const msg::Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

}  // namespace

TaskRecovery::TaskRecovery(const ExecutiveParams& params) : params_(params) {
  for (auto& e : entries_) {
    e.human.reserve(kIdCapacity);
    e.object.reserve(kIdCapacity);
  }
}

void TaskRecovery::reset() {
  for (auto& e : entries_) e.used = false;
}

TaskRecovery::Entry* TaskRecovery::find(msg::ExecutiveState state, std::string_view human, std::string_view object) {
  for (auto& e : entries_)
    if (e.used && e.state == state && e.human == human && e.object == object) return &e;
  return nullptr;
}

const TaskRecovery::Entry* TaskRecovery::find(msg::ExecutiveState state, std::string_view human,
                                              std::string_view object) const {
  return const_cast<TaskRecovery*>(this)->find(state, human, object);
}

std::size_t TaskRecovery::snapshot(const msg::SpatialFacts& facts, std::array<Thing, kSnapshot>& out) {
  std::size_t n = 0;
  for (const auto& o : facts.objects) {
    if (n == out.size()) break;
    if (!o.visible) continue;
    out[n++] = {id_of('o', o.id), o.pose.position, false};
  }
  for (const auto& h : facts.humans) {
    if (n == out.size()) break;
    if (!h.tracked) continue;
    out[n++] = {id_of('h', h.id), h.pelvis, true};
  }
  return n;
}

// Something new in view, a tracked person gone, or a thing moved beyond the threshold.
// An object that is not seen now counts as unchanged: a sensor dropout is not a change
// (an object taken away shows as a person's hand moving it first).
bool TaskRecovery::changed(const Entry& e, const msg::SpatialFacts& facts) const {
  auto& now = const_cast<std::array<Thing, kSnapshot>&>(scratch_);
  const std::size_t n = snapshot(facts, now);
  const auto* begin = e.scene.begin();
  const auto* end = e.scene.begin() + static_cast<std::ptrdiff_t>(e.scene_size);
  for (std::size_t i = 0; i < n; ++i) {
    const auto* before = std::find_if(begin, end, [&](const Thing& t) { return t.id == now[i].id; });
    if (before == end) return true;
    if (distance(before->position, now[i].position) > params_.scene_change_m) return true;
  }
  for (const auto* t = begin; t != end; ++t) {
    if (!t->person) continue;
    const bool still_tracked = std::any_of(facts.humans.begin(), facts.humans.end(), [&](const msg::HumanFacts& h) {
      return h.tracked && id_of('h', h.id) == t->id;
    });
    if (!still_tracked) return true;  // a person left (the scene or the sensors' view)
  }
  return false;
}

double TaskRecovery::backoff_s(int failures) const {
  if (failures <= 0) return 0.0;
  const double wait = params_.backoff_s * std::pow(2.0, std::min(failures - 1, 60));
  return std::min(wait, params_.backoff_max_s);
}

void TaskRecovery::failed(msg::ExecutiveState state, std::string_view human, std::string_view object,
                          const msg::SpatialFacts& facts, double now_s) {
  Entry* e = find(state, human, object);
  if (e == nullptr) {
    e = std::find_if(entries_.begin(), entries_.end(), [](const Entry& x) { return !x.used; });
    if (e == entries_.end())  // full: the one that failed longest ago makes room
      e = std::min_element(entries_.begin(), entries_.end(),
                           [](const Entry& a, const Entry& b) { return a.failed_at_s < b.failed_at_s; });
    e->used = true;
    e->state = state;
    e->human.assign(human);
    e->object.assign(object);
    e->failures = 0;
  }
  ++e->failures;
  e->failed_at_s = now_s;
  e->retry_at_s = now_s + backoff_s(e->failures);
  e->due = false;
  e->scene_size = snapshot(facts, e->scene);
}

void TaskRecovery::succeeded(msg::ExecutiveState state, std::string_view human, std::string_view object) {
  if (Entry* e = find(state, human, object)) e->used = false;
}

void TaskRecovery::update(const msg::SpatialFacts& facts, double now_s) {
  for (auto& e : entries_) {
    if (!e.used || e.due) continue;
    // A change in the scene ends the wait early, but not before the first back-off:
    // a person walking about would otherwise start a retry every few ticks.
    if (now_s >= e.retry_at_s || (now_s >= e.failed_at_s + params_.backoff_s && changed(e, facts))) e.due = true;
  }
}

int TaskRecovery::rank(msg::ExecutiveState state, std::string_view human, std::string_view object) const {
  const Entry* e = find(state, human, object);
  return e == nullptr ? 0 : e->due ? 1 : 2;
}

bool TaskRecovery::deferred(msg::ExecutiveState state, std::string_view human, std::string_view object) const {
  return find(state, human, object) != nullptr;
}

bool TaskRecovery::waiting(msg::ExecutiveState state, std::string_view human, std::string_view object) const {
  const Entry* e = find(state, human, object);
  return e != nullptr && !e->due;
}

int TaskRecovery::failures(msg::ExecutiveState state, std::string_view human, std::string_view object) const {
  const Entry* e = find(state, human, object);
  return e != nullptr ? e->failures : 0;
}

}  // namespace heed::controller

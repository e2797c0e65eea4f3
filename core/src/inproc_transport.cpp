#include "heed/core/inproc_transport.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace heed::transport {

namespace {
struct ReaderEntry {
  int id;
  Topic topic;
  detail::RawCallback on_sample;
  StatusCallback on_status;
  bool immediate = false;  // called in the publisher's thread, not queued
  std::int64_t lost_count = 0;
  std::int64_t regained_count = 0;
};
struct Pending {
  int reader_id;
  std::shared_ptr<const void> sample;  // null for a status change
  ReaderStatus status{};
  const void* writer_state = nullptr;  // the publishing transport's state
};
}  // namespace

struct InprocTransport::State {
  std::mutex mutex;  // guards pending and readers (publishers may be other threads)
  std::condition_variable arrived;
  std::deque<Pending> pending;
  std::map<int, ReaderEntry> readers;
  std::int64_t published = 0;
  std::int64_t delivered = 0;
  std::array<std::int64_t, kTopicCount> published_per_topic{};
  std::array<std::int64_t, kTopicCount> delivered_per_topic{};
  std::map<Topic, int> first_reader;  // the reader whose deliveries are counted per topic
  std::array<int, kTopicCount> writers_per_topic{};
};

class Bus {
 public:
  std::mutex mutex;
  std::vector<std::weak_ptr<InprocTransport::State>> members;
  std::array<std::deque<std::shared_ptr<const void>>, kTopicCount> retained;
  std::array<int, kTopicCount> alive_writers{};
  int next_reader_id = 1;

  // Calls f(state) for each live member; bus mutex held.
  template <class F> void each(F&& f) {
    for (auto& weak : members)
      if (auto s = weak.lock()) f(*s);
  }

  void announce(Topic topic, StatusKind kind) {
    const int t = static_cast<int>(topic);
    each([&](InprocTransport::State& s) {
      std::lock_guard lock(s.mutex);
      for (auto& [id, r] : s.readers) {
        if (r.topic != topic || !r.on_status) continue;
        auto& count = kind == StatusKind::LivelinessLost ? r.lost_count : r.regained_count;
        ++count;
        s.pending.push_back({id, nullptr, ReaderStatus{kind, topic, alive_writers[t], count}});
      }
      s.arrived.notify_all();
    });
  }
};

std::shared_ptr<Bus> make_bus() { return std::make_shared<Bus>(); }

namespace {
class InprocWriter final : public detail::RawWriter {
 public:
  InprocWriter(std::shared_ptr<Bus> bus, std::shared_ptr<InprocTransport::State> owner, Topic topic,
               const detail::TypeOps& ops, int depth)
      : bus_(std::move(bus)), owner_(std::move(owner)), topic_(topic), ops_(ops), depth_(depth) {
    std::lock_guard lock(bus_->mutex);
    ++bus_->alive_writers[static_cast<int>(topic_)];
    ++owner_->writers_per_topic[static_cast<int>(topic_)];
    bus_->announce(topic_, StatusKind::LivelinessRegained);
  }
  ~InprocWriter() override {
    std::lock_guard lock(bus_->mutex);
    --bus_->alive_writers[static_cast<int>(topic_)];
    --owner_->writers_per_topic[static_cast<int>(topic_)];
    bus_->announce(topic_, StatusKind::LivelinessLost);
  }
  void write(const void* sample) override {
    auto copy = ops_.clone(sample);
    {
      std::lock_guard own(owner_->mutex);
      ++owner_->published;
      ++owner_->published_per_topic[static_cast<int>(topic_)];
    }
    std::vector<detail::RawCallback> immediate;
    {
      std::lock_guard lock(bus_->mutex);
      const auto& info = topic_info(topic_);
      if (info.qos.durability == Durability::TransientLocal) {
        auto& kept = bus_->retained[static_cast<int>(topic_)];
        kept.push_back(copy);
        while (depth_ > 0 && static_cast<int>(kept.size()) > depth_) kept.pop_front();
      }
      bus_->each([&](InprocTransport::State& s) {
        std::lock_guard l(s.mutex);
        bool any = false;
        for (auto& [id, r] : s.readers) {
          if (r.topic != topic_) continue;
          if (r.immediate) {
            if (r.on_sample) immediate.push_back(r.on_sample);
            continue;
          }
          s.pending.push_back({id, copy, {}, owner_.get()});
          any = true;
        }
        if (any) s.arrived.notify_all();
      });
    }
    // After the locks: an immediate callback may publish in turn.
    for (const auto& f : immediate) f(copy.get());
  }

 private:
  std::shared_ptr<Bus> bus_;
  std::shared_ptr<InprocTransport::State> owner_;
  Topic topic_;
  const detail::TypeOps& ops_;
  int depth_;
};

class InprocReader final : public detail::RawReader {
 public:
  InprocReader(std::shared_ptr<Bus> bus, std::shared_ptr<InprocTransport::State> owner, int id,
               Topic topic)
      : bus_(std::move(bus)), owner_(std::move(owner)), id_(id), topic_(topic) {}
  ~InprocReader() override {
    std::lock_guard lock(owner_->mutex);
    owner_->readers.erase(id_);
    std::erase_if(owner_->pending, [&](const Pending& p) { return p.reader_id == id_; });
  }
  int alive_writers() const override {
    std::lock_guard lock(bus_->mutex);
    return bus_->alive_writers[static_cast<int>(topic_)];
  }

 private:
  std::shared_ptr<Bus> bus_;
  std::shared_ptr<InprocTransport::State> owner_;
  int id_;
  Topic topic_;
};
}  // namespace

InprocTransport::InprocTransport(std::shared_ptr<Bus> bus, std::string node_name)
    : bus_(std::move(bus)), name_(std::move(node_name)), state_(std::make_shared<State>()) {
  std::lock_guard lock(bus_->mutex);
  std::erase_if(bus_->members, [](const auto& w) { return w.expired(); });
  bus_->members.push_back(state_);
}

InprocTransport::~InprocTransport() = default;

std::unique_ptr<detail::RawWriter> InprocTransport::make_writer(Topic topic,
                                                                const detail::TypeOps& ops,
                                                                const QosOverride& qos) {
  const int depth = qos.depth.value_or(topic_info(topic).qos.depth);
  return std::make_unique<InprocWriter>(bus_, state_, topic, ops, depth);
}

std::unique_ptr<detail::RawReader> InprocTransport::make_reader(Topic topic,
                                                                detail::RawCallback on_sample,
                                                                StatusCallback on_status,
                                                                const QosOverride& qos) {
  std::lock_guard lock(bus_->mutex);
  const int id = bus_->next_reader_id++;
  std::lock_guard own(state_->mutex);
  state_->readers.emplace(id, ReaderEntry{id, topic, std::move(on_sample), std::move(on_status), qos.immediate});
  state_->first_reader.try_emplace(topic, id);
  for (const auto& kept : bus_->retained[static_cast<int>(topic)])
    state_->pending.push_back({id, kept, {}});
  return std::make_unique<InprocReader>(bus_, state_, id, topic);
}

int InprocTransport::poll() {
  int delivered = 0;
  for (;;) {
    Pending next;
    detail::RawCallback on_sample;
    StatusCallback on_status;
    {
      std::lock_guard lock(state_->mutex);
      if (state_->pending.empty()) break;
      next = std::move(state_->pending.front());
      state_->pending.pop_front();
      auto it = state_->readers.find(next.reader_id);
      if (it == state_->readers.end()) continue;
      // Copies of the callbacks so a callback may create or destroy readers.
      if (next.sample) on_sample = it->second.on_sample;
      else on_status = it->second.on_status;
      if (next.sample) {
        ++state_->delivered;
        const auto first = state_->first_reader.find(it->second.topic);
        if (next.writer_state != state_.get() && first != state_->first_reader.end() &&
            first->second == next.reader_id)
          ++state_->delivered_per_topic[static_cast<int>(it->second.topic)];
      }
    }
    if (next.sample && on_sample) on_sample(next.sample.get());
    else if (on_status) on_status(next.status);
    ++delivered;
  }
  return delivered;
}

int InprocTransport::wait(std::chrono::nanoseconds timeout) {
  {
    std::unique_lock lock(state_->mutex);
    state_->arrived.wait_for(lock, timeout, [&] { return !state_->pending.empty(); });
  }
  return poll();
}

std::int64_t InprocTransport::published_count() const {
  std::lock_guard lock(state_->mutex);
  return state_->published;
}

std::int64_t InprocTransport::delivered_count() const {
  std::lock_guard lock(state_->mutex);
  return state_->delivered;
}

std::int64_t InprocTransport::published_count(Topic topic) const {
  std::lock_guard lock(state_->mutex);
  return state_->published_per_topic[static_cast<int>(topic)];
}

std::int64_t InprocTransport::delivered_count(Topic topic) const {
  std::lock_guard lock(state_->mutex);
  return state_->delivered_per_topic[static_cast<int>(topic)];
}

bool InprocTransport::has_reader(Topic topic) const {
  std::lock_guard lock(state_->mutex);
  return state_->first_reader.contains(topic);
}

}  // namespace heed::transport

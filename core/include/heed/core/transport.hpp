// The typed publish/subscribe interface every heed node is written against.
//
// Two implementations: DdsTransport (dds_transport.hpp; Cyclone DDS between
// processes) and InprocTransport (inproc_transport.hpp; all nodes in one process).
// A node never knows which one it has.
//
// Threading: samples and status changes are delivered by `poll()` / `wait()` in the
// calling thread, never from a background thread, so a node needs no locks (the one
// exception is a reader that asks for it: QosOverride::immediate). A transport object
// is used by one thread.
//
//   auto transport = heed::transport::make_default("controller");
//   auto commands = transport->writer<msg::JointCommand>();
//   auto facts = transport->reader<msg::SpatialFacts>(
//       [&](const msg::SpatialFacts& f) { latest = f; });
//   while (running) { transport->wait(1ms); ... commands.publish(cmd); }
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "heed/core/topics.hpp"

namespace heed::transport {

enum class StatusKind : std::uint8_t {
  DeadlineMissed,      // a writer did not publish within the topic's deadline
  LivelinessLost,      // a writer stopped asserting liveliness (process dead or hung)
  LivelinessRegained,  // a writer (re)appeared
};

struct ReaderStatus {
  StatusKind kind;
  Topic topic;
  int alive_writers = 0;  // writers alive after this change
  std::int64_t total_count = 0;  // cumulative count of this kind of event
};

using StatusCallback = std::function<void(const ReaderStatus&)>;

namespace detail {
// Type-erased operations the typed layer hands to an implementation.
struct TypeOps {
  std::shared_ptr<const void> (*clone)(const void* sample);
};
template <class T> const TypeOps& type_ops() {
  static const TypeOps ops{[](const void* s) -> std::shared_ptr<const void> {
    return std::make_shared<const T>(*static_cast<const T*>(s));
  }};
  return ops;
}

class RawWriter {
 public:
  virtual ~RawWriter() = default;
  virtual void write(const void* sample) = 0;
  // Disposes the writer's instance so readers see it gone at once (clean shutdown).
  virtual void dispose() {}
};

class RawReader {
 public:
  virtual ~RawReader() = default;
  virtual int alive_writers() const = 0;
};

using RawCallback = std::function<void(const void* sample)>;
}  // namespace detail

// Optional per-endpoint QoS changes on top of the topic's profile.
struct QosOverride {
  std::optional<double> deadline_s;
  std::optional<double> liveliness_lease_s;
  std::optional<int> depth;
  // Readers only: deliver samples as they arrive (DdsTransport: from Cyclone's receive
  // thread, as a DDS listener; InprocTransport: in the publisher's thread) instead of
  // in poll()/wait(). For a latency-critical consumer (a pong, a command input that
  // must act within microseconds): the callback runs concurrently with the thread
  // that owns the transport, so it must synchronise whatever it touches. Statuses
  // (and a late joiner's retained sample in process) still come through poll()/wait().
  // DdsTransport refuses it in lock step (the barrier counts deliveries in the
  // caller's thread).
  bool immediate = false;
};

template <class T> class Writer {
 public:
  Writer() = default;
  explicit Writer(std::unique_ptr<detail::RawWriter> raw) : raw_(std::move(raw)) {}
  void publish(const T& sample) { raw_->write(&sample); }
  void dispose() { raw_->dispose(); }
  explicit operator bool() const { return raw_ != nullptr; }

 private:
  std::unique_ptr<detail::RawWriter> raw_;
};

template <class T> class Reader {
 public:
  Reader() = default;
  explicit Reader(std::unique_ptr<detail::RawReader> raw) : raw_(std::move(raw)) {}
  int alive_writers() const { return raw_->alive_writers(); }
  explicit operator bool() const { return raw_ != nullptr; }

 private:
  std::unique_ptr<detail::RawReader> raw_;
};

class Transport {
 public:
  virtual ~Transport() = default;

  template <class T> Writer<T> writer(const QosOverride& qos = {}) {
    return Writer<T>(make_writer(TopicOf<T>::value, detail::type_ops<T>(), qos));
  }

  template <class T>
  Reader<T> reader(std::function<void(const T&)> on_sample, StatusCallback on_status = {},
                   const QosOverride& qos = {}) {
    auto raw = [cb = std::move(on_sample)](const void* s) { cb(*static_cast<const T*>(s)); };
    return Reader<T>(make_reader(TopicOf<T>::value, std::move(raw), std::move(on_status), qos));
  }

  // Delivers every sample and status change that has arrived, in this thread.
  // Returns the number of callbacks made.
  virtual int poll() = 0;
  // Waits up to `timeout` for anything to arrive, then delivers it like poll().
  virtual int wait(std::chrono::nanoseconds timeout) = 0;
  // Cumulative number of samples this transport has written (all topics).
  virtual std::int64_t published_count() const = 0;
  // Cumulative number of samples this transport has delivered to readers.
  virtual std::int64_t delivered_count() const = 0;
  // Per topic: samples written by this transport, and samples of other transports
  // received by its first reader of that topic (the lock-step barrier's counts).
  virtual std::int64_t published_count(Topic topic) const = 0;
  virtual std::int64_t delivered_count(Topic topic) const = 0;
  // True when this transport has a reader of `topic` (lock-step: the topics whose
  // announced totals a node waits for). Fakes that do not know may keep the default.
  virtual bool has_reader(Topic /*topic*/) const { return false; }
  virtual std::string_view kind() const = 0;  // "dds" or "inproc"
  virtual std::string_view node_name() const = 0;

 protected:
  virtual std::unique_ptr<detail::RawWriter> make_writer(Topic topic, const detail::TypeOps& ops,
                                                         const QosOverride& qos) = 0;
  virtual std::unique_ptr<detail::RawReader> make_reader(Topic topic, detail::RawCallback on_sample,
                                                         StatusCallback on_status,
                                                         const QosOverride& qos) = 0;
};

}  // namespace heed::transport

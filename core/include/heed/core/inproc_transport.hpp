// The in-process transport: every node of a system in one process, sharing a Bus.
//
// A sample published on the bus is queued for every reader of its topic and
// delivered when that reader's transport is polled, in publication order, so a
// system stepped in a fixed order is deterministic. TRANSIENT_LOCAL topics keep
// their last `depth` samples for late readers. A transport that is destroyed counts
// as its writers losing liveliness. Deadlines are not monitored here (no wall
// clock): that is the DDS transport's job.
#pragma once

#include <memory>
#include <string>

#include "heed/core/transport.hpp"

namespace heed::transport {

class Bus;  // shared state of one in-process system

std::shared_ptr<Bus> make_bus();

class InprocTransport final : public Transport {
 public:
  InprocTransport(std::shared_ptr<Bus> bus, std::string node_name);
  ~InprocTransport() override;
  InprocTransport(const InprocTransport&) = delete;
  InprocTransport& operator=(const InprocTransport&) = delete;

  int poll() override;
  int wait(std::chrono::nanoseconds timeout) override;
  std::int64_t published_count() const override;
  std::int64_t delivered_count() const override;
  std::int64_t published_count(Topic topic) const override;
  std::int64_t delivered_count(Topic topic) const override;
  bool has_reader(Topic topic) const override;
  std::string_view kind() const override { return "inproc"; }
  std::string_view node_name() const override { return name_; }

  struct State;  // implementation detail, public for the bus

 protected:
  std::unique_ptr<detail::RawWriter> make_writer(Topic topic, const detail::TypeOps& ops,
                                                 const QosOverride& qos) override;
  std::unique_ptr<detail::RawReader> make_reader(Topic topic, detail::RawCallback on_sample,
                                                 StatusCallback on_status,
                                                 const QosOverride& qos) override;

 private:
  std::shared_ptr<Bus> bus_;
  std::string name_;
  std::shared_ptr<State> state_;
};

}  // namespace heed::transport

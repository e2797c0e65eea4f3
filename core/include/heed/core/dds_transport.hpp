// The Cyclone DDS transport: heed's topics between processes (and hosts).
//
// One DdsTransport is one DDS participant. Before creating it, the transport
// applies its Cyclone configuration itself (dds_create_domain with the XML of
// `DdsOptions::config_file`, deploy/dds/loopback.xml unless the user names another
// file), so Cyclone's own default (multicast on the main interface) is never used
// and CYCLONEDDS_URI is ignored. Several transports in one process share the domain
// instance of their domain id; the first one's configuration wins.
//
// QoS per endpoint: the topic's profile (topics.hpp) plus QosOverride: reliability,
// durability, KEEP_LAST depth (0 = KEEP_ALL), DEADLINE, automatic LIVELINESS lease
// (offered by writers, DdsOptions::liveliness_lease_s unless told; readers request an infinite lease unless told, so they match
// every writer and still hear when one dies). DEADLINE: readers request the override
// or the table's value; writers offer that, or else one nominal period of a periodic
// topic, so a reader asking for a deadline of one period or more always matches (DDS
// drops the match when the writer offers a longer deadline than the reader asks).
// In lock-step mode every endpoint is reliable and KEEP_ALL so no sample is ever
// dropped, and deadlines are off (simulated time is stepped, not wall-clock).
//
// Samples and status changes are delivered in poll()/wait() in the caller's thread
// (dds_take; a waitset for wait). A transport never receives its own samples
// (ignore-local at participant level), so delivered_count(topic) counts exactly the
// samples of other transports, as the lock-step barrier needs.
//
// The Cyclone headers stay out of this header: the C types are in dds_topics.cpp.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "heed/core/transport.hpp"

namespace heed::config {
class Config;
}

namespace heed::transport {

struct DdsOptions {
  std::string node_name = "heed";
  int domain_id = 0;  // config transport.domain_id
  // Empty: config::data_root()/"deploy/dds/loopback.xml".
  std::filesystem::path config_file;
  bool lockstep = false;  // every topic reliable, KEEP_ALL
  // The automatic LIVELINESS lease every writer offers unless its topic or override
  // names another (config transport.liveliness_lease_s; 0: none), so that any reader
  // hears within about a lease when a process is gone.
  double liveliness_lease_s = 0.0;
};

// A DDS endpoint seen through discovery (DCPSPublication / DCPSSubscription).
struct DiscoveredEndpoint {
  std::string topic_name;
  std::string type_name;
  bool writer = false;
  std::string participant;  // participant GUID, hex
  std::string node;         // the heed node name (endpoint user data), "" if not heed's
  bool local = false;       // belongs to this transport's participant
};

class DdsTransport final : public Transport {
 public:
  // Throws std::runtime_error when the configuration file cannot be read or Cyclone
  // refuses it or the participant (start-up errors, not data-path ones).
  explicit DdsTransport(DdsOptions options);
  ~DdsTransport() override;
  DdsTransport(const DdsTransport&) = delete;
  DdsTransport& operator=(const DdsTransport&) = delete;

  int poll() override;
  int wait(std::chrono::nanoseconds timeout) override;
  std::int64_t published_count() const override;
  std::int64_t delivered_count() const override;
  std::int64_t published_count(Topic topic) const override;
  std::int64_t delivered_count(Topic topic) const override;
  bool has_reader(Topic topic) const override;
  std::string_view kind() const override { return "dds"; }
  std::string_view node_name() const override { return options_.node_name; }

  const DdsOptions& options() const { return options_; }
  // The configuration actually applied (the file read, or the one already in force
  // for this domain in this process).
  const std::filesystem::path& applied_config() const;

  // Every endpoint discovered so far on the domain (including this participant's),
  // after letting discovery run for `settle`.
  std::vector<DiscoveredEndpoint> discovered_endpoints(std::chrono::nanoseconds settle);

  // Lock step (lockstep::wait_for_totals sets these): each reader of topic t delivers
  // at most limits[t] samples in total and holds the rest in Cyclone's reader cache
  // (KEEP_ALL in lock step, so nothing is lost) until a later limit lets them through.
  // So a node reacting to Clock k sees exactly the samples that Clock announces, not
  // another node's step-k output that happened to arrive early. -1: no limit.
  void set_delivery_limits(const std::vector<std::int64_t>& limits);
  void clear_delivery_limits();

  // Number of remote readers matched by this transport's writers of `topic`, and of
  // remote writers matched by its readers (for start-up handshakes and tests).
  int matched_readers(Topic topic) const;
  int matched_writers(Topic topic) const;

  struct Impl;  // implementation detail (dds_transport.cpp)

 protected:
  std::unique_ptr<detail::RawWriter> make_writer(Topic topic, const detail::TypeOps& ops,
                                                 const QosOverride& qos) override;
  std::unique_ptr<detail::RawReader> make_reader(Topic topic, detail::RawCallback on_sample,
                                                 StatusCallback on_status,
                                                 const QosOverride& qos) override;

 private:
  DdsOptions options_;
  std::shared_ptr<Impl> impl_;
};

// Options from the parameter file: transport.domain_id and transport.dds_config
// (relative to config::data_root()). An explicit `config_file` overrides the latter.
DdsOptions dds_options_from_config(std::string node_name, const config::Config& config,
                                   const std::filesystem::path& config_file = {});

// The transport a process main uses: DDS with the options above.
std::unique_ptr<Transport> make_default_transport(std::string node_name,
                                                  const config::Config& config,
                                                  bool lockstep = false);

}  // namespace heed::transport

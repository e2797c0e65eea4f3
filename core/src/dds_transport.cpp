// The Cyclone DDS transport (dds_transport.hpp): RAII over the C API, QoS from the
// topic table, delivery in the caller's thread.
#include "heed/core/dds_transport.hpp"

#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <dds/dds.h>

#include "dds_topics.hpp"
#include "heed/core/config.hpp"

namespace heed::transport {

namespace {

using dds_detail::Arena;
using dds_detail::TopicCodec;

dds_duration_t to_duration(double seconds) {
  return static_cast<dds_duration_t>(seconds * 1e9);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("DDS transport: cannot read the Cyclone configuration " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// One Cyclone domain instance per domain id in this process, created explicitly
// with heed's configuration and shared by every transport on that id.
class DomainRegistry {
 public:
  struct Lease {
    dds_entity_t domain;
    std::filesystem::path config;
  };
  static DomainRegistry& instance() {
    static DomainRegistry registry;
    return registry;
  }
  Lease acquire(int domain_id, const std::filesystem::path& config_file) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      ++it->second.users;
      return {it->second.domain, it->second.config};
    }
    const std::string xml = read_file(config_file);
    const dds_entity_t domain = dds_create_domain(static_cast<dds_domainid_t>(domain_id), xml.c_str());
    if (domain < 0)
      throw std::runtime_error("DDS transport: Cyclone refused the configuration " + config_file.string() +
                               " for domain " + std::to_string(domain_id) + ": " +
                               dds_strretcode(domain));
    domains_.emplace(domain_id, Entry{domain, config_file, 1});
    return {domain, config_file};
  }
  void release(int domain_id) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it == domains_.end()) return;
    if (--it->second.users == 0) {
      dds_delete(it->second.domain);
      domains_.erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t domain;
    std::filesystem::path config;
    int users;
  };
  std::mutex mutex_;
  std::map<int, Entry> domains_;
};

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

std::string guid_hex(const dds_guid_t& guid) {
  std::string out;
  char byte[3];
  for (unsigned char v : guid.v) {
    std::snprintf(byte, sizeof byte, "%02x", v);
    out += byte;
  }
  return out;
}

}  // namespace

namespace dds_detail {
dds_entity_t acquire_domain(int domain_id, const std::filesystem::path& config_file,
                            std::filesystem::path* applied) {
  const auto lease = DomainRegistry::instance().acquire(domain_id, config_file);
  if (applied) *applied = lease.config;
  return lease.domain;
}
void release_domain(int domain_id) { DomainRegistry::instance().release(domain_id); }
}  // namespace dds_detail

struct ReaderSlot {
  int id = 0;
  Topic topic{};
  dds_entity_t reader = 0;
  detail::RawCallback on_sample;
  StatusCallback on_status;
  std::vector<std::shared_ptr<void>> pool;  // reused C++ samples, one per sample of a batch
  std::atomic<bool> closed{false};
  // QosOverride::immediate: samples are taken and delivered by the listener below on
  // Cyclone's receive thread; poll() reports only statuses for this reader.
  bool immediate = false;
  std::atomic<std::int64_t> immediate_delivered{0};
  // Status changes read from Cyclone but not yet reported.
  int pending_lost = 0;
  int pending_regained = 0;
  int pending_deadline = 0;
  int alive_writers = 0;
  std::int64_t delivered = 0;  // samples handed to on_sample
  std::int64_t lost_total = 0;
  std::int64_t regained_total = 0;
  std::int64_t deadline_total = 0;

  void refresh_liveliness() {
    dds_liveliness_changed_status_t st{};
    if (dds_get_liveliness_changed_status(reader, &st) < 0) return;
    alive_writers = static_cast<int>(st.alive_count);
    // A writer going not-alive: alive -1, not-alive +1; deleted while alive: alive -1.
    if (st.alive_count_change < 0 || st.not_alive_count_change > 0)
      pending_lost += std::max(-st.alive_count_change, st.not_alive_count_change);
    if (st.alive_count_change > 0) pending_regained += st.alive_count_change;
  }
};

namespace {
constexpr int kTakeBatch = 16;

// Takes up to `max` (≤ kTakeBatch) samples of `reader`: every valid one is converted
// into the slot's pool of C++ samples and the loan returned before the caller runs any
// callback, so a callback may destroy readers. Returns how many were taken (≤ 0: none)
// and sets `valid` to how many pool entries hold a sample.
dds_return_t take_into_pool(ReaderSlot& slot, dds_entity_t reader, std::uint32_t max, int& valid) {
  const TopicCodec& c = dds_detail::codec(slot.topic);
  void* loan[kTakeBatch] = {};
  dds_sample_info_t info[kTakeBatch];
  const dds_return_t n = dds_take(reader, loan, info, kTakeBatch, max);
  valid = 0;
  if (n <= 0) return n;
  for (dds_return_t i = 0; i < n; ++i) {
    if (!info[i].valid_data) continue;
    if (static_cast<int>(slot.pool.size()) <= valid) slot.pool.push_back(c.make_cpp());
    c.from_c(loan[i], slot.pool[static_cast<std::size_t>(valid)].get());
    ++valid;
  }
  dds_return_loan(reader, loan, n);
  return n;
}

// DATA_AVAILABLE listener of an immediate reader, on Cyclone's receive thread: takes
// every sample and hands it to the callback at once. dds_delete of the reader waits for
// a running listener, so the slot outlives every call.
void deliver_immediately(dds_entity_t reader, void* arg) {
  auto* slot = static_cast<ReaderSlot*>(arg);
  while (!slot->closed) {
    int valid = 0;
    const dds_return_t n = take_into_pool(*slot, reader, kTakeBatch, valid);
    if (n <= 0) break;
    for (int i = 0; i < valid && !slot->closed; ++i) {
      slot->immediate_delivered.fetch_add(1, std::memory_order_relaxed);
      if (slot->on_sample) slot->on_sample(slot->pool[static_cast<std::size_t>(i)].get());
    }
    if (n < kTakeBatch) break;
  }
}
}  // namespace

struct DdsTransport::Impl {
  int domain_id = 0;
  std::filesystem::path applied_config;
  dds_entity_t participant = 0;
  dds_entity_t waitset = 0;
  dds_guid_t participant_guid{};
  bool lockstep = false;
  double writer_lease_s = 0.0;  // DdsOptions::liveliness_lease_s
  std::string node_name;
  std::array<dds_entity_t, kTopicCount> topics{};
  std::map<int, std::shared_ptr<ReaderSlot>> readers;
  std::array<std::vector<dds_entity_t>, kTopicCount> writers;
  std::array<int, kTopicCount> first_reader{};  // reader id whose deliveries count; 0 none
  // Lock step: per topic, how many samples each reader may have delivered; -1 = no limit.
  std::array<std::int64_t, kTopicCount> limits = [] {
    std::array<std::int64_t, kTopicCount> a{};
    a.fill(-1);
    return a;
  }();
  std::array<std::atomic<std::int64_t>, kTopicCount> published{};
  std::array<std::int64_t, kTopicCount> delivered{};
  std::atomic<std::int64_t> published_total{0};
  std::int64_t delivered_total = 0;
  int next_reader_id = 1;
  dds_entity_t builtin_publications = 0;
  dds_entity_t builtin_subscriptions = 0;

  ~Impl() {
    if (participant > 0) dds_delete(participant);  // deletes every child entity
    if (participant != 0) DomainRegistry::instance().release(domain_id);
  }

  dds_entity_t topic(Topic t) {
    auto& handle = topics[static_cast<std::size_t>(t)];
    if (handle > 0) return handle;
    const auto& info = topic_info(t);
    const std::string name(info.name);
    handle = dds_create_topic(participant, dds_detail::codec(t).descriptor, name.c_str(), nullptr, nullptr);
    if (handle < 0)
      throw std::runtime_error("DDS transport: cannot create topic " + name + ": " + dds_strretcode(handle));
    return handle;
  }

  QosPtr qos_for(Topic t, const QosOverride& o, bool writer) const {
    const auto& p = topic_info(t).qos;
    QosPtr q(dds_create_qos());
    const bool reliable = lockstep || p.reliability == Reliability::Reliable;
    dds_qset_reliability(q.get(), reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                         DDS_SECS(1));
    const bool transient = p.durability == Durability::TransientLocal;
    dds_qset_durability(q.get(), transient ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    const int depth = o.depth.value_or(p.depth);
    if (lockstep || depth <= 0) dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    else dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, depth);
    if (transient && depth > 1)
      dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    // DEADLINE matches only if the writer offers no more than the reader requests, so
    // a writer of a periodic topic offers one nominal period unless told otherwise:
    // any reader asking for a deadline of at least one period then matches. In lock
    // step, time is stepped, not wall-clock: no deadlines on either side.
    const double rate = topic_info(t).nominal_rate_hz;
    double deadline = o.deadline_s.value_or(p.deadline_s);
    if (writer && deadline <= 0 && rate > 0) deadline = 1.0 / rate;
    if (!lockstep && deadline > 0) dds_qset_deadline(q.get(), to_duration(deadline));
    // Writers offer their lease; readers request an infinite one unless told, so they
    // match every writer and still hear of each writer's liveliness.
    const double lease = writer ? o.liveliness_lease_s.value_or(p.liveliness_lease_s > 0 ? p.liveliness_lease_s : writer_lease_s)
                                : o.liveliness_lease_s.value_or(0.0);
    if (lease > 0) dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, to_duration(lease));
    dds_qset_ignorelocal(q.get(), DDS_IGNORELOCAL_PARTICIPANT);
    const std::string user = "node=" + node_name;
    dds_qset_userdata(q.get(), user.data(), user.size());
    return q;
  }

  // Reports pending status changes and delivers every waiting sample of one reader.
  int drain(const std::shared_ptr<ReaderSlot>& slot) {
    int callbacks = 0;
    uint32_t changes = 0;
    if (dds_get_status_changes(slot->reader, &changes) < 0) return 0;
    if (changes & DDS_LIVELINESS_CHANGED_STATUS) slot->refresh_liveliness();
    if (changes & DDS_REQUESTED_DEADLINE_MISSED_STATUS) {
      dds_requested_deadline_missed_status_t st{};
      if (dds_get_requested_deadline_missed_status(slot->reader, &st) >= 0 && st.total_count_change > 0)
        slot->pending_deadline += st.total_count_change;
    }
    callbacks += report(slot);
    if (slot->immediate) return callbacks;  // its samples go through the listener
    const auto t = static_cast<std::size_t>(slot->topic);
    // Takes in batches (take_into_pool); a batch smaller than asked for means the
    // reader is empty.
    const std::int64_t limit = limits[t];
    while (!slot->closed) {
      std::uint32_t max = kTakeBatch;
      if (limit >= 0) {  // lock step: hold back what the current Clock does not announce
        if (slot->delivered >= limit) {
          // Leave the held samples in the cache but reset DATA_AVAILABLE, or the
          // waitset would wake at once, forever (a new sample sets it again).
          uint32_t status = 0;
          (void)dds_take_status(slot->reader, &status, DDS_DATA_AVAILABLE_STATUS);
          break;
        }
        max = static_cast<std::uint32_t>(std::min<std::int64_t>(kTakeBatch, limit - slot->delivered));
      }
      int valid = 0;
      const dds_return_t n = take_into_pool(*slot, slot->reader, max, valid);
      if (n <= 0) break;
      for (int i = 0; i < valid && !slot->closed; ++i) {
        ++slot->delivered;
        ++delivered_total;
        if (first_reader[t] == slot->id) ++delivered[t];
        if (slot->on_sample) slot->on_sample(slot->pool[static_cast<std::size_t>(i)].get());
        ++callbacks;
      }
      if (n < static_cast<dds_return_t>(max)) break;
    }
    return callbacks;
  }

  int report(const std::shared_ptr<ReaderSlot>& slot) {
    int callbacks = 0;
    auto emit = [&](StatusKind kind, std::int64_t& total, int& pending) {
      if (pending <= 0) return;
      total += pending;
      pending = 0;
      if (slot->on_status && !slot->closed) {
        slot->on_status(ReaderStatus{kind, slot->topic, slot->alive_writers, total});
        ++callbacks;
      }
    };
    emit(StatusKind::LivelinessLost, slot->lost_total, slot->pending_lost);
    emit(StatusKind::LivelinessRegained, slot->regained_total, slot->pending_regained);
    emit(StatusKind::DeadlineMissed, slot->deadline_total, slot->pending_deadline);
    return callbacks;
  }
};

namespace {

class DdsWriter final : public detail::RawWriter {
 public:
  DdsWriter(std::shared_ptr<DdsTransport::Impl> impl, Topic topic, dds_entity_t writer)
      : impl_(std::move(impl)), topic_(topic), writer_(writer), codec_(dds_detail::codec(topic)),
        sample_(std::make_unique<std::max_align_t[]>(codec_.c_size / sizeof(std::max_align_t) + 1)) {
    impl_->writers[static_cast<std::size_t>(topic_)].push_back(writer_);
  }
  ~DdsWriter() override {
    std::erase(impl_->writers[static_cast<std::size_t>(topic_)], writer_);
    dds_delete(writer_);
  }
  void write(const void* sample) override {
    std::memset(sample_.get(), 0, codec_.c_size);
    codec_.to_c(sample, sample_.get(), arena_);
    const dds_return_t rc = dds_write(writer_, sample_.get());
    arena_.reset();
    if (rc < 0) {
      // Only possible with a reliable KEEP_ALL reader that stopped reading for longer
      // than max_blocking_time; counted as not written so the barrier notices.
      std::fprintf(stderr, "heed: DDS write on %s failed: %s\n",
                   std::string(topic_info(topic_).name).c_str(), dds_strretcode(rc));
      return;
    }
    ++impl_->published[static_cast<std::size_t>(topic_)];
    ++impl_->published_total;
  }
  void dispose() override {
    std::memset(sample_.get(), 0, codec_.c_size);
    (void)dds_dispose(writer_, sample_.get());
  }

 private:
  std::shared_ptr<DdsTransport::Impl> impl_;
  Topic topic_;
  dds_entity_t writer_;
  const TopicCodec& codec_;
  std::unique_ptr<std::max_align_t[]> sample_;
  Arena arena_;
};

class DdsReader final : public detail::RawReader {
 public:
  DdsReader(std::shared_ptr<DdsTransport::Impl> impl, std::shared_ptr<ReaderSlot> slot)
      : impl_(std::move(impl)), slot_(std::move(slot)) {}
  ~DdsReader() override {
    slot_->closed = true;
    (void)dds_waitset_detach(impl_->waitset, slot_->reader);
    dds_delete(slot_->reader);
    impl_->readers.erase(slot_->id);
  }
  int alive_writers() const override {
    slot_->refresh_liveliness();
    return slot_->alive_writers;
  }

 private:
  std::shared_ptr<DdsTransport::Impl> impl_;
  std::shared_ptr<ReaderSlot> slot_;
};

}  // namespace

DdsTransport::DdsTransport(DdsOptions options) : options_(std::move(options)), impl_(std::make_shared<Impl>()) {
  if (options_.config_file.empty()) options_.config_file = config::data_root() / "deploy/dds/loopback.xml";
  impl_->domain_id = options_.domain_id;
  impl_->lockstep = options_.lockstep;
  impl_->writer_lease_s = options_.liveliness_lease_s;
  impl_->node_name = options_.node_name;
  const auto lease = DomainRegistry::instance().acquire(options_.domain_id, options_.config_file);
  impl_->applied_config = lease.config;
  QosPtr pq(dds_create_qos());
  const std::string user = "node=" + options_.node_name;
  dds_qset_userdata(pq.get(), user.data(), user.size());
  dds_qset_entity_name(pq.get(), options_.node_name.c_str());
  impl_->participant = dds_create_participant(static_cast<dds_domainid_t>(options_.domain_id), pq.get(), nullptr);
  if (impl_->participant < 0) {
    const auto rc = impl_->participant;
    impl_->participant = 0;
    DomainRegistry::instance().release(options_.domain_id);
    throw std::runtime_error(std::string("DDS transport: cannot create the participant: ") + dds_strretcode(rc));
  }
  (void)dds_get_guid(impl_->participant, &impl_->participant_guid);
  impl_->waitset = dds_create_waitset(impl_->participant);
}

DdsTransport::~DdsTransport() = default;

const std::filesystem::path& DdsTransport::applied_config() const { return impl_->applied_config; }

std::unique_ptr<detail::RawWriter> DdsTransport::make_writer(Topic topic, const detail::TypeOps&,
                                                             const QosOverride& qos) {
  const auto q = impl_->qos_for(topic, qos, true);
  const dds_entity_t w = dds_create_writer(impl_->participant, impl_->topic(topic), q.get(), nullptr);
  if (w < 0)
    throw std::runtime_error("DDS transport: cannot create a writer of " +
                             std::string(topic_info(topic).name) + ": " + dds_strretcode(w));
  return std::make_unique<DdsWriter>(impl_, topic, w);
}

std::unique_ptr<detail::RawReader> DdsTransport::make_reader(Topic topic, detail::RawCallback on_sample,
                                                             StatusCallback on_status,
                                                             const QosOverride& qos) {
  if (qos.immediate && impl_->lockstep)
    throw std::invalid_argument("DDS transport: an immediate reader of " + std::string(topic_info(topic).name) +
                                " cannot be used in lock step");
  const auto q = impl_->qos_for(topic, qos, false);
  auto slot = std::make_shared<ReaderSlot>();
  slot->id = impl_->next_reader_id++;
  slot->topic = topic;
  slot->on_sample = std::move(on_sample);
  slot->on_status = std::move(on_status);
  slot->immediate = qos.immediate;
  dds_listener_t* listener = nullptr;
  if (qos.immediate) {
    listener = dds_create_listener(slot.get());
    dds_lset_data_available(listener, deliver_immediately);
  }
  const dds_entity_t r = dds_create_reader(impl_->participant, impl_->topic(topic), q.get(), listener);
  if (listener) dds_delete_listener(listener);  // the reader keeps its own copy
  if (r < 0)
    throw std::runtime_error("DDS transport: cannot create a reader of " +
                             std::string(topic_info(topic).name) + ": " + dds_strretcode(r));
  // An immediate reader's DATA_AVAILABLE is the listener's, so its waitset entry only
  // wakes for statuses.
  (void)dds_set_status_mask(r, (qos.immediate ? 0u : DDS_DATA_AVAILABLE_STATUS) | DDS_LIVELINESS_CHANGED_STATUS |
                                   DDS_REQUESTED_DEADLINE_MISSED_STATUS);
  slot->reader = r;
  auto& first = impl_->first_reader[static_cast<std::size_t>(topic)];
  if (first == 0) first = slot->id;
  impl_->readers.emplace(slot->id, slot);
  (void)dds_waitset_attach(impl_->waitset, r, static_cast<dds_attach_t>(slot->id));
  return std::make_unique<DdsReader>(impl_, slot);
}

int DdsTransport::poll() {
  int callbacks = 0;
  // A snapshot, since callbacks may create or destroy readers.
  std::vector<std::shared_ptr<ReaderSlot>> slots;
  slots.reserve(impl_->readers.size());
  for (const auto& [id, slot] : impl_->readers) slots.push_back(slot);
  for (const auto& slot : slots)
    if (!slot->closed) callbacks += impl_->drain(slot);
  return callbacks;
}

int DdsTransport::wait(std::chrono::nanoseconds timeout) {
  // No poll() first: a reader with anything undelivered (data, or a status change not
  // yet read) is triggered, so the waitset returns at once. poll() leaves no reader
  // triggered, so waiting never spins.
  const dds_return_t triggered =
      dds_waitset_wait(impl_->waitset, nullptr, 0, static_cast<dds_duration_t>(timeout.count()));
  if (triggered <= 0) return 0;
  return poll();
}

std::int64_t DdsTransport::published_count() const { return impl_->published_total; }
std::int64_t DdsTransport::delivered_count() const {
  std::int64_t immediate = 0;
  for (const auto& [id, slot] : impl_->readers) immediate += slot->immediate_delivered.load(std::memory_order_relaxed);
  return impl_->delivered_total + immediate;
}
std::int64_t DdsTransport::published_count(Topic topic) const {
  return impl_->published[static_cast<std::size_t>(topic)];
}
std::int64_t DdsTransport::delivered_count(Topic topic) const {
  return impl_->delivered[static_cast<std::size_t>(topic)];
}
bool DdsTransport::has_reader(Topic topic) const {
  return impl_->first_reader[static_cast<std::size_t>(topic)] != 0;
}

void DdsTransport::set_delivery_limits(const std::vector<std::int64_t>& limits) {
  for (int i = 0; i < kTopicCount; ++i) {
    const auto t = static_cast<std::size_t>(i);
    impl_->limits[t] = t < limits.size() && limits[t] >= 0 ? limits[t] : -1;
  }
}

void DdsTransport::clear_delivery_limits() { impl_->limits.fill(-1); }

int DdsTransport::matched_readers(Topic topic) const {
  int total = 0;
  for (const auto w : impl_->writers[static_cast<std::size_t>(topic)]) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(w, &st) >= 0) total += static_cast<int>(st.current_count);
  }
  return total;
}

int DdsTransport::matched_writers(Topic topic) const {
  int total = 0;
  for (const auto& [id, slot] : impl_->readers) {
    if (slot->topic != topic) continue;
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(slot->reader, &st) >= 0) total += static_cast<int>(st.current_count);
  }
  return total;
}

std::vector<DiscoveredEndpoint> DdsTransport::discovered_endpoints(std::chrono::nanoseconds settle) {
  if (impl_->builtin_publications == 0) {
    impl_->builtin_publications =
        dds_create_reader(impl_->participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    impl_->builtin_subscriptions =
        dds_create_reader(impl_->participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  }
  std::this_thread::sleep_for(settle);
  std::vector<DiscoveredEndpoint> out;
  const std::string self = guid_hex(impl_->participant_guid);
  for (const auto& [reader, is_writer] : {std::pair{impl_->builtin_publications, true},
                                         std::pair{impl_->builtin_subscriptions, false}}) {
    if (reader < 0) continue;
    constexpr int kBatch = 64;
    void* loan[kBatch] = {};
    dds_sample_info_t info[kBatch];
    // read (not take) so a second call sees the same endpoints; only alive instances.
    const dds_return_t n = dds_read_mask(reader, loan, info, kBatch, kBatch,
                                         DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(loan[i]);
      DiscoveredEndpoint d;
      d.topic_name = e->topic_name ? e->topic_name : "";
      d.type_name = e->type_name ? e->type_name : "";
      d.writer = is_writer;
      d.participant = guid_hex(e->participant_key);
      void* user = nullptr;
      size_t size = 0;
      if (e->qos && dds_qget_userdata(e->qos, &user, &size) && user) {
        const std::string text(static_cast<const char*>(user), size);
        if (text.rfind("node=", 0) == 0) d.node = text.substr(5);
        dds_free(user);
      }
      d.local = d.participant == self;
      out.push_back(std::move(d));
    }
    if (n > 0) dds_return_loan(reader, loan, n);
  }
  return out;
}

DdsOptions dds_options_from_config(std::string node_name, const config::Config& config,
                                   const std::filesystem::path& config_file) {
  DdsOptions o;
  o.node_name = std::move(node_name);
  o.domain_id = config.integer("transport.domain_id");
  o.liveliness_lease_s = config.number("transport.liveliness_lease_s");
  if (!config_file.empty()) {
    o.config_file = config_file;
  } else {
    const std::filesystem::path named = config.string("transport.dds_config");
    o.config_file = named.empty() ? config::data_root() / "deploy/dds/loopback.xml"
                    : named.is_absolute() ? named
                                          : config::data_root() / named;
  }
  return o;
}

std::unique_ptr<Transport> make_default_transport(std::string node_name, const config::Config& config,
                                                  bool lockstep) {
  auto o = dds_options_from_config(std::move(node_name), config);
  o.lockstep = lockstep;
  return std::make_unique<DdsTransport>(std::move(o));
}

}  // namespace heed::transport

#include "heed/eval/mcap_trial_recorder.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <nlohmann/json.hpp>

#include "heed/core/message_json.hpp"
#include "heed/core/topic_readers.hpp"
#include "heed/mcap/mcap.hpp"

namespace heed::eval {
namespace {

using transport::Topic;

using transport::ReaderHolder;
using transport::ReaderHolderBase;
using transport::stamp_of;

}  // namespace

std::vector<Topic> mcap_trial_topics() {
  std::vector<Topic> topics;
  for (int t = 0; t < transport::kTopicCount; ++t) {
    const auto topic = static_cast<Topic>(t);
    if (topic == Topic::Clock || topic == Topic::StepAck || topic == Topic::Heartbeat) continue;
    topics.push_back(topic);
  }
  return topics;
}

struct McapTrialRecorder::Impl {
  McapTrialOptions options;
  mcap::Writer writer;
  std::vector<std::unique_ptr<ReaderHolderBase>> readers;
  std::array<std::uint16_t, transport::kTopicCount> channel{};
  std::array<std::int64_t, transport::kTopicCount> last_kept{};  // sim ns of the last kept sample
  std::array<std::int64_t, transport::kTopicCount> min_gap{};    // thinning interval (0 = none)
  std::int64_t now_ns = 0, last_log_ns = 0;

  template <class T> void on_sample(const T& sample) {
    if (!writer.is_open()) return;
    constexpr Topic topic = transport::TopicOf<T>::value;
    const auto i = static_cast<std::size_t>(topic);
    const std::int64_t stamp = stamp_of(sample);
    const std::int64_t t = std::max(stamp > 0 ? stamp : now_ns, last_log_ns);
    if (min_gap[i] > 0 && channel[i] != 0 && t - last_kept[i] < min_gap[i]) return;
    last_kept[i] = t;
    last_log_ns = t;
    if (channel[i] == 0) {
      const auto schema = writer.add_schema(std::string(msg::schema_name(topic)), "jsonschema", msg::json_schema(topic));
      channel[i] = writer.add_channel(schema, std::string(transport::topic_info(topic).name), "json");
    }
    const std::string text = nlohmann::json(sample).dump();
    (void)writer.write(channel[i], t, stamp > 0 ? stamp : t, text);
  }
};

McapTrialRecorder::McapTrialRecorder(transport::Transport& transport, McapTrialOptions options)
    : impl_(std::make_unique<Impl>()) {
  auto& impl = *impl_;
  impl.options = options;
  for (const auto topic : mcap_trial_topics()) {
    const auto& info = transport::topic_info(topic);
    if (options.max_rate_hz > 0 && info.nominal_rate_hz > options.max_rate_hz)
      impl.min_gap[static_cast<std::size_t>(topic)] =
          static_cast<std::int64_t>(std::llround(1e9 / options.max_rate_hz)) - 1;  // 1 ns slack for rounding
    msg::visit_message_type(topic, [&](auto type) {
      using T = typename decltype(type)::type;
      impl.readers.push_back(std::make_unique<ReaderHolder<T>>(
          transport.reader<T>([&impl](const T& sample) { impl.on_sample(sample); })));
      return 0;
    });
  }
}

McapTrialRecorder::~McapTrialRecorder() {
  if (impl_->writer.is_open()) (void)impl_->writer.close();
}

void McapTrialRecorder::on_clock(const msg::Clock& clock) { impl_->now_ns = std::max(impl_->now_ns, clock.stamp_ns); }

Status McapTrialRecorder::open(const std::filesystem::path& file) {
  mcap::WriterOptions o;
  o.library = "heed-eval";
  o.chunk_bytes = 1024 * 1024;
  o.chunk_duration_ns = 5'000'000'000;  // simulated time: few, large chunks
  o.compression = "zstd";                // JSON: about a tenth of its size
  o.zstd_level = 1;
  impl_->channel.fill(0);
  impl_->last_kept.fill(0);
  return impl_->writer.open(file, o);
}

Status McapTrialRecorder::close() {
  if (!impl_->writer.is_open()) return {};
  return impl_->writer.close();
}

std::int64_t McapTrialRecorder::messages() const { return impl_->writer.message_count(); }

}  // namespace heed::eval

// MCAP replay onto the transport (see replay.hpp).
#include "heed/web/replay.hpp"

#include <CLI/CLI.hpp>

#include <array>
#include <csignal>
#include <functional>
#include <iostream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/message_json.hpp"
#include "heed/mcap/mcap.hpp"

namespace heed::web {
namespace {

using nlohmann::json;
using transport::Topic;

std::atomic<bool> g_replay_signalled{false};
extern "C" void on_replay_signal(int) { g_replay_signalled = true; }

// A writer for one topic that takes the JSON form of its message.
struct JsonPublisher {
  virtual ~JsonPublisher() = default;
  virtual void publish(const json& j) = 0;
};
template <class T> struct TypedPublisher final : JsonPublisher {
  explicit TypedPublisher(transport::Writer<T> w) : writer(std::move(w)) {}
  void publish(const json& j) override { writer.publish(j.get<T>()); }
  transport::Writer<T> writer;
};

}  // namespace

Result<ReplayResult> replay(const std::filesystem::path& file, transport::Transport& transport,
                            const ReplayOptions& options, const std::atomic<bool>* stop) {
  ReplayResult result;
  std::vector<Topic> wanted;
  for (const auto& name : options.topics) {
    const auto t = transport::find_topic(name);
    if (!t) return Error{"--topic " + name + ": not a heed topic"};
    wanted.push_back(*t);
  }
  std::array<std::unique_ptr<JsonPublisher>, transport::kTopicCount> publishers;
  auto stopped = [&] { return (stop && *stop) || g_replay_signalled; };
  do {
    mcap::Reader reader;
    if (auto s = reader.open(file); !s) return s;
    std::int64_t first_log = -1;
    auto wall_start = std::chrono::steady_clock::now();
    while (auto message = reader.next()) {
      if (stopped()) return result;
      const auto channel = reader.channels().find(message->channel_id);
      const auto topic = channel == reader.channels().end() ? std::nullopt
                                                            : transport::find_topic(channel->second.topic);
      if (!topic || channel->second.message_encoding != "json" ||
          (!wanted.empty() && std::find(wanted.begin(), wanted.end(), *topic) == wanted.end())) {
        ++result.skipped;
        continue;
      }
      if (options.speed > 0) {
        if (first_log < 0) first_log = message->log_time;
        const auto due = wall_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                          static_cast<double>(message->log_time - first_log) / options.speed));
        while (std::chrono::steady_clock::now() < due && !stopped()) {
          transport.wait(std::min<std::chrono::nanoseconds>(due - std::chrono::steady_clock::now(),
                                                            std::chrono::milliseconds(5)));
        }
      }
      auto& publisher = publishers[static_cast<std::size_t>(*topic)];
      if (!publisher) {
        publisher = msg::visit_message_type(*topic, [&](auto type) -> std::unique_ptr<JsonPublisher> {
          using T = typename decltype(type)::type;
          return std::make_unique<TypedPublisher<T>>(transport.writer<T>());
        });
      }
      try {
        publisher->publish(json::parse(message->data));
        ++result.published;
      } catch (const std::exception&) {
        ++result.skipped;
      }
      transport.poll();
    }
    result.complete = reader.complete();
    result.stop_reason = reader.stop_reason();
  } while (options.loop && !stopped());
  return result;
}

int replay_main(int argc, char** argv) {
  std::string file_name, config_name;
  ReplayOptions options;
  CLI::App app(
      "Plays an MCAP recording back: publishes the recorded heed topics on the transport, paced by their log "
      "times divided by the speed (channels that are not heed topics are skipped).",
      "heed replay");
  command_line::format(app);
  app.add_option("FILE", file_name, "the recording (FILE.mcap)")->required()->check(CLI::ExistingFile);
  app.add_option("--speed", options.speed, "playback speed: 2 = twice as fast, 0 = as fast as possible (default: 1)")
      ->type_name("X")
      ->check(command_line::at_least(0));
  app.add_flag("--loop", options.loop, "start again at the end (until Ctrl-C)");
  app.add_option("--topic", options.topics, "only this topic, short or full name (repeatable; default: all)")
      ->type_name("NAME")
      ->allow_extra_args(false);
  app.add_option("--config", config_name, "parameter file (default: config/heed.json)")->type_name("FILE");
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  const std::filesystem::path file = file_name;
  const auto config = config::load_with_sets(config_name);
  if (!config) {
    std::cerr << "heed replay: " << config.message() << "\n";
    return 1;
  }
  try {
    auto transport = transport::make_default_transport("replay", *config);
    struct sigaction sa {};
    sa.sa_handler = on_replay_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    const auto result = replay(file, *transport, options);
    if (!result) {
      std::cerr << "heed replay: " << result.message() << "\n";
      return 1;
    }
    std::cout << "heed replay: published " << result->published << " messages (" << result->skipped
              << " skipped)" << (result->complete ? "" : "; file incomplete: " + result->stop_reason) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "heed replay: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace heed::web

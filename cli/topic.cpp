// heed topic list | echo NAME | hz NAME: how a person and the tests look at a running
// heed system, in the spirit of `ros2 topic`.
//
// Each invocation joins the system's DDS domain as its own participant through
// heed's DDS transport (so with the loopback configuration unless told otherwise)
// and only reads: it writes nothing, so it never disturbs a lock-step run's counts.
//   list: the topic table (name, type, nominal rate, QoS) and the writers / readers
//         discovered on the domain (Cyclone's DCPSPublication / DCPSSubscription);
//   echo: every sample as one line of JSON (message_json.hpp);
//   hz:   the receive rate over a sliding window, once a second.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/message_json.hpp"

namespace {

using namespace heed;
using transport::Topic;
using SteadyClock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
extern "C" void on_stop(int) { g_stop.store(true); }

struct Options {
  std::string command;
  std::string topic_name;
  std::optional<std::string> config_file;
  std::optional<int> domain;
  std::optional<std::string> dds_config;
  bool json = false;
  double settle_s = 1.0;
  std::optional<long> count;
  std::optional<double> timeout_s;
  double window_s = 1.0;
  std::optional<double> duration_s;
};

// list, echo NAME and hz NAME as CLI11 subcommands, each with the common options.
void add_commands(CLI::App& app, Options& o) {
  auto common = [&o](CLI::App* sub) {
    sub->add_option("--config", o.config_file, "parameter file (default: config/heed.json under the data root)")
        ->type_name("FILE");
    sub->add_option("--domain", o.domain, "DDS domain (default: transport.domain_id)")
        ->type_name("N")
        ->check(CLI::Range(0, 232));
    sub->add_option("--dds-config", o.dds_config,
                    "Cyclone XML configuration (default: transport.dds_config, deploy/dds/loopback.xml)")
        ->type_name("FILE");
    command_line::format(*sub);
  };
  const char* name_help = "a topic's short name (JointState) or DDS name (heed/JointState)";
  auto* list = app.add_subcommand("list", "the topic table (name, type, nominal rate, QoS) and the writers and "
                                          "readers discovered on the domain");
  common(list);
  list->add_flag("--json", o.json, "print one JSON object");
  list->add_option("--settle", o.settle_s, "wait this long for discovery, s (default: 1)")
      ->type_name("S")
      ->check(command_line::at_least(0));
  auto* echo = app.add_subcommand("echo", "every sample as one line of JSON");
  common(echo);
  echo->add_option("NAME", o.topic_name, name_help)->required();
  echo->add_option("--count", o.count, "stop after N samples (exit 1 if fewer arrived)")
      ->type_name("N")
      ->check(command_line::at_least(0));
  echo->add_option("--timeout", o.timeout_s, "stop after S s (exit 1 if none, or fewer than --count, arrived)")
      ->type_name("S")
      ->check(command_line::at_least(0));
  auto* hz = app.add_subcommand("hz", "the receive rate over a sliding window, once a second");
  common(hz);
  hz->add_option("NAME", o.topic_name, name_help)->required();
  hz->add_option("--window", o.window_s, "average over the last S s (default: 1, at least 0.01)")
      ->type_name("S")
      ->check(command_line::above(0));
  hz->add_option("--duration", o.duration_s, "stop after S s (default: until Ctrl-C)")
      ->type_name("S")
      ->check(command_line::at_least(0));
}


std::string qos_text(const transport::QosProfile& q) {
  std::string s = q.reliability == transport::Reliability::Reliable ? "reliable" : "best-effort";
  s += q.durability == transport::Durability::TransientLocal ? ", transient-local" : ", volatile";
  s += q.depth > 0 ? ", keep-last " + std::to_string(q.depth) : std::string(", keep-all");
  char buf[64];
  if (q.deadline_s > 0) {
    std::snprintf(buf, sizeof buf, ", deadline %g s", q.deadline_s);
    s += buf;
  }
  if (q.liveliness_lease_s > 0) {
    std::snprintf(buf, sizeof buf, ", lease %g s", q.liveliness_lease_s);
    s += buf;
  }
  return s;
}

std::unique_ptr<transport::DdsTransport> open(const Options& o) {
  const auto cfg = o.config_file ? config::Config::load(*o.config_file) : config::Config::load_default();
  auto options = transport::dds_options_from_config(
      "heed-topic", cfg, o.dds_config ? std::filesystem::path(*o.dds_config) : std::filesystem::path{});
  if (o.domain) options.domain_id = *o.domain;
  return std::make_unique<transport::DdsTransport>(std::move(options));
}

int list(const Options& o) {
  auto t = open(o);
  const auto endpoints =
      t->discovered_endpoints(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(o.settle_s)));
  std::map<std::string, std::pair<int, int>> counts;  // topic -> (writers, readers)
  std::map<std::string, std::pair<std::set<std::string>, std::set<std::string>>> nodes;
  for (const auto& e : endpoints) {
    if (e.local) continue;
    auto& c = counts[e.topic_name];
    (e.writer ? c.first : c.second) += 1;
    if (!e.node.empty()) (e.writer ? nodes[e.topic_name].first : nodes[e.topic_name].second).insert(e.node);
  }
  auto names = [&](const std::string& topic, bool writers) {
    nlohmann::json list = nlohmann::json::array();
    const auto it = nodes.find(topic);
    if (it != nodes.end())
      for (const auto& n : writers ? it->second.first : it->second.second) list.push_back(n);
    return list;
  };
  nlohmann::json out;
  out["domain"] = t->options().domain_id;
  out["dds_config"] = t->applied_config().string();
  out["topics"] = nlohmann::json::array();
  for (const auto& info : transport::all_topics()) {
    const std::string name(info.name);
    const auto it = counts.find(name);
    const int writers = it == counts.end() ? 0 : it->second.first;
    const int readers = it == counts.end() ? 0 : it->second.second;
    out["topics"].push_back({{"name", name.substr(5)},
                             {"dds_name", name},
                             {"type", info.type_name},
                             {"rate_hz", info.nominal_rate_hz},
                             {"qos", qos_text(info.qos)},
                             {"writers", writers},
                             {"readers", readers},
                             {"writer_nodes", names(name, true)},
                             {"reader_nodes", names(name, false)},
                             {"description", info.description}});
    if (it != counts.end()) counts.erase(it);
  }
  // Endpoints on topics that are not heed's (another DDS application on the domain).
  out["other_topics"] = nlohmann::json::array();
  for (const auto& [name, c] : counts)
    out["other_topics"].push_back({{"dds_name", name}, {"writers", c.first}, {"readers", c.second}});
  if (o.json) {
    std::printf("%s\n", out.dump().c_str());
    return 0;
  }
  std::printf("domain %d, %s\n", out["domain"].get<int>(), out["dds_config"].get<std::string>().c_str());
  std::printf("%-16s %-27s %8s  %-3s %-3s  %-50s %s\n", "TOPIC", "TYPE", "RATE", "W", "R", "QOS",
              "NODES (writers -> readers)");
  auto joined = [](const nlohmann::json& list) {
    std::string text;
    for (const auto& n : list) text += (text.empty() ? "" : ",") + n.get<std::string>();
    return text.empty() ? std::string("-") : text;
  };
  for (const auto& row : out["topics"]) {
    const double rate = row["rate_hz"].get<double>();
    char rate_text[32];
    if (rate > 0) std::snprintf(rate_text, sizeof rate_text, "%g Hz", rate);
    else std::snprintf(rate_text, sizeof rate_text, "event");
    std::string who;
    if (row["writers"].get<int>() + row["readers"].get<int>() > 0)
      who = joined(row["writer_nodes"]) + " -> " + joined(row["reader_nodes"]);
    std::printf("%-16s %-27s %8s  %-3d %-3d  %-50s %s\n", row["name"].get<std::string>().c_str(),
                row["type"].get<std::string>().c_str(), rate_text, row["writers"].get<int>(),
                row["readers"].get<int>(), row["qos"].get<std::string>().c_str(), who.c_str());
  }
  for (const auto& row : out["other_topics"])
    std::printf("%-43s %8s  %-3d %-3d  (not a heed topic)\n", row["dds_name"].get<std::string>().c_str(), "",
                row["writers"].get<int>(), row["readers"].get<int>());
  return 0;
}

std::optional<Topic> topic_of(const Options& o) {
  if (o.topic_name.empty()) {
    std::fprintf(stderr, "heed topic %s: needs a topic NAME (heed topic list shows them)\n", o.command.c_str());
    return std::nullopt;
  }
  const auto t = transport::find_topic(o.topic_name);
  if (!t) std::fprintf(stderr, "heed topic %s: no topic named '%s' (heed topic list shows them)\n",
                       o.command.c_str(), o.topic_name.c_str());
  return t;
}

int echo(const Options& o) {
  const auto topic = topic_of(o);
  if (!topic) return 2;
  auto t = open(o);
  long received = 0;
  std::string line;
  auto reader = msg::visit_message_type(*topic, [&](auto type) -> std::shared_ptr<void> {
    using T = typename decltype(type)::type;
    auto r = std::make_shared<transport::Reader<T>>(t->template reader<T>([&](const T& sample) {
      if (o.count && received >= *o.count) return;
      ++received;
      line = nlohmann::json(sample).dump();
      std::fwrite(line.data(), 1, line.size(), stdout);
      std::fputc('\n', stdout);
      std::fflush(stdout);
    }));
    return r;
  });
  const auto end = o.timeout_s ? SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                                          std::chrono::duration<double>(*o.timeout_s))
                               : SteadyClock::time_point::max();
  while (!g_stop && !(o.count && received >= *o.count) && SteadyClock::now() < end)
    t->wait(std::chrono::milliseconds(50));
  if (o.count) return received >= *o.count ? 0 : 1;
  return received > 0 || !o.timeout_s ? 0 : 1;
}

int hz(const Options& o) {
  const auto topic = topic_of(o);
  if (!topic) return 2;
  auto t = open(o);
  std::deque<SteadyClock::time_point> arrivals;
  long total = 0;
  auto reader = msg::visit_message_type(*topic, [&](auto type) -> std::shared_ptr<void> {
    using T = typename decltype(type)::type;
    return std::make_shared<transport::Reader<T>>(t->template reader<T>([&](const T&) {
      arrivals.push_back(SteadyClock::now());
      ++total;
    }));
  });
  const auto window = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(o.window_s));
  const auto start = SteadyClock::now();
  const auto end = o.duration_s ? start + std::chrono::duration_cast<SteadyClock::duration>(
                                              std::chrono::duration<double>(*o.duration_s))
                                : SteadyClock::time_point::max();
  auto next_report = start + std::chrono::seconds(1);
  while (!g_stop && SteadyClock::now() < end) {
    t->wait(std::chrono::milliseconds(20));
    const auto now = SteadyClock::now();
    while (!arrivals.empty() && arrivals.front() < now - window) arrivals.pop_front();
    if (now < next_report) continue;
    next_report += std::chrono::seconds(1);
    if (arrivals.size() < 2) {
      std::printf("no new messages\n");
      std::fflush(stdout);
      continue;
    }
    std::vector<double> gaps;
    for (std::size_t i = 1; i < arrivals.size(); ++i)
      gaps.push_back(std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count());
    double mean = 0;
    for (double g : gaps) mean += g;
    mean /= static_cast<double>(gaps.size());
    double var = 0;
    for (double g : gaps) var += (g - mean) * (g - mean);
    const double sd = std::sqrt(var / static_cast<double>(gaps.size()));
    const auto [mn, mx] = std::minmax_element(gaps.begin(), gaps.end());
    std::printf("average rate: %.3f Hz\n\tmin: %.6fs max: %.6fs std dev: %.6fs window: %zu\n", 1.0 / mean, *mn,
                *mx, sd, arrivals.size());
    std::fflush(stdout);
  }
  return total > 0 ? 0 : 1;
}

}  // namespace

namespace heed::cli {

int topic_main(int argc, char** argv) {
  Options o;
  CLI::App app("Looks at a running heed system over DDS (it only reads: it never disturbs a lock-step run).",
               "heed topic");
  command_line::format_commands(app);
  add_commands(app, o);
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  o.command = app.get_subcommands().front()->get_name();
  o.window_s = std::max(o.window_s, 0.01);
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  try {
    if (o.command == "list") return list(o);
    if (o.command == "echo") return echo(o);
    if (o.command == "hz") return hz(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed topic %s: %s\n", o.command.c_str(), e.what());
    return 1;
  }
  return command_line::usage_error(app, "unknown command '" + o.command + "'");
}

}  // namespace heed::cli

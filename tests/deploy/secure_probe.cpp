// secure_probe: one DDS participant through heed's transport, for the DDS Security
// test (dds_security_test.sh). It writes Event (source = NAME), Heartbeat (node =
// NAME) and ScenarioControl (argument = NAME) every 100 ms and records whose samples
// it receives on each of the three topics. The Event's kind is "payload-of-NAME", so
// a packet capture shows whether the data went over the wire in clear.
//
//   secure_probe NAME --dds-config FILE --domain N [--min-s S] [--max-s S] [--until A,B]
// Runs at least --min-s and at most --max-s seconds (defaults 0 and 30); with
// --until it stops after --min-s once every listed name was heard on all three
// topics. Prints `heard TOPIC: name,name` per topic and exits 0; exits 1 when the
// transport cannot start (e.g. credentials refused), with the reason.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "heed/core/command_line.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/messages.hpp"
#include "heed/core/process_options.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: secure_probe NAME --dds-config FILE --domain N [--min-s S] [--max-s S] [--until A,B]\n");
    return 2;
  }
  const std::string name = argv[1];
  double min_s = 0, max_s = 30;
  std::vector<std::string> until;
  const auto parsed = heed::parse_process_options(
      argc - 1, argv + 1, "secure_probe", "A DDS participant that reports which others it heard.",
      [&](CLI::App& app) {
        app.add_option("--min-s", min_s, "listen at least this long, s")->check(heed::command_line::at_least(0));
        app.add_option("--max-s", max_s, "listen at most this long, s")->check(heed::command_line::at_least(0));
        app.add_option("--until", until, "stop once these participants were heard")
            ->type_name("A,B")
            ->delimiter(',')
            ->allow_extra_args(false);
      });
  if (!parsed.options) return parsed.exit_code;
  const auto& options = parsed.options;
  std::map<std::string, std::set<std::string>> heard{{"Event", {}}, {"Heartbeat", {}}, {"ScenarioControl", {}}};
  try {
    heed::transport::DdsTransport transport(heed::dds_options(*options, name));
    auto events = transport.reader<heed::msg::Event>([&](const heed::msg::Event& e) {
      if (e.source != name) heard["Event"].insert(e.source);
    });
    auto beats = transport.reader<heed::msg::Heartbeat>([&](const heed::msg::Heartbeat& h) {
      if (h.node != name) heard["Heartbeat"].insert(h.node);
    });
    auto controls = transport.reader<heed::msg::ScenarioControl>([&](const heed::msg::ScenarioControl& c) {
      if (c.argument != name) heard["ScenarioControl"].insert(c.argument);
    });
    auto event_writer = transport.writer<heed::msg::Event>();
    auto beat_writer = transport.writer<heed::msg::Heartbeat>();
    auto control_writer = transport.writer<heed::msg::ScenarioControl>();
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    const auto all_heard = [&] {
      if (until.empty()) return false;
      for (const auto& [topic, names] : heard)
        for (const auto& u : until)
          if (!names.count(u)) return false;
      return true;
    };
    std::int64_t n = 0;
    while (elapsed() < max_s && !(elapsed() >= min_s && all_heard())) {
      heed::msg::Event e;
      e.source = name;
      e.kind = "payload-of-" + name;  // the wire capture looks for this text
      e.detail = std::to_string(n);
      event_writer.publish(e);
      heed::msg::Heartbeat h;
      h.node = name;
      h.state = "running";
      beat_writer.publish(h);
      heed::msg::ScenarioControl c;
      c.command_id = ++n;
      c.command = heed::msg::ScenarioCommand::Pause;
      c.argument = name;
      control_writer.publish(c);
      const auto until_next = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
      while (std::chrono::steady_clock::now() < until_next) {
        transport.wait(std::chrono::milliseconds(20));
        transport.poll();
      }
    }
    std::printf("%s: %.1f s, %lld rounds written\n", name.c_str(), elapsed(), static_cast<long long>(n));
  } catch (const std::exception& e) {
    std::printf("%s: transport refused: %s\n", name.c_str(), e.what());
    return 1;
  }
  for (const auto& [topic, names] : heard) {
    std::string list;
    for (const auto& h : names) list += (list.empty() ? "" : ",") + h;
    std::printf("heard %s: %s\n", topic.c_str(), list.c_str());
  }
  return 0;
}

// record_probe: publishes numbered Events over DDS (heed's transport) for the
// recorder test (record_kill_test.sh), so that what the recorder wrote can be
// compared with what was published. Waits until a remote reader of Event (the
// recorder) is matched, so no sample is published before anyone could hear it, then
// writes --count Events (source "record_probe", kind "probe", detail "0", "1", ...) at
// --rate Hz, and prints `published N` (N: how many were written).
//
//   record_probe --domain D [--count N] [--rate HZ] [--match-timeout S]
// Exits 0 after publishing, 1 when no reader matched within --match-timeout
// (default 30 s), 2 on bad arguments.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "heed/core/command_line.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/messages.hpp"
#include "heed/core/process_options.hpp"
#include "heed/core/topics.hpp"

int main(int argc, char** argv) {
  long count = 1000;
  double rate_hz = 200.0;
  double match_timeout_s = 30.0;
  const auto parsed = heed::parse_process_options(
      argc, argv, "record_probe", "Publishes numbered Events for the recorder's tests.", [&](CLI::App& app) {
        app.add_option("--count", count, "how many Events")->check(heed::command_line::at_least(0));
        app.add_option("--rate", rate_hz, "Events per second, Hz")->check(heed::command_line::above(0));
        app.add_option("--match-timeout", match_timeout_s, "wait at most this long for a reader, s");
      });
  if (!parsed.options) return parsed.exit_code;
  const auto& options = parsed.options;
  heed::transport::DdsTransport transport(heed::dds_options(*options, "record_probe"));
  auto writer = transport.writer<heed::msg::Event>();
  const auto start = std::chrono::steady_clock::now();
  while (transport.matched_readers(heed::transport::Topic::Event) < 1) {
    if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(match_timeout_s)) {
      std::printf("published 0 (no reader of Event matched in %.0f s)\n", match_timeout_s);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  long n = 0;
  for (; n < count; ++n) {
    heed::msg::Event e;
    e.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count();
    e.source = "record_probe";
    e.level = heed::msg::EventLevel::Info;
    e.kind = "probe";
    e.detail = std::to_string(n);
    writer.publish(e);
    if (n % 100 == 99) {
      std::printf("published %ld\n", n + 1);
      std::fflush(stdout);
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  // Reliable delivery of the last samples before the participant goes away.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::printf("published %ld\n", n);
  return 0;
}

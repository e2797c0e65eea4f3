// Fuzz target: the MCAP reader as replay uses it (web::replay onto an in-process
// bus, as fast as possible). Any file must play up to where it stops making sense
// and report why; never a crash, a hang or an unbounded allocation.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_target.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/mcap/mcap.hpp"
#include "heed/web/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The reader takes a path: one scratch file per fuzzing process.
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("heed-fuzz-mcap-" + std::to_string(getpid()) + ".mcap");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  // The plain reader, every message.
  {
    heed::mcap::Reader reader;
    if (reader.open(file).ok()) {
      while (reader.next()) {
      }
      (void)reader.stop_reason();
    }
  }
  // And replay, which decodes each message's JSON into its heed type and publishes it.
  auto bus = heed::transport::make_bus();
  heed::transport::InprocTransport transport(bus, "fuzz");
  heed::web::ReplayOptions options;
  options.speed = 0;
  (void)heed::web::replay(file, transport, options);
  return 0;
}

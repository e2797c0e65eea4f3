// heed-perception: the sensor models, the tracks and the spatial facts
// (PerceptionNode) in their own process over DDS.
//
// At start it loads the costmap grids (building them if missing or stale, and saying
// so; `--refuse-stale` makes a missing, stale or corrupt grid a start-up error instead).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/perception_node.hpp"

int main(int argc, char** argv) {
  bool refuse = false;
  auto parsed = heed::parse_process_options(
      argc, argv, "heed-perception",
      "Perception: the sensor models, the tracks and the spatial facts, over DDS. Loads the costmap grids at "
      "start (building them if missing or stale).",
      [&](CLI::App& app) {
        app.add_flag("--refuse-stale", refuse,
                     "exit with code 1 if a costmap grid is missing, stale or corrupt (default: rebuild it; `heed costmaps "
                     "build` does it ahead)");
      });
  if (!parsed.options) return parsed.exit_code;
  const auto& options = parsed.options;
  try {
    heed::perception::LoadOptions load;
    load.policy = refuse ? heed::perception::LoadPolicy::Refuse : heed::perception::LoadPolicy::Rebuild;
    auto loaded = heed::perception::Costmaps::load(options->config, load);
    std::fprintf(loaded.costmaps ? stdout : stderr, "heed-perception: %s", loaded.message.c_str());
    if (!loaded.costmaps) return 1;
    auto node_options = heed::perception::PerceptionNodeOptions::from_config(options->config);
    if (options->seed) node_options.seed = static_cast<std::uint64_t>(*options->seed);
    std::printf("heed-perception: sensor seed %llu\n", static_cast<unsigned long long>(node_options.seed));
    std::fflush(stdout);

    heed::transport::DdsTransport transport(heed::dds_options(*options, "perception"));
    heed::perception::PerceptionNode node(transport, node_options, std::move(loaded.costmaps));
    heed::NodeRunner runner(transport, node, heed::node_runner_options(options->config, options->lockstep));
    return runner.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed-perception: %s\n", e.what());
    return 1;
  }
}

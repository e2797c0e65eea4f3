// heed-controller: the attention tick, the task phases and the 1 ms trajectory
// execution (ControllerNode) in its own process over DDS.
#include <cstdio>
#include <exception>

#include "heed/controller/controller_node.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"
#include "heed/perception/costmaps.hpp"

int main(int argc, char** argv) {
  auto parsed = heed::parse_process_options(
      argc, argv, "heed-controller",
      "The controller: the attention tick, the executive's task phases and the 1 ms trajectory execution, over "
      "DDS.");
  if (!parsed.options) return parsed.exit_code;
  const auto& options = parsed.options;
  try {
    heed::transport::DdsTransport transport(heed::dds_options(*options, "controller"));
    // GIVE's handover pose from the human reach grids, as heed-planner loads them.
    std::shared_ptr<const heed::perception::Costmaps> costmaps;
    auto loaded = heed::perception::Costmaps::load(options->config, {});
    if (loaded.costmaps) costmaps = std::move(loaded.costmaps);
    else std::fprintf(stderr, "heed-controller: costmaps: %s (handover poses without the reach grids)\n", loaded.message.c_str());
    heed::controller::ControllerNode node(transport, options->config, costmaps);
    heed::NodeRunner runner(transport, node, heed::node_runner_options(options->config, options->lockstep));
    return runner.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed-controller: %s\n", e.what());
    return 1;
  }
}

// heed-controller: the attention tick, the task phases and the 1 ms trajectory
// execution (ControllerNode) in its own process over DDS.
#include <cstdio>
#include <exception>

#include "heed/controller/controller_node.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"

int main(int argc, char** argv) {
  auto parsed = heed::parse_process_options(
      argc, argv, "heed-controller",
      "The controller: the attention tick, the executive's task phases and the 1 ms trajectory execution, over "
      "DDS.");
  if (!parsed.options) return parsed.exit_code;
  const auto& options = parsed.options;
  try {
    heed::transport::DdsTransport transport(heed::dds_options(*options, "controller"));
    heed::controller::ControllerNode node(transport, options->config);
    heed::NodeRunner runner(transport, node, heed::node_runner_options(options->config, options->lockstep));
    return runner.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed-controller: %s\n", e.what());
    return 1;
  }
}

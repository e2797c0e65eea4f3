// heed-controller: the attention tick, the task phases and the 1 ms trajectory
// execution (ControllerNode) in its own process over DDS.
#include <cstdio>
#include <exception>

#include "heed/controller/controller_node.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"

int main(int argc, char** argv) {
  std::string error;
  auto options = heed::parse_process_options(argc, argv, "heed-controller", error);
  if (!options) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  if (options->help) {
    std::printf("usage: heed-controller [options]\n%s", heed::process_options_help());
    return 0;
  }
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

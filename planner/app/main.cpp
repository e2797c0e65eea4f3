// heed-planner: the planner process (PlannerNode over DDS). `heed-planner trajectory
// ...` runs the soft-motion generator on its own, as `heed trajectory`.
#include <cstdio>
#include <cstring>
#include <exception>

#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/planner/commands.hpp"
#include "heed/planner/planner_node.hpp"

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "trajectory") == 0)
    return heed::planner::trajectory_main(argc - 1, argv + 1);
  auto parsed = heed::parse_process_options(
      argc, argv, "heed-planner",
      "The planner: grasps, T-RRT paths, smoothing and soft-motion trajectories, over DDS. `heed-planner "
      "trajectory --help`: the soft-motion generator on its own.");
  if (!parsed.options) return parsed.exit_code;
  const auto& options = parsed.options;
  try {
    const auto model = heed::model::RobotModel::load_default();
    auto plan_options = heed::planner::PlanServiceOptions::from_config(options->config);
    if (options->seed) plan_options.path.seed = static_cast<unsigned>(*options->seed);
    // Eq. 19 with the human reach grids: the costmaps as `heed run` loads them (built
    // and cached when missing or stale).
    heed::planner::PlannerNodeOptions node_options;
    auto costmaps = heed::perception::Costmaps::load(options->config, {});
    if (costmaps.costmaps) node_options.costmaps = std::move(costmaps.costmaps);
    else std::fprintf(stderr, "heed-planner: costmaps: %s (planning without the reach cost)\n", costmaps.message.c_str());
    // Outside lock-step a newer request cancels the running plan on the worker thread;
    // in lock-step, planning stays inside the step so runs are reproducible.
    node_options.worker_thread = !options->lockstep;
    heed::transport::DdsTransport transport(heed::dds_options(*options, "planner"));
    heed::planner::PlannerNode node(transport, model, plan_options, node_options);
    heed::NodeRunner runner(transport, node, heed::node_runner_options(options->config, options->lockstep));
    return runner.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed-planner: %s\n", e.what());
    return 1;
  }
}

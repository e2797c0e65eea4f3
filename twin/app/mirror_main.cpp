// heed-mirror: the twin's mirror role (twin/include/heed/twin/mirror.hpp) in its own
// process over DDS. It follows a robot's JointState, the JointCommands and
// GripperCommands sent to it and the tracked humans (HumanSkeleton; --truth:
// WorldTruth), keeps the unperturbed model of the arm in its own Bullet world, and
// publishes TwinDivergence once per twin.mirror.horizon_s. A side-by-side run is a
// heed-twin started with --set twin.perturbation.level=L (it plays the robot) and
// this process beside it; in lock step name it "mirror" in heed-twin's --nodes.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/mirror.hpp"

int main(int argc, char** argv) {
  bool truth = false;
  auto parsed = heed::parse_process_options(
      argc, argv, "heed-mirror",
      "The mirror twin: follows a robot's JointState and commands with the unperturbed model of the arm and "
      "publishes TwinDivergence once per twin.mirror.horizon_s, over DDS.",
      [&](CLI::App& app) {
        app.add_flag("--truth", truth, "the humans from WorldTruth (simulation) instead of HumanSkeleton");
      });
  if (!parsed.options) return parsed.exit_code;
  const auto& options = parsed.options;
  try {
    const auto robot = heed::model::RobotModel::load_default();
    auto mirror_options = heed::twin::MirrorOptions::from_config(options->config);
    mirror_options.humans_from_truth = truth;
    mirror_options.keep_history = false;
    heed::transport::DdsTransport transport(heed::dds_options(*options, "mirror"));
    heed::twin::MirrorNode node(transport, robot, mirror_options);
    heed::NodeRunner runner(transport, node, heed::node_runner_options(options->config, options->lockstep));
    return runner.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed-mirror: %s\n", e.what());
    return 1;
  }
}

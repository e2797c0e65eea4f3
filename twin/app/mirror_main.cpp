// heed-mirror: the twin's mirror role (twin/include/heed/twin/mirror.hpp) in its own
// process over DDS. It follows a robot's JointState, the JointCommands and
// GripperCommands sent to it and the tracked humans (HumanSkeleton; --truth:
// WorldTruth), keeps the unperturbed model of the arm in its own Bullet world, and
// publishes TwinDivergence once per twin.mirror.horizon_s. A side-by-side run is a
// heed-twin started with --set twin.perturbation.level=L (it plays the robot) and
// this process beside it; in lock step name it "mirror" in heed-twin's --nodes.
#include <cstdio>
#include <exception>

#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/process_options.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/mirror.hpp"

int main(int argc, char** argv) {
  bool truth = false;
  std::string error;
  auto options = heed::parse_process_options(
      argc, argv, "heed-mirror", error,
      [&](const std::string& arg, const std::function<std::optional<std::string>()>&, std::string&) {
        if (arg != "--truth") return false;
        truth = true;
        return true;
      });
  if (!options) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  if (options->help) {
    std::printf("usage: heed-mirror [options]\n%s"
                "  --truth           the humans from WorldTruth (simulation) instead of HumanSkeleton\n",
                heed::process_options_help());
    return 0;
  }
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

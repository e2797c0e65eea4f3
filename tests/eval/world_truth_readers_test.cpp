// Only the simulation reads WorldTruth: every node of a cell is built on its own
// in-process transport and asked, through the transport, which topics it subscribes
// to. The twin (and its mirror), the simulated sensors (run by the perception node in
// the place of drivers), the web process and the evaluation (the run observer, the
// trial recorder) may; the planner and the controller, which a real cell runs next to
// a robot with no ground truth, must not, and read only perception's topics and the
// robot's own state.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heed/controller/attention_node.hpp"
#include "heed/controller/controller_node.hpp"
#include "heed/core/config.hpp"
#include "heed/core/inproc_system.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/eval/mcap_trial_recorder.hpp"
#include "heed/eval/run_observer.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/perception_node.hpp"
#include "heed/planner/planner_node.hpp"
#include "heed/twin/mirror.hpp"
#include "heed/twin/scenario.hpp"
#include "heed/twin/twin_node.hpp"
#include "heed/web/server.hpp"
#include "heed/web/web_node.hpp"

namespace heed {
namespace {

using transport::Topic;

std::set<Topic> readers_of(const transport::Transport& t) {
  std::set<Topic> topics;
  for (const auto& info : transport::all_topics())
    if (t.has_reader(info.id)) topics.insert(info.id);
  return topics;
}

std::string names(const std::set<Topic>& topics) {
  std::string s;
  for (Topic t : topics) s += std::string(s.empty() ? "" : ", ") + std::string(transport::topic_info(t).name.substr(5));
  return s;
}

TEST(WorldTruthReaders, OnlyTheSimulationReadsTheGroundTruth) {
  auto config = config::Config::load_default();
  ASSERT_TRUE(config.set("costmap.grid.resolution_m=0.2").ok());
  ASSERT_TRUE(config.set("costmap.grid.cache_dir=" +
                          (std::filesystem::temp_directory_path() / "heed_world_truth_readers").string()).ok());
  perception::LoadOptions load;
  load.write_files = false;
  auto loaded = perception::Costmaps::load(config, load);
  ASSERT_TRUE(loaded.costmaps) << loaded.message;
  std::shared_ptr<const perception::Costmaps> costmaps(std::move(loaded.costmaps));
  auto scenario = twin::load_scenario("pick-and-place");
  ASSERT_TRUE(scenario.ok()) << scenario.message();
  const auto robot = model::RobotModel::load_default();

  InprocSystem system;
  twin::TwinNodeOptions twin_options;
  twin_options.mode = msg::ClockMode::LockStep;
  twin::TwinNode twin(system.make_transport("twin"), config, *scenario, twin_options);
  twin::MirrorNode mirror(system.make_transport("mirror"), robot, twin::MirrorOptions{});
  perception::PerceptionNode perception(system.make_transport("perception"),
                                        perception::PerceptionNodeOptions::from_config(config), costmaps);
  planner::PlannerNode planner(system.make_transport("planner"), robot, planner::PlanServiceOptions::from_config(config),
                               planner::PlannerNodeOptions{.worker_thread = false, .costmaps = costmaps});
  controller::ControllerNode controller(system.make_transport("controller"), config);
  controller::AttentionNode attention(system.make_transport("attention"), config);  // the attention layer alone
  eval::RunObserver observer(system.make_transport("observer"), "pick-and-place", 1, eval::Expectations{}, 10.0);
  observer.enable_safety(config);  // as every run does: contacts judged on the truth
  eval::McapTrialRecorder recorder(system.make_transport("recorder"));
  web::ServerOptions server_options;
  server_options.http_port = 0;
  server_options.foxglove_port = -1;
  web::WebServer server(server_options);  // not started: the node only needs it
  web::WebNode web(system.make_transport("web"), server, {"tok", {}, 60.0, "."}, config);

  const std::vector<std::string> nodes = {"twin",      "mirror",   "perception", "planner", "controller",
                                          "attention", "observer", "recorder",   "web"};
  const std::set<std::string> may_read_truth = {"twin", "mirror", "perception", "observer", "recorder", "web"};
  std::set<std::string> truth_readers;
  for (const auto& node : nodes) {
    const auto topics = readers_of(system.transport(node));
    std::printf("%-10s reads %s\n", node.c_str(), names(topics).c_str());
    if (topics.contains(Topic::WorldTruth)) truth_readers.insert(node);
  }
  // No other node reads it ...
  for (const auto& node : truth_readers) EXPECT_TRUE(may_read_truth.contains(node)) << node << " reads WorldTruth";
  EXPECT_FALSE(truth_readers.contains("planner"));
  EXPECT_FALSE(truth_readers.contains("controller"));
  EXPECT_FALSE(truth_readers.contains("attention"));
  // ... and those that judge or show the simulation, or simulate the sensors, do.
  EXPECT_TRUE(truth_readers.contains("perception"));  // the simulated sensors' input
  EXPECT_TRUE(truth_readers.contains("observer"));
  EXPECT_TRUE(truth_readers.contains("web"));

  // The planner: requests and perception's facts, nothing else.
  EXPECT_EQ(readers_of(system.transport("planner")), (std::set<Topic>{Topic::SpatialFacts, Topic::PlanRequest}));
  // The controller: perception's topics, the robot's own state, the planner's answers
  // and the cell's control and liveliness; the scanner among them.
  const std::set<Topic> controller_may = {Topic::SpatialFacts,  Topic::HumanSkeleton, Topic::ObjectPose,
                                          Topic::SafetyScan,    Topic::JointState,    Topic::PlanResult,
                                          Topic::ScenarioControl, Topic::Heartbeat,   Topic::Clock};
  const auto controller_reads = readers_of(system.transport("controller"));
  for (Topic t : controller_reads)
    EXPECT_TRUE(controller_may.contains(t)) << "the controller reads " << transport::topic_info(t).name;
  EXPECT_TRUE(controller_reads.contains(Topic::SafetyScan));
  EXPECT_TRUE(controller_reads.contains(Topic::SpatialFacts));
}

}  // namespace
}  // namespace heed

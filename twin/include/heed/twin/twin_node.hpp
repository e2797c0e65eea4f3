// TwinNode: the twin process's logic, the clock owner of a simulated cell.
//
// It plays a Scenario in a Simulation (simulation.hpp) over any heed transport and
// implements heed::ClockSource (node.hpp): each advance() applies the commands
// delivered so far, steps the physics once and publishes
//   Clock           every call (step = number of Clocks, stamp_ns = simulated time);
//   JointState      every call (1 kHz at the 1 ms step);
//   WorldTruth      at world_truth_rate_hz (100 Hz);
//   ScenarioStatus  on every change, every answered command, and once a second;
//   Event           grasp, release, handover, scenario state changes.
// It reads JointCommand and GripperCommand (the arm follows the controller; with
// none it plays the scenario's script; when commands stop it holds), and
// ScenarioControl: start, pause, resume, reset, load NAME|FILE, set speed FACTOR,
// set parameter key=value, stop. A command that cannot be carried out is answered in
// ScenarioStatus.last_command_result with the reason; none is ever fatal.
//
// The caller polls the transport before advance() (InprocSystem and heed-twin's loop
// do). While paused, advance() publishes Clock{paused = true} without stepping.
//
// Roles: `Sim` (it is the world). With twin.perturbation.level > 0 its plant differs
// from the model (masses, friction, command latency, sensor noise: mirror.hpp), so
// that it can play "the real robot" of a side-by-side run. `Mirror` (follow a robot's
// JointState and tracked humans, publish TwinDivergence) is MirrorNode (mirror.hpp),
// a lock-step node rather than a clock owner: TwinNode refuses that role.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "heed/core/config.hpp"
#include "heed/core/messages.hpp"
#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::model {
class RobotModel;
}

namespace heed::twin {

class Simulation;
class PlantPerturbation;
enum class ArmSource : std::uint8_t;

enum class TwinRole : std::uint8_t {
  Sim,     // the twin is the world: simulated arm plant, scripted humans, objects
  Mirror,  // the twin follows a robot: MirrorNode (mirror.hpp), not TwinNode
};
std::string_view to_string(TwinRole role);

struct TwinNodeOptions {
  TwinRole role = TwinRole::Sim;
  msg::ClockMode mode = msg::ClockMode::RealTime;
  bool autostart = true;                 // run at once, else wait for a Start command
  std::optional<std::int64_t> seed;      // overrides the scenario's seed
  double world_truth_rate_hz = 100.0;
  std::filesystem::path scenarios_dir;   // for Load by name; default data_root()/scenarios
};

class TwinNode final : public ClockSource {
 public:
  // Throws std::invalid_argument for a scenario the robot cannot play or a Mirror role.
  TwinNode(transport::Transport& transport, config::Config config, Scenario scenario,
           TwinNodeOptions options = {});
  ~TwinNode() override;
  TwinNode(const TwinNode&) = delete;
  TwinNode& operator=(const TwinNode&) = delete;

  std::string_view name() const override { return "twin"; }
  msg::Clock advance(const std::vector<std::int64_t>& topic_totals) override;
  bool finished() const override;

  // "loaded", "running", "paused", "done".
  const std::string& state() const { return state_; }
  double real_time_factor() const { return real_time_factor_; }
  std::int64_t seed() const { return seed_; }
  const Simulation& simulation() const { return *simulation_; }
  Simulation& simulation() { return *simulation_; }

 private:
  void rebuild(Scenario scenario);
  void handle(const msg::ScenarioControl& control);
  void set_state(std::string state);
  void publish_status();
  void report_command_timeout();

  transport::Transport& transport_;
  config::Config config_;
  TwinNodeOptions options_;
  std::unique_ptr<model::RobotModel> robot_;
  std::unique_ptr<Simulation> simulation_;
  std::string state_ = "loaded";
  double real_time_factor_ = 1.0;
  std::int64_t seed_ = 0;
  std::int64_t clock_step_ = 0;
  std::int64_t session_counter_ = 0;
  std::string session_id_;
  std::int64_t last_command_id_ = 0;
  std::string last_command_result_;
  bool status_dirty_ = true;
  std::int64_t last_status_ns_ = -1;
  int world_truth_every_ = 10;
  std::vector<msg::ScenarioControl> pending_controls_;
  // Fail-safe: the simulation holds the arm when JointCommands stop; the
  // node says so (Event "failsafe") and when they return ("failsafe_cleared").
  std::uint8_t last_arm_source_ = 0xff;  // ArmSource, 0xff before the first step
  bool held_by_timeout_ = false;
  bool last_command_stop_ = false;  // the last JointCommand was a clean Stop
  bool command_writer_lost_ = false;  // every JointCommand writer lost its liveliness
  // twin.perturbation.level > 0: command latency and sensor noise (mirror.hpp).
  std::unique_ptr<PlantPerturbation> plant_;

  transport::Writer<msg::Clock> clock_writer_;
  transport::Writer<msg::JointState> joint_state_writer_;
  transport::Writer<msg::WorldTruth> world_truth_writer_;
  transport::Writer<msg::ScenarioStatus> status_writer_;
  transport::Writer<msg::Event> event_writer_;
  transport::Reader<msg::JointCommand> joint_command_reader_;
  transport::Reader<msg::GripperCommand> gripper_command_reader_;
  transport::Reader<msg::ScenarioControl> control_reader_;
  msg::JointState joint_state_;
  msg::WorldTruth world_truth_;
};

}  // namespace heed::twin

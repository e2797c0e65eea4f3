// TwinNode (see twin_node.hpp).
#include "heed/twin/twin_node.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "heed/core/robot_model.hpp"
#include "heed/twin/mirror.hpp"
#include "heed/twin/simulation.hpp"

namespace heed::twin {

std::string_view to_string(TwinRole role) { return role == TwinRole::Sim ? "sim" : "mirror"; }

TwinNode::TwinNode(transport::Transport& transport, config::Config config, Scenario scenario, TwinNodeOptions options)
    : transport_(transport), config_(std::move(config)), options_(std::move(options)) {
  if (options_.role == TwinRole::Mirror)
    throw std::invalid_argument("twin: role mirror is MirrorNode (mirror.hpp), not a clock owner");
  robot_ = std::make_unique<model::RobotModel>(model::RobotModel::load_default());
  real_time_factor_ = config_.number("clock.real_time_factor");
  const double step = config_.number("clock.physics_step_s");
  world_truth_every_ = std::max(1, static_cast<int>(std::lround(1.0 / (options_.world_truth_rate_hz * step))));
  rebuild(std::move(scenario));
  if (options_.autostart) state_ = "running";

  clock_writer_ = transport_.writer<msg::Clock>();
  joint_state_writer_ = transport_.writer<msg::JointState>();
  world_truth_writer_ = transport_.writer<msg::WorldTruth>();
  status_writer_ = transport_.writer<msg::ScenarioStatus>();
  event_writer_ = transport_.writer<msg::Event>();
  joint_command_reader_ = transport_.reader<msg::JointCommand>([this](const msg::JointCommand& c) {
    if (state_ == "running" || state_ == "paused") {
      if (plant_) plant_->joint_command(c, simulation_->stamp_ns());
      else simulation_->command_arm(c);
    }
    last_command_stop_ = c.mode == msg::JointCommandMode::Stop;
    command_writer_lost_ = false;
  }, [this](const transport::ReaderStatus& s) {
    // A dead controller is noticed within its writer's liveliness lease, sooner than
    // the command timeout.
    if (s.kind != transport::StatusKind::LivelinessLost || s.alive_writers > 0) return;
    command_writer_lost_ = true;
    simulation_->controller_lost();
  });
  gripper_command_reader_ = transport_.reader<msg::GripperCommand>([this](const msg::GripperCommand& c) {
    if (state_ == "running" || state_ == "paused") {
      if (plant_) plant_->gripper_command(c.action, simulation_->stamp_ns());
      else simulation_->command_gripper(c.action);
    }
  });
  control_reader_ = transport_.reader<msg::ScenarioControl>(
      [this](const msg::ScenarioControl& c) { pending_controls_.push_back(c); });
  pending_controls_.reserve(8);
}

TwinNode::~TwinNode() = default;

void TwinNode::rebuild(Scenario scenario) {
  if (options_.seed) scenario.seed = *options_.seed;
  seed_ = scenario.seed;
  auto sim_options = SimulationOptions::from_config(config_);
  const auto perturbation = Perturbation::from_config(config_);
  perturbation.apply(sim_options.physics);
  auto fresh = std::make_unique<Simulation>(*robot_, std::move(scenario), sim_options);
  simulation_ = std::move(fresh);
  plant_.reset();
  if (perturbation.active())
    plant_ = std::make_unique<PlantPerturbation>(perturbation, sim_options.physics.step_s,
                                                 static_cast<std::uint64_t>(seed_) ^ 0x6d6972726f72ULL);
  ++session_counter_;
  last_arm_source_ = 0xff;
  held_by_timeout_ = false;
  session_id_ = simulation_->scenario().name + "-" + std::to_string(seed_) + "-" + std::to_string(session_counter_);
  status_dirty_ = true;
}

void TwinNode::set_state(std::string state) {
  if (state == state_) return;
  state_ = std::move(state);
  status_dirty_ = true;
  msg::Event e;
  e.stamp_ns = simulation_->stamp_ns();
  e.source = "twin";
  e.kind = "scenario";
  e.detail = simulation_->scenario().name + " " + state_;
  event_writer_.publish(e);
}

void TwinNode::handle(const msg::ScenarioControl& control) {
  std::string result;
  using C = msg::ScenarioCommand;
  switch (control.command) {
    case C::Start:
      if (state_ == "loaded" || state_ == "paused") set_state("running");
      else if (state_ == "done") result = "start: the scenario has finished; reset or load first";
      else result = "start: already running";
      break;
    case C::Pause:
      if (state_ == "running") set_state("paused");
      else result = "pause: not running (state " + state_ + ")";
      break;
    case C::Resume:
      if (state_ == "paused") set_state("running");
      else result = "resume: not paused (state " + state_ + ")";
      break;
    case C::Reset:
      try {
        rebuild(simulation_->scenario());
        set_state("loaded");
      } catch (const std::exception& e) {
        result = std::string("reset: ") + e.what();
      }
      break;
    case C::Load: {
      if (control.argument.empty()) {
        result = "load: needs a scenario name or file as argument";
        break;
      }
      auto loaded = load_scenario(control.argument, options_.scenarios_dir);
      if (!loaded.ok()) {
        result = "load: " + loaded.message();
        break;
      }
      try {
        rebuild(std::move(*loaded));
        state_.clear();
        set_state("loaded");
      } catch (const std::exception& e) {
        result = std::string("load: ") + e.what();
      }
      break;
    }
    case C::SetSpeed: {
      double factor = 0;
      const auto& a = control.argument;
      const auto [end, ec] = std::from_chars(a.data(), a.data() + a.size(), factor);
      if (ec != std::errc() || end != a.data() + a.size() || !(factor >= 0.01 && factor <= 100)) {
        result = "set speed: \"" + a + "\" is not a factor in [0.01, 100]";
      } else {
        real_time_factor_ = factor;
        status_dirty_ = true;
      }
      break;
    }
    case C::SetParameter:
      if (auto s = config_.set(control.argument); !s) {
        result = "set parameter: " + s.message();
      } else if (control.argument.rfind("clock.real_time_factor=", 0) == 0) {
        real_time_factor_ = config_.number("clock.real_time_factor");  // at once, as SetSpeed
      }
      break;  // twin.* values take effect at the next reset or load; the controller applies its own
    case C::Stop:
      set_state("done");
      break;
    case C::InjectEvent:
      // Acts on the named human now (Simulation::inject_event); the reply names what
      // was wrong when it is refused.
      result = simulation_->inject_event(control.argument);
      break;
    default:
      result = "unknown command " + std::to_string(static_cast<int>(control.command));
      break;
  }
  last_command_id_ = control.command_id;
  last_command_result_ = result;
  status_dirty_ = true;
}

void TwinNode::publish_status() {
  msg::ScenarioStatus status;
  status.stamp_ns = simulation_->stamp_ns();
  status.scenario = simulation_->scenario().name;
  status.state = state_;
  status.last_command_id = last_command_id_;
  status.last_command_result = last_command_result_;
  status.session_id = session_id_;
  status_writer_.publish(status);
  status_dirty_ = false;
  last_status_ns_ = status.stamp_ns;
}

msg::Clock TwinNode::advance(const std::vector<std::int64_t>& topic_totals) {
  // The totals the caller computed include what this transport had written before
  // the call; what this step writes (JointState k, ...) is added below, so a node that
  // reacts to Clock k waits for the twin's state of step k.
  std::array<std::int64_t, transport::kTopicCount> published_before{};
  for (int i = 0; i < transport::kTopicCount; ++i)
    published_before[static_cast<std::size_t>(i)] = transport_.published_count(static_cast<transport::Topic>(i));
  for (const auto& control : pending_controls_) handle(control);
  pending_controls_.clear();

  const bool running = state_ == "running";
  if (running) {
    switch (options_.role) {
      case TwinRole::Sim:
        if (plant_) plant_->release(simulation_->stamp_ns(), *simulation_);
        simulation_->step();
        break;
      case TwinRole::Mirror: break;  // refused at construction
    }
    report_command_timeout();
    for (const auto& e : simulation_->events()) {
      msg::Event event;
      event.stamp_ns = e.stamp_ns;
      event.source = "twin";
      event.kind = e.kind;
      event.detail = e.detail;
      event_writer_.publish(event);
    }
    simulation_->clear_events();
    if (simulation_->time_limit_reached()) set_state("done");
  }

  simulation_->fill_joint_state(joint_state_);
  if (plant_) plant_->corrupt(joint_state_);
  joint_state_writer_.publish(joint_state_);
  if (clock_step_ % world_truth_every_ == 0) {
    simulation_->fill_world_truth(world_truth_);
    world_truth_writer_.publish(world_truth_);
    simulation_->clear_contact_log();
  }
  const std::int64_t now = simulation_->stamp_ns();
  if (status_dirty_ || last_status_ns_ < 0 || now - last_status_ns_ >= 1'000'000'000) publish_status();

  msg::Clock clock;
  clock.stamp_ns = now;
  clock.step = clock_step_++;
  clock.mode = options_.mode;
  clock.real_time_factor = real_time_factor_;
  clock.paused = !running;
  clock.topic_totals = topic_totals;
  for (std::size_t i = 0; i < clock.topic_totals.size() && i < published_before.size(); ++i)
    clock.topic_totals[i] += transport_.published_count(static_cast<transport::Topic>(i)) - published_before[i];
  clock_writer_.publish(clock);
  return clock;
}

bool TwinNode::finished() const { return state_ == "done"; }

void TwinNode::report_command_timeout() {
  const auto source = static_cast<std::uint8_t>(simulation_->arm_source());
  if (source == last_arm_source_) return;
  const bool was_controller = last_arm_source_ == static_cast<std::uint8_t>(ArmSource::Controller);
  last_arm_source_ = source;
  msg::Event e;
  e.stamp_ns = simulation_->stamp_ns();
  e.source = "twin";
  if (was_controller && source == static_cast<std::uint8_t>(ArmSource::Hold) && !last_command_stop_) {
    held_by_timeout_ = true;
    e.level = msg::EventLevel::Warning;
    e.kind = "failsafe";
    char detail[128];
    if (command_writer_lost_)
      std::snprintf(detail, sizeof detail, "the controller's JointCommand writer lost liveliness: holding the arm where it is");
    else
      std::snprintf(detail, sizeof detail, "no JointCommand for %.3f s: holding the arm where it is",
                    simulation_->options().command_timeout_s);
    e.detail = detail;
  } else if (held_by_timeout_ && source == static_cast<std::uint8_t>(ArmSource::Controller)) {
    held_by_timeout_ = false;
    e.kind = "failsafe_cleared";
    e.detail = "JointCommands are back: following the controller";
  } else {
    return;
  }
  event_writer_.publish(e);
}

}  // namespace heed::twin

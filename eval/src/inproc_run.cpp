// heed run --inproc: every node of the cell in this process over the in-process
// transport, stepped in lock-step (InprocSystem): the fast, deterministic path for
// tests, evaluations and debugging. With --realtime it paces the steps to the wall
// clock; with --lockstep it runs as fast as the machine allows.
#include "heed/eval/inproc_run.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include "heed/core/inproc_system.hpp"
#include "heed/eval/mcap_trial_recorder.hpp"
#include "heed/eval/run_observer.hpp"

#include "heed/twin/scenario.hpp"
#include "heed/twin/twin_node.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/perception_node.hpp"
#include "heed/controller/controller_node.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/planner/planner_node.hpp"

namespace heed::eval {

namespace {
std::atomic<int> g_inproc_signal{0};
void on_inproc_signal(int sig) { g_inproc_signal = sig; }
}  // namespace

Expectations expectations_of(const twin::Scenario& scenario) {
  Expectations e;
  if (!scenario.expect) return e;
  e.tasks = scenario.expect->tasks;
  e.any_order = scenario.expect->any_order;
  e.success = scenario.expect->success;
  const auto& s = scenario.expect->safety;
  if (auto it = s.find("min_separation_m"); it != s.end()) e.min_separation_m = it->second;
  if (auto it = s.find("max_contacts"); it != s.end()) e.max_contacts = it->second;
  if (auto it = s.find("max_task_switches"); it != s.end()) e.max_task_switches = it->second;
  if (auto it = s.find("max_ee_speed_near_human_mps"); it != s.end()) e.max_ee_speed_near_human_mps = it->second;
  if (auto it = s.find("max_protective_stops"); it != s.end()) e.max_protective_stops = it->second;
  return e;
}

int run_inproc(const InprocRunOptions& o) {
  const auto loaded = twin::load_scenario(o.scenario);
  if (!loaded.ok()) {
    std::fprintf(stderr, "heed run: %s\n", loaded.message().c_str());
    return 2;
  }
  const twin::Scenario& scenario = *loaded;
  const long seed = o.seed.value_or(scenario.seed);
  config::Config config = o.config;
  if (auto s = config.set("sensors.seed=" + std::to_string(seed)); !s) {
    std::fprintf(stderr, "heed run: %s\n", s.message().c_str());
    return 2;
  }
  InprocSystem system;
  // The recording first, so that a file that cannot be made stops the run before it starts.
  std::unique_ptr<McapTrialRecorder> recorder;
  if (!o.record.empty()) {
    McapTrialOptions record_options;
    record_options.max_rate_hz = o.record_rate_hz;
    recorder = std::make_unique<McapTrialRecorder>(system.make_transport("recorder"), record_options);
    if (auto s = recorder->open(o.record); !s) {
      std::fprintf(stderr, "heed run: --record %s: %s\n", o.record.c_str(), s.message().c_str());
      return 2;
    }
  }
  auto costmaps = perception::Costmaps::load(config, {});
  if (!costmaps.costmaps) {
    std::fprintf(stderr, "heed run: costmaps: %s\n", costmaps.message.c_str());
    return 1;
  }
  std::shared_ptr<const perception::Costmaps> shared_costmaps(std::move(costmaps.costmaps));

  twin::TwinNodeOptions twin_options;
  twin_options.mode = msg::ClockMode::LockStep;
  twin_options.seed = seed;
  twin::TwinNode twin(system.make_transport("twin"), config, scenario, twin_options);
  auto perception_options = perception::PerceptionNodeOptions::from_config(config);
  perception_options.seed = static_cast<std::uint64_t>(seed);
  perception::PerceptionNode perception(system.make_transport("perception"), perception_options, shared_costmaps);
  const auto robot = model::RobotModel::load_default();
  // The same costmaps as perception, so that the planner's Eq. 19 has its reach term
  // (as heed-planner loads them in processes mode); planning stays synchronous (lock step).
  planner::PlannerNode planner(system.make_transport("planner"), robot, planner::PlanServiceOptions::from_config(config),
                               planner::PlannerNodeOptions{.worker_thread = false, .costmaps = shared_costmaps});
  controller::ControllerNode controller(system.make_transport("controller"), config, shared_costmaps);
  RunObserver observer(system.make_transport("observer"), scenario.name, seed, expectations_of(scenario),
                       scenario.duration_limit_s);
  observer.set_print_events(o.print_events);
  observer.enable_safety(config);
  system.set_clock(twin, system.transport("twin"));
  system.add_node(perception, system.transport("perception"));
  system.add_node(planner, system.transport("planner"));
  system.add_node(controller, system.transport("controller"));
  system.add_node(observer, system.transport("observer"));
  if (recorder) system.add_node(*recorder, system.transport("recorder"));
  if (o.attach) o.attach(system, observer, config);

  std::signal(SIGINT, on_inproc_signal);
  std::signal(SIGTERM, on_inproc_signal);
  const double step_s = config.number("clock.physics_step_s");
  const double speed = config.number("clock.real_time_factor");
  const auto wall_start = std::chrono::steady_clock::now();
  std::int64_t steps = 0;
  while (!g_inproc_signal) {
    system.step();
    ++steps;
    if ((o.until_done && observer.done()) || twin.finished()) break;
    if (o.realtime && steps % 10 == 0) {
      const auto due = wall_start + std::chrono::duration<double>(static_cast<double>(steps) * step_s / speed);
      std::this_thread::sleep_until(std::chrono::time_point_cast<std::chrono::steady_clock::duration>(due));
    }
  }
  system.shutdown();
  if (recorder) {
    if (auto s = recorder->close(); !s) {
      std::fprintf(stderr, "heed run: --record %s: %s\n", o.record.c_str(), s.message().c_str());
      return 1;
    }
    std::fprintf(stderr, "heed run: recorded %lld messages to %s\n", static_cast<long long>(recorder->messages()),
                 o.record.c_str());
  }
  if (o.result_json != nullptr) *o.result_json = observer.json();
  if (o.json) std::printf("%s\n", observer.json().c_str());
  else
    std::fprintf(stderr, "heed run: %s after %.1f s simulated%s%s\n", observer.success() ? "success" : "failure",
                 observer.now_s(), observer.failure().empty() ? "" : ": ", observer.failure().c_str());
  if (g_inproc_signal) return 130;
  return observer.success() ? 0 : 1;
}

}  // namespace heed::eval

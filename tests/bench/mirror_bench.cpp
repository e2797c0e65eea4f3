// The mirror twin's cost per step (twin/mirror.hpp) beside the twin's own
// step, in the same program: one lock-step InprocSystem step of
//
//   BM_SideBySide/0   the sim twin (perturbation level 1: pick-and-give's cell with a
//                     person standing in front of the arm) and a stand-in controller
//                     that commands a joint oscillation every step;
//   BM_SideBySide/1   the same plus the mirror twin (its arm-only Bullet model stepped
//                     once per step, FK and the separation to the person every 10 ms,
//                     one TwinDivergence per 100 ms).
// The difference of the two is the mirror's prediction cost per step. Counter `rtf`:
// simulated seconds per wall second.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "heed/core/config.hpp"
#include "heed/core/inproc_system.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/mirror.hpp"
#include "heed/twin/twin_node.hpp"

namespace {

using namespace heed;

class Oscillator final : public Node {
 public:
  Oscillator(transport::Transport& t, msg::ArmVector q0) : q0_(q0) { commands_ = t.writer<msg::JointCommand>(); }
  std::string_view name() const override { return "controller"; }
  void on_clock(const msg::Clock& clock) override {
    const double t = static_cast<double>(clock.stamp_ns) * 1e-9;
    msg::JointCommand c;
    c.stamp_ns = clock.stamp_ns;
    const double w = 2 * M_PI * 0.5;
    for (std::size_t i = 0; i < c.position.size(); ++i) {
      c.position[i] = q0_[i] + 0.25 * std::sin(w * t + 0.7 * static_cast<double>(i));
      c.velocity[i] = 0.25 * w * std::cos(w * t + 0.7 * static_cast<double>(i));
    }
    commands_.publish(c);
  }

 private:
  msg::ArmVector q0_;
  transport::Writer<msg::JointCommand> commands_;
};

void BM_SideBySide(benchmark::State& state) {
  const bool with_mirror = state.range(0) != 0;
  config::Config config = config::Config::load_default();
  (void)config.set("twin.perturbation.level=1");
  auto loaded = twin::load_scenario("pick-and-give");
  if (!loaded.ok()) {
    state.SkipWithError(loaded.message().c_str());
    return;
  }
  twin::Scenario scenario = *loaded;
  scenario.robot.script.reset();
  scenario.duration_limit_s = 1e6;
  scenario.humans.resize(1);
  scenario.humans[0].start_xy = {1.1, 0.3};
  scenario.humans[0].start_yaw = M_PI;
  scenario.humans[0].timeline.clear();
  const auto robot = model::RobotModel::load_default();
  InprocSystem system;
  twin::TwinNodeOptions options;
  options.mode = msg::ClockMode::LockStep;
  twin::TwinNode sim(system.make_transport("twin"), config, scenario, options);
  Oscillator controller(system.make_transport("controller"), scenario.robot.initial_posture);
  system.set_clock(sim, system.transport("twin"));
  system.add_node(controller, system.transport("controller"));
  std::unique_ptr<twin::MirrorNode> mirror;
  if (with_mirror) {
    auto mirror_options = twin::MirrorOptions::from_config(config);
    mirror_options.humans_from_truth = true;
    mirror_options.keep_history = false;
    mirror = std::make_unique<twin::MirrorNode>(system.make_transport("mirror"), robot, mirror_options);
    system.add_node(*mirror, system.transport("mirror"));
  }
  for (int i = 0; i < 200; ++i) system.step();  // warm up: the person's capsules, the first windows
  for (auto _ : state) system.step();
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * 0.001, benchmark::Counter::kIsRate);
  if (mirror) state.counters["model_steps"] = static_cast<double>(mirror->model_steps());
}
BENCHMARK(BM_SideBySide)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();

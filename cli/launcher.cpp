// heed run: the launcher. Validates the scenario, the parameter file and every
// --set before anything starts; then starts every heed process that this build has
// with one configuration, supervises them (heed/core/supervisor.hpp: restarts with
// back-off, giving up after supervisor.max_restarts, the shutdown order), and stops
// them all on Ctrl-C or when the scenario ends (--until-done). With --inproc every
// node runs in this process instead (inproc_run.hpp).
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/core/supervisor.hpp"
#include "heed/eval/inproc_run.hpp"
#include "heed/eval/junit.hpp"
#include "heed/eval/mcap_trial_recorder.hpp"
#include "heed/eval/run_observer.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::cli {

using eval::expectations_of;
using eval::InprocRunOptions;
using eval::run_inproc;
using eval::RunObserver;
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_stop_signal{0};
void on_signal(int sig) { g_stop_signal = sig; }

struct RunOptions {
  std::string scenario = "pick-and-give";
  bool headless = false;
  bool inproc = false;
  bool lockstep = false;
  std::string attention = "adaptive";
  std::optional<long> seed;
  bool until_done = false;
  bool json = false;
  bool mirror = false;  // --mirror (or twin.mirror.enabled): start heed-mirror beside the twin
  std::string record;
  std::string config_file;
  std::vector<std::string> sets;
  std::string bin_dir;
  int http_port = -1;
  int foxglove_port = -1;
  std::string junit;    // --junit FILE.xml: the run as a JUnit test case
  std::string command;  // the command line without --junit (the replay command)
};

void add_options(CLI::App& app, RunOptions& o) {
  app.add_option("SCENARIO", o.scenario, "a scenario file, or a name from scenarios/ (default: pick-and-give)");
  app.add_flag("--headless", o.headless, "no dashboard (no heed-web process)");
  auto* processes = app.add_flag_callback(
      "--processes", [&o] { o.inproc = false; }, "every node in its own process over DDS (default)");
  app.add_flag("--inproc", o.inproc, "every node in this process over the in-process transport")->excludes(processes);
  auto* realtime = app.add_flag_callback(
      "--realtime", [&o] { o.lockstep = false; }, "pace to the wall clock x clock.real_time_factor (default)");
  app.add_flag("--lockstep", o.lockstep, "advance a step only when every node has answered (deterministic)")
      ->excludes(realtime);
  app.add_option("--attention", o.attention,
                 "adaptive (default): each behaviour at its own period; fixed: every behaviour every tick "
                 "(attention.fixed_rate)")
      ->type_name("MODE")
      ->check(CLI::Validator(
          [](std::string& v) { return v == "adaptive" || v == "fixed" ? std::string() : "'" + v + "': expected adaptive or fixed"; },
          "adaptive|fixed"));
  app.add_option("--seed", o.seed, "seed of the scenario and the sensor noise (default: the scenario's)")
      ->type_name("N")
      ->check(CLI::Range(0L, 2147483647L));
  app.add_flag("--until-done", o.until_done, "stop when the scenario ends; exit code 0 only on success");
  app.add_flag("--json", o.json, "print one JSON object with the run's figures at the end");
  app.add_flag("--mirror", o.mirror,
               "start heed-mirror beside the twin (twin.mirror.enabled; needs --processes): it follows the "
               "robot, predicts twin.mirror.horizon_s ahead and publishes TwinDivergence (set "
               "twin.perturbation.level for a sim twin whose dynamics differ from the mirror's model)");
  app.add_option("--record", o.record,
                 "record every topic to this MCAP file (in processes heed-web records it; with --headless, "
                 "this process, as --inproc does)")
      ->type_name("FILE.mcap");
  app.add_option("--junit", o.junit, "write the run's result as a JUnit XML test report (one testcase)")
      ->type_name("FILE.xml");
  command_line::add_config_options(
      app, o.config_file, o.sets, "override one parameter for this run (repeatable), e.g. --set clock.real_time_factor=2");
  app.add_option("--http-port", o.http_port, "dashboard port (default: web.http_port, 8080)")
      ->type_name("PORT")
      ->check(CLI::Range(0, 65535));
  app.add_option("--foxglove-port", o.foxglove_port, "Foxglove WebSocket port (default: web.foxglove_port, 8765)")
      ->type_name("PORT")
      ->check(CLI::Range(0, 65535));
  app.add_option("--bin-dir", o.bin_dir, "where the heed-* executables are (default: beside heed)")->type_name("DIR");
  app.footer(
      "Exit status: 0 success (with --until-done: the scenario's expectations met), 1 the run failed (a check, "
      "or supervision gave up), 2 bad arguments, scenario or configuration (nothing was started), 130 "
      "stopped by Ctrl-C.");
}

// The parameter file with every --set and --attention applied; the error names what
// was refused.
Result<config::Config> load_config(const RunOptions& o) {
  auto sets = o.sets;
  if (o.attention == "fixed") sets.emplace_back("attention.fixed_rate=true");
  return config::load_with_sets(o.config_file, sets);
}

std::string self_dir() {
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return HEED_BIN_DIR;
  return exe.parent_path().string();
}

// The observer of a processes-mode run: a RunObserver over its own DDS transport,
// with the safety checks on (as in process). In real time the launcher's loop polls
// it. In lock step it is one of the barrier's nodes ("observer", in the twin's
// --nodes): a NodeRunner on a thread of its own acknowledges every step after the
// observer has seen it, so it sees exactly what the in-process observer sees and
// never holds the cell back by more than its own work.
//
// Without heed-web (--headless) it also records the run (--record): an
// eval::McapTrialRecorder on the same transport writes the file heed run --inproc
// writes, every sample of a step written before the step is acknowledged.
class ObservedRun {
 public:
  // `record`: the MCAP file to write, "" for none; recording() says whether it opened.
  ObservedRun(std::unique_ptr<transport::Transport> transport, std::unique_ptr<RunObserver> observer, bool lockstep,
              const config::Config& config, const fs::path& record)
      : transport_(std::move(transport)), observer_(std::move(observer)), adapter_(*this) {
    if (!record.empty()) {
      recorder_ = std::make_unique<eval::McapTrialRecorder>(*transport_, eval::McapTrialOptions{0});
      record_file_ = record;
      recording_ = recorder_->open(record);
      if (!recording_) return;  // not started: the launcher refuses the run
    }
    if (!lockstep) {
      clock_ = transport_->reader<msg::Clock>([this](const msg::Clock& c) { on_clock(c); });
      return;
    }
    auto options = node_runner_options(config, true);
    options.handle_signals = false;  // the launcher's own handlers stop the cell
    options.step_timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(config.number("clock.lockstep_timeout_s")));
    runner_ = std::make_unique<NodeRunner>(*transport_, adapter_, options);
    thread_ = std::thread([this] { fault_ = runner_->run() != 0; });
  }
  ~ObservedRun() { stop(); }
  ObservedRun(const ObservedRun&) = delete;
  ObservedRun& operator=(const ObservedRun&) = delete;

  bool lockstep() const { return runner_ != nullptr; }
  // Whether the recording asked for could be started (ok when none was asked for).
  const Status& recording() const { return recording_; }
  // Ends the recording (after finish()): the file is complete; the error if a write failed.
  Status close_recording() {
    stop();
    if (!recorder_) return {};
    const auto recorder = std::move(recorder_);
    if (auto s = recorder->close(); !s) return Error{"--record " + record_file_.string() + ": " + s.message()};
    std::fprintf(stderr, "heed run: recorded %lld messages to %s\n", static_cast<long long>(recorder->messages()),
                 record_file_.string().c_str());
    return {};
  }
  // Counts the mirror's TwinDivergence windows (read once finish() has returned).
  void watch_divergence() {
    divergence_ = transport_->reader<msg::TwinDivergence>([this](const msg::TwinDivergence& d) {
      ++windows_;
      joint_sum_ += d.max_joint_error;
      ee_sum_ += d.end_effector_error;
      joint_max_ = std::max(joint_max_, d.max_joint_error);
      ee_max_ = std::max(ee_max_, d.end_effector_error);
    });
  }
  // {"windows", "max_joint_error_rad": {mean, max}, "end_effector_error_m": {mean, max}}.
  nlohmann::json divergence_json() const {
    const double n = static_cast<double>(std::max<std::int64_t>(1, windows_));
    return {{"windows", windows_},
            {"max_joint_error_rad", {{"mean", joint_sum_ / n}, {"max", joint_max_}}},
            {"end_effector_error_m", {{"mean", ee_sum_ / n}, {"max", ee_max_}}}};
  }
  // Real time: deliver what arrived (the lock-step thread does this itself).
  void poll() {
    if (!lockstep()) transport_->poll();
  }
  bool done() const { return done_; }
  bool fault() const { return fault_; }
  // Once done(): the observer is frozen (run_observer.hpp), so its figures may be read
  // while the lock-step thread goes on acknowledging steps (the twin then stops
  // promptly when told to instead of waiting in its barrier).
  const RunObserver& judged() const { return *observer_; }
  // Stops the lock-step thread (the observer is then this thread's), or in real time
  // handles what is buffered. Then the figures may be read.
  RunObserver& finish() {
    stop();
    if (!lockstep()) observer_->flush();
    return *observer_;
  }

 private:
  // The observer as the runner's node; tells the launcher when the run is done.
  struct Adapter final : Node {
    explicit Adapter(ObservedRun& r) : run(r) {}
    std::string_view name() const override { return "observer"; }
    void on_clock(const msg::Clock& c) override { run.on_clock(c); }
    ObservedRun& run;
  };
  void on_clock(const msg::Clock& c) {
    observer_->on_clock(c);
    done_ = observer_->done();
    if (recorder_) recorder_->on_clock(c);
  }
  void stop() {
    if (!thread_.joinable()) return;
    runner_->request_stop();
    thread_.join();
  }

  std::unique_ptr<transport::Transport> transport_;
  std::unique_ptr<RunObserver> observer_;
  std::unique_ptr<eval::McapTrialRecorder> recorder_;
  fs::path record_file_;
  Status recording_;
  Adapter adapter_;
  transport::Reader<msg::Clock> clock_;
  transport::Reader<msg::TwinDivergence> divergence_;
  std::int64_t windows_ = 0;
  double joint_sum_ = 0, ee_sum_ = 0, joint_max_ = 0, ee_max_ = 0;
  std::unique_ptr<NodeRunner> runner_;
  std::thread thread_;
  std::atomic<bool> done_{false};
  std::atomic<bool> fault_{false};
};

// The arguments of the node processes: the configuration, the overrides, the seed,
// the clock mode. The planner keeps its configured seed, as in process
// (heed-planner --seed would reseed its paths and two runs of one seed would differ).
struct NodeArgs {
  std::vector<std::string> common, planner;
};

NodeArgs node_args(const RunOptions& o, long seed) {
  NodeArgs a;
  if (!o.config_file.empty()) a.common.insert(a.common.end(), {"--config", o.config_file});
  for (const auto& s : o.sets) a.common.insert(a.common.end(), {"--set", s});
  if (o.attention == "fixed") a.common.insert(a.common.end(), {"--set", "attention.fixed_rate=true"});
  a.planner = a.common;
  a.common.insert(a.common.end(), {"--seed", std::to_string(seed)});
  const char* mode = o.lockstep ? "--lockstep" : "--realtime";
  a.common.push_back(mode);
  a.planner.push_back(mode);
  return a;
}

// heed-web takes the parameter file and the overrides (transport.domain_id, web.*)
// but none of the simulation's options.
std::vector<std::string> web_args(const RunOptions& o) {
  std::vector<std::string> args;
  if (!o.config_file.empty()) args.insert(args.end(), {"--config", o.config_file});
  for (const auto& s : o.sets) args.insert(args.end(), {"--set", s});
  if (o.http_port >= 0) args.insert(args.end(), {"--http-port", std::to_string(o.http_port)});
  if (o.foxglove_port >= 0) args.insert(args.end(), {"--foxglove-port", std::to_string(o.foxglove_port)});
  if (!o.record.empty()) args.insert(args.end(), {"--record", o.record});
  return args;
}

// What to start, in start order: observers and consumers first so that nothing the
// twin publishes at its first step is missed; the twin (the clock owner) last, and so
// stopped first. Nullopt (the message printed) when an executable is missing.
std::optional<std::vector<supervisor::ProcessSpec>> plan_processes(const RunOptions& o, const std::string& bin,
                                                                   const NodeArgs& args, bool observer_in_barrier) {
  const auto exe = [&](const std::string& name) { return bin + "/heed-" + name; };
  const auto exists = [&](const std::string& name) { return access(exe(name).c_str(), X_OK) == 0; };
  std::vector<supervisor::ProcessSpec> plan;
  std::vector<std::string> barrier;  // the twin's lock-step --nodes
  if (!o.headless) {
    if (!exists("web")) {
      std::fprintf(stderr, "heed run: %s not found (build it first, or run --headless)\n", exe("web").c_str());
      return std::nullopt;
    }
    plan.push_back({"web", exe("web"), web_args(o)});
  }
  for (const std::string name : {"planner", "controller", "perception"}) {
    if (!exists(name)) continue;
    plan.push_back({name, exe(name), name == "planner" ? args.planner : args.common});
    barrier.push_back(name);
  }
  // The mirror twin: supervised like the others, and in lock step one of the
  // barrier's nodes ("mirror": heed-mirror's transport name).
  if (o.mirror) {
    if (!exists("mirror")) {
      std::fprintf(stderr, "heed run: --mirror (twin.mirror.enabled): %s not found (build it first)\n",
                   exe("mirror").c_str());
      return std::nullopt;
    }
    plan.push_back({"mirror", exe("mirror"), args.common});
    barrier.push_back("mirror");
  }
  if (observer_in_barrier && !barrier.empty()) barrier.push_back("observer");
  if (!exists("twin")) {
    std::fprintf(stderr, "heed run: %s not found (build it first: deploy/build.sh)\n", exe("twin").c_str());
    return std::nullopt;
  }
  auto twin = args.common;
  twin.insert(twin.end(), {"--scenario", o.scenario});
  if (o.until_done) twin.push_back("--until-done");
  if (o.lockstep && !barrier.empty()) {
    std::string list;
    for (const auto& n : barrier) list += (list.empty() ? "" : ",") + n;
    twin.insert(twin.end(), {"--nodes", list});
  }
  plan.push_back({"twin", exe("twin"), twin});
  return plan;
}

// The observer measures the run over DDS, as any other reader would (only for
// --json, --until-done and --junit), and records it with --headless --record; made
// before the processes start, so that in lock step it is one of the twin's --nodes.
// Null when not wanted or when it cannot join. `record` is the file to write.
std::unique_ptr<ObservedRun> observe(const RunOptions& o, const config::Config& config,
                                     const twin::Scenario& scenario, long seed, const fs::path& record) {
  if (!o.json && !o.until_done && o.junit.empty() && record.empty()) return nullptr;
  try {
    transport::DdsOptions dds;
    // Lock step: the name the twin's barrier waits for (StepAck carries the transport's).
    dds.node_name = o.lockstep ? "observer" : "launcher";
    dds.domain_id = config.integer("transport.domain_id");
    dds.lockstep = o.lockstep;
    auto transport = std::make_unique<transport::DdsTransport>(dds);
    auto observer = std::make_unique<RunObserver>(*transport, scenario.name, seed, expectations_of(scenario),
                                                  scenario.duration_limit_s);
    observer->enable_safety(config);
    auto observed =
        std::make_unique<ObservedRun>(std::move(transport), std::move(observer), o.lockstep, config, record);
    if (o.mirror) observed->watch_divergence();
    return observed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heed run: cannot observe the run: %s\n", e.what());
    return nullptr;
  }
}

// How the supervised run ended.
struct Outcome {
  int exit_code = 0;
  std::string gave_up;  // why supervision gave up, "" if it did not
};

// The observer's verdict, the lock-step fault or Ctrl-C, checked between supervision
// steps; nullopt while the run goes on.
std::optional<Outcome> observed_end(const RunOptions& o, const ObservedRun* observed) {
  if (observed && o.until_done && observed->done()) return Outcome{observed->judged().success() ? 0 : 1, ""};
  if (observed && observed->fault()) {
    std::fprintf(stderr, "heed run: the observer's lock-step wait timed out; stopping the cell\n");
    return Outcome{1, "observer: lock-step timeout"};
  }
  if (g_stop_signal) {
    std::fprintf(stderr, "\nheed run: stopping (signal %d)\n", g_stop_signal.load());
    return Outcome{130, ""};
  }
  return std::nullopt;
}

// Supervises until the scenario ends, supervision gives up, the observer decides or
// Ctrl-C; a cell restart (a new world) gets a new observer.
Outcome supervise(supervisor::Supervisor& cell, std::unique_ptr<ObservedRun>& observed, const RunOptions& o,
                  const std::function<void()>& new_observer) {
  for (;;) {
    cell.pump(std::chrono::milliseconds(observed && !observed->lockstep() ? 5 : 50));
    if (observed) observed->poll();
    if (auto end = observed_end(o, observed.get())) return *end;
    const supervisor::Step step = cell.supervise();
    if (step.cell_restarted) new_observer();
    if (step.kind == supervisor::Step::Kind::Failed) return {1, step.reason};
    if (step.kind == supervisor::Step::Kind::Ended) {
      const bool ok = observed ? observed->finish().success() : true;
      if (!ok || !o.until_done) std::fprintf(stderr, "heed run: twin (pid %d) %s\n", step.pid, step.status.c_str());
      return {ok ? 0 : 1, ""};
    }
  }
}

// The observer's figures plus the supervisor's: restarts per process and, when it
// gave up, the reason (the run then failed).
std::string run_report(ObservedRun& observed, const supervisor::Supervisor& cell, const RunOptions& o,
                       const std::string& gave_up) {
  const RunObserver& observer = observed.finish();
  auto report = nlohmann::json::parse(observer.json(), nullptr, false);
  if (!report.is_object()) return observer.json();
  report["restarts"] = cell.restarts();
  if (o.mirror) report["mirror"] = observed.divergence_json();
  if (!gave_up.empty()) {
    report["success"] = false;
    const auto f = report["failure"];
    report["failure"] = "supervisor: " + gave_up + (f.is_string() ? "; " + f.get<std::string>() : "");
  }
  return report.dump();
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// --junit: the run's result as one JUnit test case; a report that cannot be written
// fails the run.
int write_junit(const RunOptions& o, const std::string& result, double wall_s, int exit_code) {
  if (o.junit.empty()) return exit_code;
  if (auto s = eval::write_run_junit(o.junit, result, o.command, o.record, wall_s); !s) {
    std::fprintf(stderr, "heed run: --junit: %s\n", s.message().c_str());
    if (exit_code == 0) return 1;
  }
  return exit_code;
}

int run_processes(const RunOptions& o, const config::Config& config, const twin::Scenario& scenario) {
  const auto run_start = std::chrono::steady_clock::now();
  const std::string bin = o.bin_dir.empty() ? self_dir() : o.bin_dir;
  // The run's seed: --seed, else the scenario's (as heed run --inproc), so that every
  // process gets the same one.
  const long seed = o.seed.value_or(scenario.seed);
  // --record with --headless: this process records (heed-web does otherwise). A cell
  // restarted anew records to a file of its own (NAME-restart-N.mcap), so the first
  // part is kept.
  int cells = 0;
  const auto record_file = [&]() -> fs::path {
    if (o.record.empty() || !o.headless) return {};
    fs::path p(o.record);
    if (cells++ > 0) p.replace_filename(p.stem().string() + "-restart-" + std::to_string(cells - 1) + p.extension().string());
    return p;
  };
  std::unique_ptr<ObservedRun> observed = observe(o, config, scenario, seed, record_file());
  if (!o.record.empty() && o.headless && !observed) {
    std::fprintf(stderr, "heed run: --record %s: cannot join the cell to record it\n", o.record.c_str());
    return 1;
  }
  if (observed && !observed->recording()) {
    std::fprintf(stderr, "heed run: --record %s: %s\n", o.record.c_str(), observed->recording().message().c_str());
    return 2;
  }
  const auto plan = plan_processes(o, bin, node_args(o, seed), o.lockstep && observed);
  if (!plan) return 2;

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  auto policy = supervisor::Policy::from_config(config);
  policy.restart_cell_on_any_crash = o.lockstep;  // the barrier's counts start again
  supervisor::Supervisor cell(policy, [](const std::string& m) { std::fprintf(stderr, "heed run: %s\n", m.c_str()); });
  if (!cell.start(*plan).ok()) return 1;  // the supervisor has logged why
  if (!o.headless && plan->front().name == "web") {
    const int port = o.http_port >= 0 ? o.http_port : config.integer("web.http_port");
    std::fprintf(stderr, "heed run: dashboard at http://127.0.0.1:%d  (Ctrl-C stops everything)\n", port);
  }
  int recording_failed = 0;
  const auto close_recording = [&] {
    if (!observed) return;
    if (auto s = observed->close_recording(); !s) {
      std::fprintf(stderr, "heed run: %s\n", s.message().c_str());
      recording_failed = 1;
    }
  };
  const Outcome outcome = supervise(cell, observed, o, [&] {
    close_recording();
    observed.reset();
    observed = observe(o, config, scenario, seed, record_file());
    if (observed && !observed->recording())
      std::fprintf(stderr, "heed run: --record: %s\n", observed->recording().message().c_str());
  });
  cell.stop_all();
  int exit_code = outcome.exit_code;
  if (observed && (o.json || !o.junit.empty())) {
    const std::string result = run_report(*observed, cell, o, outcome.gave_up);
    if (o.json) std::printf("%s\n", result.c_str());
    exit_code = write_junit(o, result, seconds_since(run_start), exit_code);
  }
  close_recording();
  return exit_code != 0 ? exit_code : recording_failed;
}

}  // namespace

int run_main(int argc, char** argv) {
  RunOptions options;
  CLI::App app("Runs a scenario: starts every process with one configuration (or runs them all in this process "
               "with --inproc), supervises them (a crashed process is restarted with back-off; after "
               "supervisor.max_restarts the run gives up loudly), stops them all on Ctrl-C.",
               "heed run");
  command_line::format(app);
  add_options(app, options);
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  // The replay command: the command line without --junit.
  options.command = "heed run";
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--junit") ++i;
    else if (!std::string_view(argv[i]).starts_with("--junit=")) options.command += " " + std::string(argv[i]);
  // Everything the run needs is checked here, before any process starts: the
  // parameter file, every --set, the scenario.
  const auto config = load_config(options);
  if (!config) {
    std::fprintf(stderr, "heed run: %s\n", config.message().c_str());
    return 2;
  }
  const auto loaded = twin::load_scenario(options.scenario);
  if (!loaded.ok()) {
    std::fprintf(stderr, "heed run: %s\n", loaded.message().c_str());
    return 2;
  }
  RunOptions run = options;
  if (config->boolean("twin.mirror.enabled")) run.mirror = true;
  if (run.mirror && run.inproc) {
    std::fprintf(stderr, "heed run: --mirror (twin.mirror.enabled) needs --processes; in process, side-by-side runs "
                         "are heed eval mirror\n");
    if (options.mirror) return 2;
    run.mirror = false;  // from the parameter file: the in-process run goes on without it
  }
  if (run.mirror && run.lockstep && config->string("twin.mirror.source") == "ros2") {
    std::fprintf(stderr, "heed run: --mirror with twin.mirror.source = ros2 follows a ROS 2 robot, which runs in real "
                         "time: --lockstep cannot step it (run with --realtime)\n");
    return 2;
  }
  if (run.inproc) {
    InprocRunOptions in;
    in.scenario = run.scenario;
    in.config = *config;
    in.seed = run.seed;
    in.realtime = !run.lockstep;
    in.until_done = run.until_done;
    in.json = run.json;
    in.record = run.record;
    std::string result;
    if (!run.junit.empty()) in.result_json = &result;
    const auto start = std::chrono::steady_clock::now();
    const int rc = run_inproc(in);
    return write_junit(run, result, seconds_since(start), rc);
  }
  return run_processes(run, *config, *loaded);
}

}  // namespace heed::cli

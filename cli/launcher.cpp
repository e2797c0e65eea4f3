// heed run: the launcher. Starts every heed process that this build has, with one
// configuration, prefixes their output with their name, supervises them, and stops
// them all in a safe order on Ctrl-C or when the scenario ends (--until-done).
//
// Supervision (issue 9): a process that dies (a signal, or exit code 1: a runtime
// failure) is reported and started again after a back-off of supervisor.backoff_s,
// doubled after each crash of that process (at most 8x); the others keep running
// (their fail-safes hold the arm meanwhile) and the restarted one rejoins. After
// supervisor.max_restarts restarts of one process, its next crash gives up loudly:
// the cell is stopped and the run fails with the reason. A process that exits with
// another code (2: bad arguments or configuration) is not restarted: that would not
// help. The twin is the world and the clock: when it dies the whole cell restarts
// (every node starts afresh with the new world), and so does any crash in lock-step
// mode (the barrier's counts start again). max_restarts = 0 restores the old
// behaviour: the first crash stops everything.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "heed/core/config.hpp"
#include "heed/core/node_runner.hpp"
#include "heed/eval/inproc_run.hpp"
#include "heed/eval/junit.hpp"
#include "heed/eval/run_observer.hpp"
#include "heed/core/dds_transport.hpp"
#include "heed/twin/scenario.hpp"

extern char** environ;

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

const char* kUsage =
    "usage: heed run [SCENARIO] [options]\n"
    "  SCENARIO             a file, or a name from scenarios/ (default: pick-and-give)\n"
    "  --headless           no dashboard (no web process)\n"
    "  --processes          every node in its own process over DDS (default)\n"
    "  --inproc             every node in this process over the in-process transport\n"
    "  --realtime           pace to the wall clock (default)\n"
    "  --lockstep           advance only when every node has answered (deterministic)\n"
    "  --attention MODE     adaptive (default) | fixed (every behaviour every tick)\n"
    "  --seed N             seed of the scenario and the sensor noise\n"
    "  --until-done         stop when the scenario ends; exit code 0 only on success\n"
    "  --json               print one JSON object with the run's figures at the end\n"
    "  --mirror             start heed-mirror beside the twin (twin.mirror.enabled): it\n"
    "                       follows the robot, predicts twin.mirror.horizon_s ahead and\n"
    "                       publishes TwinDivergence (set twin.perturbation.level for a\n"
    "                       sim twin whose dynamics differ from the mirror's model)\n"
    "  --record FILE.mcap   record every topic\n"
    "  --junit FILE.xml     write the run's result as a JUnit XML test report\n"
    "  --config FILE        parameter file (default config/heed.json)\n"
    "  --set KEY=VALUE      override one parameter (repeatable)\n"
    "  --http-port P        dashboard port (default web.http_port, 8080)\n"
    "  --foxglove-port P    Foxglove WebSocket port (default web.foxglove_port, 8765)\n"
    "  --bin-dir DIR        where the heed-* executables are (default: beside heed)\n";

std::optional<RunOptions> parse(int argc, char** argv, std::string& error) {
  RunOptions o;
  bool scenario_given = false;
  o.command = "heed run";
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--junit") == 0) ++i;
    else o.command += " " + std::string(argv[i]);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::optional<std::string> {
      if (i + 1 >= argc) {
        error = std::string("heed run: ") + name + " needs a value";
        return std::nullopt;
      }
      return std::string(argv[++i]);
    };
    auto number = [&](const char* name, long lo, long hi) -> std::optional<long> {
      auto v = value(name);
      if (!v) return std::nullopt;
      char* end = nullptr;
      errno = 0;
      const long n = std::strtol(v->c_str(), &end, 10);
      if (errno || end == v->c_str() || *end || n < lo || n > hi) {
        error = std::string("heed run: ") + name + " = '" + *v + "': expected an integer in [" +
                std::to_string(lo) + ", " + std::to_string(hi) + "]";
        return std::nullopt;
      }
      return n;
    };
    if (a == "--junit") {
      auto v = value("--junit");
      if (!v) return std::nullopt;
      o.junit = *v;
      continue;
    }
    if (a == "--headless") o.headless = true;
    else if (a == "--inproc") o.inproc = true;
    else if (a == "--processes") o.inproc = false;
    else if (a == "--lockstep") o.lockstep = true;
    else if (a == "--realtime") o.lockstep = false;
    else if (a == "--until-done") o.until_done = true;
    else if (a == "--json") o.json = true;
    else if (a == "--mirror") o.mirror = true;
    else if (a == "--attention") {
      auto v = value("--attention");
      if (!v) return std::nullopt;
      if (*v != "adaptive" && *v != "fixed") {
        error = "heed run: --attention = '" + *v + "': expected adaptive or fixed";
        return std::nullopt;
      }
      o.attention = *v;
    } else if (a == "--seed") {
      auto n = number("--seed", 0, 2147483647);
      if (!n) return std::nullopt;
      o.seed = *n;
    } else if (a == "--record") {
      auto v = value("--record");
      if (!v) return std::nullopt;
      o.record = *v;
    } else if (a == "--config") {
      auto v = value("--config");
      if (!v) return std::nullopt;
      o.config_file = *v;
    } else if (a == "--set") {
      auto v = value("--set");
      if (!v) return std::nullopt;
      o.sets.push_back(*v);
    } else if (a == "--bin-dir") {
      auto v = value("--bin-dir");
      if (!v) return std::nullopt;
      o.bin_dir = *v;
    } else if (a == "--http-port") {
      auto n = number("--http-port", 0, 65535);
      if (!n) return std::nullopt;
      o.http_port = static_cast<int>(*n);
    } else if (a == "--foxglove-port") {
      auto n = number("--foxglove-port", 0, 65535);
      if (!n) return std::nullopt;
      o.foxglove_port = static_cast<int>(*n);
    } else if (!a.empty() && a[0] == '-') {
      error = "heed run: unknown option '" + a + "' (heed run --help)";
      return std::nullopt;
    } else if (!scenario_given) {
      o.scenario = a;
      scenario_given = true;
    } else {
      error = "heed run: a second scenario '" + a + "': give one";
      return std::nullopt;
    }
  }
  return o;
}

std::string self_dir() {
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return HEED_BIN_DIR;
  return exe.parent_path().string();
}

struct Child {
  std::string name;  // "twin", "perception", ...
  pid_t pid = -1;
  int out_fd = -1;   // read end of the child's stdout+stderr
  std::string partial;
  bool exited = false;
  int status = 0;
  // Supervision.
  std::string exe;
  std::vector<std::string> args;
  bool handled = true;   // its exit has been acted on (true while running)
  int restarts = 0;      // times restarted after a crash of its own
  bool restart_pending = false;
  std::chrono::steady_clock::time_point restart_at{};
};

void forward_output(Child& c) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(c.out_fd, buffer, sizeof buffer);
    if (n <= 0) break;
    c.partial.append(buffer, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = c.partial.find('\n')) != std::string::npos) {
      std::fprintf(stderr, "[%s] %s\n", c.name.c_str(), c.partial.substr(0, nl).c_str());
      c.partial.erase(0, nl + 1);
    }
  }
}

std::optional<Child> spawn(const std::string& name, const std::string& exe,
                           const std::vector<std::string>& args) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return std::nullopt;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Own process group: the terminal's Ctrl-C reaches only the launcher, which then
  // stops the processes in a safe order.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    std::fprintf(stderr, "heed run: cannot start %s: %s\n", exe.c_str(), std::strerror(rc));
    return std::nullopt;
  }
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  Child c;
  c.name = name;
  c.pid = pid;
  c.out_fd = fds[0];
  return c;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "killed by signal " + std::to_string(sig) + " (" + sigdescr_np(sig) + ")";
  }
  return "stopped";
}

// Reaps children that have exited; returns true if any did.
bool reap(std::vector<Child>& children) {
  bool any = false;
  for (auto& c : children) {
    if (c.exited) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      forward_output(c);
      c.exited = true;
      c.status = status;
      any = true;
    }
  }
  return any;
}

void pump_output(std::vector<Child>& children, int timeout_ms) {
  std::vector<pollfd> fds;
  for (auto& c : children)
    if (!c.exited) fds.push_back({c.out_fd, POLLIN, 0});
  if (fds.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return;
  }
  poll(fds.data(), fds.size(), timeout_ms);
  for (auto& c : children)
    if (!c.exited) forward_output(c);
}

// Stops one child with SIGTERM then, after a grace period, SIGKILL.
void stop_one(std::vector<Child>& children, Child& child) {
  if (child.exited) return;
  kill(child.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (!child.exited && std::chrono::steady_clock::now() < deadline) {
    pump_output(children, 20);
    reap(children);
  }
  if (!child.exited) {
    std::fprintf(stderr, "heed run: %s (pid %d) did not stop in 3 s; killing it\n", child.name.c_str(), child.pid);
    kill(child.pid, SIGKILL);
    int status = 0;
    waitpid(child.pid, &status, 0);
    child.exited = true;
    child.status = status;
  }
}

// Stops the children in the given order (the clock owner last).
void stop_all(std::vector<Child>& children) {
  for (auto it = children.rbegin(); it != children.rend(); ++it) stop_one(children, *it);
  for (auto& c : children)
    if (c.out_fd >= 0) {
      close(c.out_fd);
      c.out_fd = -1;
    }
}

// Starts a child again with its executable and arguments (after a crash).
bool respawn(Child& c) {
  if (c.out_fd >= 0) close(c.out_fd);
  c.out_fd = -1;
  auto fresh = spawn(c.name, c.exe, c.args);
  if (!fresh) return false;
  c.pid = fresh->pid;
  c.out_fd = fresh->out_fd;
  c.partial.clear();
  c.exited = false;
  c.status = 0;
  c.handled = false;
  c.restart_pending = false;
  return true;
}

// A death worth a restart: a signal, or exit code 1 (a runtime failure). A node
// other than the twin that exits 0 is gone too (someone stopped it).
bool restartable(const Child& c) {
  if (WIFSIGNALED(c.status)) return true;
  if (!WIFEXITED(c.status)) return false;
  const int code = WEXITSTATUS(c.status);
  return code == 1 || (code == 0 && c.name != "twin");
}

// The observer of a processes-mode run: a RunObserver over its own DDS transport,
// with the safety checks on (as in process). In real time the launcher's loop polls
// it. In lock step it is one of the barrier's nodes ("observer", in the twin's
// --nodes): a NodeRunner on a thread of its own acknowledges every step after the
// observer has seen it, so it sees exactly what the in-process observer sees and
// never holds the cell back by more than its own work.
class ObservedRun {
 public:
  ObservedRun(std::unique_ptr<transport::Transport> transport, std::unique_ptr<RunObserver> observer, bool lockstep,
              const config::Config& config)
      : transport_(std::move(transport)), observer_(std::move(observer)), adapter_(*this) {
    if (!lockstep) {
      clock_ = transport_->reader<msg::Clock>([this](const msg::Clock& c) {
        observer_->on_clock(c);
        done_ = observer_->done();
      });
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
    void on_clock(const msg::Clock& c) override {
      run.observer_->on_clock(c);
      run.done_ = run.observer_->done();
    }
    ObservedRun& run;
  };
  void stop() {
    if (!thread_.joinable()) return;
    runner_->request_stop();
    thread_.join();
  }

  std::unique_ptr<transport::Transport> transport_;
  std::unique_ptr<RunObserver> observer_;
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

int run_processes(const RunOptions& o, const config::Config& config) {
  const auto run_start = std::chrono::steady_clock::now();
  const std::string bin = o.bin_dir.empty() ? self_dir() : o.bin_dir;
  // The run's seed: --seed, else the scenario's (as heed run --inproc), so that every
  // process gets the same one.
  std::optional<long> seed = o.seed;
  if (!seed)
    if (const auto loaded = twin::load_scenario(o.scenario); loaded.ok()) seed = loaded.scenario->seed;
  std::vector<std::string> common;
  if (!o.config_file.empty()) common.insert(common.end(), {"--config", o.config_file});
  for (const auto& s : o.sets) common.insert(common.end(), {"--set", s});
  if (o.attention == "fixed") common.insert(common.end(), {"--set", "attention.fixed_rate=true"});
  // The planner keeps its configured seed, as in process (heed-planner --seed would
  // reseed its paths and the two runs of one seed would differ).
  std::vector<std::string> planner_args = common;
  if (seed) common.insert(common.end(), {"--seed", std::to_string(*seed)});
  common.push_back(o.lockstep ? "--lockstep" : "--realtime");
  planner_args.push_back(o.lockstep ? "--lockstep" : "--realtime");

  // The observer measures the run over DDS, as any other reader would; made before
  // the processes start, so that in lock step it is one of the twin's --nodes.
  std::unique_ptr<ObservedRun> observed;
  const auto make_observer = [&] {
    observed.reset();
    if (!o.json && !o.until_done && o.junit.empty()) return;
    const auto loaded = twin::load_scenario(o.scenario);
    if (!loaded.ok()) return;
    try {
      transport::DdsOptions dds;
      // Lock step: the name the twin's barrier waits for (StepAck carries the transport's).
      dds.node_name = o.lockstep ? "observer" : "launcher";
      dds.domain_id = config.integer("transport.domain_id");
      dds.lockstep = o.lockstep;
      auto transport = std::make_unique<transport::DdsTransport>(dds);
      auto observer = std::make_unique<RunObserver>(*transport, loaded.scenario->name, seed.value_or(loaded.scenario->seed),
                                                    expectations_of(*loaded.scenario), loaded.scenario->duration_limit_s);
      observer->enable_safety(config);
      observed = std::make_unique<ObservedRun>(std::move(transport), std::move(observer), o.lockstep, config);
      if (o.mirror) observed->watch_divergence();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "heed run: cannot observe the run: %s\n", e.what());
    }
  };
  make_observer();

  // Start order: observers and consumers first so that nothing the twin publishes
  // at its first step is missed; the twin (the clock owner) last.
  struct Planned {
    std::string name;
    std::vector<std::string> args;
  };
  std::vector<Planned> plan;
  std::vector<std::string> lockstep_nodes;
  const auto exists = [&](const std::string& name) {
    return access((bin + "/heed-" + name).c_str(), X_OK) == 0;
  };
  if (!o.headless && exists("web")) {
    // heed-web takes the parameter file and the overrides (transport.domain_id, web.*)
    // but none of the simulation's options.
    std::vector<std::string> args;
    if (!o.config_file.empty()) args.insert(args.end(), {"--config", o.config_file});
    for (const auto& s : o.sets) args.insert(args.end(), {"--set", s});
    if (o.http_port >= 0) args.insert(args.end(), {"--http-port", std::to_string(o.http_port)});
    if (o.foxglove_port >= 0) args.insert(args.end(), {"--foxglove-port", std::to_string(o.foxglove_port)});
    if (!o.record.empty()) args.insert(args.end(), {"--record", o.record});
    plan.push_back({"web", args});
  } else if (!o.record.empty()) {
    std::fprintf(stderr, "heed run: --record needs the web process, which is %s\n",
                 o.headless ? "off with --headless" : "not built");
    return 2;
  }
  for (const char* name : {"planner", "controller", "perception"}) {
    if (!exists(name)) continue;
    plan.push_back({name, std::string(name) == "planner" ? planner_args : common});
    lockstep_nodes.push_back(name);
  }
  // The mirror twin (issue 8's side-by-side runs): supervised like the others, and in
  // lock step one of the barrier's nodes ("mirror": heed-mirror's transport name).
  if (o.mirror) {
    if (!exists("mirror")) {
      std::fprintf(stderr, "heed run: --mirror (twin.mirror.enabled): %s/heed-mirror not found (build it first)\n",
                   bin.c_str());
      return 2;
    }
    plan.push_back({"mirror", common});
    lockstep_nodes.push_back("mirror");
  }
  if (o.lockstep && observed && !lockstep_nodes.empty()) lockstep_nodes.push_back("observer");
  if (!exists("twin")) {
    std::fprintf(stderr, "heed run: %s/heed-twin not found (build it first: deploy/build.sh)\n", bin.c_str());
    return 2;
  }
  {
    auto args = common;
    args.insert(args.end(), {"--scenario", o.scenario});
    if (o.until_done) args.push_back("--until-done");
    if (o.lockstep && !lockstep_nodes.empty()) {
      std::string list;
      for (const auto& n : lockstep_nodes) list += (list.empty() ? "" : ",") + n;
      args.insert(args.end(), {"--nodes", list});
    }
    plan.push_back({"twin", args});
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  std::vector<Child> children;
  for (const auto& p : plan) {
    auto c = spawn(p.name, bin + "/heed-" + p.name, p.args);
    if (!c) {
      stop_all(children);
      return 1;
    }
    std::fprintf(stderr, "heed run: started %s (pid %d)\n", p.name.c_str(), c->pid);
    c->exe = bin + "/heed-" + p.name;
    c->args = p.args;
    c->handled = false;
    children.push_back(std::move(*c));
  }
  const int max_restarts = config.integer("supervisor.max_restarts");
  const double backoff_s = config.number("supervisor.backoff_s");
  if (!o.headless && exists("web")) {
    const int port = o.http_port >= 0 ? o.http_port : config.integer("web.http_port");
    std::fprintf(stderr, "heed run: dashboard at http://127.0.0.1:%d  (Ctrl-C stops everything)\n", port);
  }

  std::map<std::string, int> restarts_of;  // for the JSON report
  std::string gave_up;                     // why supervision gave up, "" if it did not

  int exit_code = 0;
  using steady = std::chrono::steady_clock;
  for (;;) {
    pump_output(children, observed && !observed->lockstep() ? 5 : 50);
    if (observed) observed->poll();
    if (observed && o.until_done && observed->done()) {
      exit_code = observed->judged().success() ? 0 : 1;
      break;
    }
    if (observed && observed->fault()) {
      std::fprintf(stderr, "heed run: the observer's lock-step wait timed out; stopping the cell\n");
      gave_up = "observer: lock-step timeout";
      exit_code = 1;
      break;
    }
    if (g_stop_signal) {
      std::fprintf(stderr, "\nheed run: stopping (signal %d)\n", g_stop_signal.load());
      exit_code = 130;
      break;
    }
    // Restarts that are due: first stop what still runs of a cell restart (the last
    // started first), then start them in start order (the twin last).
    const auto now = steady::now();
    bool restarted_cell = false, failed_restart = false;
    for (auto it = children.rbegin(); it != children.rend(); ++it)
      if (it->restart_pending && now >= it->restart_at && !it->exited) stop_one(children, *it);
    for (auto& c : children) {
      if (!c.restart_pending || now < c.restart_at) continue;
      if (!respawn(c)) {
        gave_up = "cannot start " + c.exe + " again";
        failed_restart = true;
        break;
      }
      std::fprintf(stderr, "heed run: restarted %s (pid %d)\n", c.name.c_str(), c.pid);
      if (c.name == "twin") restarted_cell = true;
    }
    if (failed_restart) {
      exit_code = 1;
      break;
    }
    if (restarted_cell) make_observer();  // a new world: judge the new run
    reap(children);
    bool stop = false;
    for (auto& c : children) {
      if (!c.exited || c.handled) continue;
      c.handled = true;
      const std::string how = describe_status(c.status);
      if (c.name == "twin" && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0) {
        // The scenario ended.
        bool ok = true;
        if (observed) ok = observed->finish().success();
        if (!ok || !o.until_done) std::fprintf(stderr, "heed run: twin (pid %d) %s\n", c.pid, how.c_str());
        exit_code = ok ? 0 : 1;
        stop = true;
        break;
      }
      if (!restartable(c)) {
        std::fprintf(stderr, "heed run: %s (pid %d) %s; not restarting it (it would fail again); stopping the others\n",
                     c.name.c_str(), c.pid, how.c_str());
        gave_up = c.name + " " + how;
        exit_code = 1;
        stop = true;
        break;
      }
      if (c.restarts >= max_restarts) {
        std::fprintf(stderr,
                     "heed run: %s (pid %d) %s; GIVING UP: it crashed %d time(s), restarted %d time(s) "
                     "(supervisor.max_restarts = %d); stopping the cell\n",
                     c.name.c_str(), c.pid, how.c_str(), c.restarts + 1, c.restarts, max_restarts);
        gave_up = c.name + " crashed " + std::to_string(c.restarts + 1) + " time(s), the last " + how +
                  "; gave up after " + std::to_string(c.restarts) + " restart(s)";
        exit_code = 1;
        stop = true;
        break;
      }
      const double delay = backoff_s * static_cast<double>(1 << std::min(c.restarts, 3));
      ++c.restarts;
      ++restarts_of[c.name];
      const auto at = steady::now() + std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(delay));
      const bool whole_cell = c.name == "twin" || o.lockstep;
      std::fprintf(stderr, "heed run: %s (pid %d) %s; restarting %s in %.2f s (restart %d of %d)\n", c.name.c_str(),
                   c.pid, how.c_str(), whole_cell ? "the whole cell" : "it", delay, c.restarts, max_restarts);
      c.restart_pending = true;
      c.restart_at = at;
      if (whole_cell) {
        // The others start afresh with the new world (or the new barrier). They are
        // stopped when the restart is due, so that their fail-safes can act and say
        // so meanwhile; whatever they do until then is part of this restart.
        for (auto& other : children) {
          if (&other == &c) continue;
          other.handled = true;
          other.restart_pending = true;
          other.restart_at = at;
        }
      }
    }
    if (stop) break;
  }
  stop_all(children);
  if (observed && (o.json || !o.junit.empty())) {
    const RunObserver& observer = observed->finish();
    // The observer's figures plus the supervisor's: restarts per process and, when it
    // gave up, the reason (the run then failed).
    auto report = nlohmann::json::parse(observer.json(), nullptr, false);
    if (report.is_object()) {
      report["restarts"] = restarts_of;
      if (o.mirror) report["mirror"] = observed->divergence_json();
      if (!gave_up.empty()) {
        report["success"] = false;
        const auto f = report["failure"];
        report["failure"] = "supervisor: " + gave_up + (f.is_string() ? "; " + f.get<std::string>() : "");
      }
    }
    const std::string result = report.is_object() ? report.dump() : observer.json();
    if (o.json) std::printf("%s\n", result.c_str());
    if (!o.junit.empty())
      if (auto e = eval::write_run_junit(o.junit, result, o.command, o.record, std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count()); !e.empty()) {
        std::fprintf(stderr, "heed run: --junit: %s\n", e.c_str());
        if (exit_code == 0) exit_code = 1;
      }
  }
  return exit_code;
}

}  // namespace

int run_main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  std::string error;
  const auto options = parse(argc, argv, error);
  if (!options) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  // Validate the configuration once, here, so a bad file is reported before any
  // process starts.
  config::Config config;
  try {
    config = options->config_file.empty() ? config::Config::load_default()
                                          : config::Config::load(options->config_file);
    for (const auto& s : options->sets)
      if (auto err = config.set(s)) {
        std::fprintf(stderr, "heed run: --set %s: %s\n", s.c_str(), err->c_str());
        return 2;
      }
    if (options->attention == "fixed") (void)config.set("attention.fixed_rate=true");
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "heed run: %s\n", e.what());
    return 2;
  }
  RunOptions run = *options;
  if (config.boolean("twin.mirror.enabled")) run.mirror = true;
  if (run.mirror && run.inproc) {
    std::fprintf(stderr, "heed run: --mirror (twin.mirror.enabled) needs --processes; in process, side-by-side runs "
                         "are heed eval mirror\n");
    if (options->mirror) return 2;
    run.mirror = false;  // from the parameter file: the in-process run goes on without it
  }
  if (options->inproc) {
    InprocRunOptions in;
    in.scenario = options->scenario;
    in.config = config;
    in.seed = options->seed;
    in.realtime = !options->lockstep;
    in.until_done = options->until_done;
    in.json = options->json;
    in.record = options->record;
    std::string result;
    if (!options->junit.empty()) in.result_json = &result;
    const auto start = std::chrono::steady_clock::now();
    int rc = run_inproc(in);
    if (!options->junit.empty())
      if (auto e = eval::write_run_junit(options->junit, result, options->command, options->record,
                                         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
          !e.empty()) {
        std::fprintf(stderr, "heed run: --junit: %s\n", e.c_str());
        if (rc == 0) rc = 1;
      }
    return rc;
  }
  return run_processes(run, config);
}

}  // namespace heed::cli

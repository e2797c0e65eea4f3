#include "heed/core/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <optional>
#include <thread>

#include "heed/core/config.hpp"

extern char** environ;

namespace heed::supervisor {

using steady = std::chrono::steady_clock;

Policy Policy::from_config(const config::Config& config) {
  Policy p;
  p.max_restarts = static_cast<int>(config.integer("supervisor.max_restarts"));
  p.backoff_s = config.number("supervisor.backoff_s");
  return p;
}

double backoff_delay(const Policy& policy, int restarts_done) {
  const int doublings = std::clamp(restarts_done, 0, std::max(0, policy.backoff_doublings));
  return policy.backoff_s * static_cast<double>(1 << doublings);
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "killed by signal " + std::to_string(sig) + " (" + sigdescr_np(sig) + ")";
  }
  return "stopped";
}

bool restartable(const Policy& policy, const std::string& name, int status) {
  if (WIFSIGNALED(status)) return true;
  if (!WIFEXITED(status)) return false;
  const int code = WEXITSTATUS(status);
  return code == 1 || (code == 0 && name != policy.cell_process);
}

struct Supervisor::Child {
  ProcessSpec spec;
  pid_t pid = -1;
  int out_fd = -1;  // read end of the child's stdout+stderr
  std::string partial;
  bool exited = false;
  int status = 0;
  bool handled = true;  // its exit has been acted on (false while it runs)
  int restarts = 0;     // times restarted after a crash of its own
  bool restart_pending = false;
  steady::time_point restart_at{};
};

namespace {

struct Spawned {
  pid_t pid;
  int out_fd;
};

// Starts `spec` with its stdout and stderr on a pipe, in its own process group.
Result<Spawned> spawn(const ProcessSpec& spec) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return Error{std::string("pipe: ") + std::strerror(errno)};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(spec.exe.c_str()));
  for (const auto& a : spec.args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, spec.exe.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return Error{"cannot start " + spec.exe + ": " + std::strerror(rc)};
  }
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  return Spawned{pid, fds[0]};
}

}  // namespace

Supervisor::Supervisor(Policy policy, LogSink log, OutputSink output)
    : policy_(std::move(policy)), log_(std::move(log)), output_(std::move(output)) {
  if (!log_) log_ = [](const std::string& m) { std::fprintf(stderr, "supervisor: %s\n", m.c_str()); };
  if (!output_)
    output_ = [](const std::string& name, const std::string& line) {
      std::fprintf(stderr, "[%s] %s\n", name.c_str(), line.c_str());
    };
}

Supervisor::~Supervisor() { stop_all(); }

Status Supervisor::start(const std::vector<ProcessSpec>& plan) {
  for (const auto& spec : plan) {
    const auto s = spawn(spec);
    if (!s) {
      log_(s.message());
      stop_all();
      return s.status();
    }
    Child c;
    c.spec = spec;
    c.pid = s->pid;
    c.out_fd = s->out_fd;
    c.handled = false;
    children_.push_back(std::move(c));
    log_("started " + spec.name + " (pid " + std::to_string(s->pid) + ")");
  }
  return {};
}

pid_t Supervisor::pid_of(const std::string& name) const {
  for (const auto& c : children_)
    if (c.spec.name == name && !c.exited) return c.pid;
  return -1;
}

namespace {

// Forwards the complete lines that are buffered on a child's pipe.
void forward(int fd, std::string& partial, const std::string& name, const Supervisor::OutputSink& out) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    partial.append(buffer, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = partial.find('\n')) != std::string::npos) {
      out(name, partial.substr(0, nl));
      partial.erase(0, nl + 1);
    }
  }
}

}  // namespace

void Supervisor::pump(std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  for (auto& c : children_)
    if (!c.exited && c.out_fd >= 0) fds.push_back({c.out_fd, POLLIN, 0});
  if (fds.empty()) {
    std::this_thread::sleep_for(timeout);
    return;
  }
  poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
  for (auto& c : children_)
    if (!c.exited && c.out_fd >= 0) forward(c.out_fd, c.partial, c.spec.name, output_);
}

bool Supervisor::reap() {
  bool any = false;
  for (auto& c : children_) {
    if (c.exited) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      if (c.out_fd >= 0) forward(c.out_fd, c.partial, c.spec.name, output_);
      c.exited = true;
      c.status = status;
      any = true;
    }
  }
  return any;
}

void Supervisor::stop_one(Child& child) {
  if (child.exited) return;
  stop_order_.push_back(child.spec.name);
  kill(child.pid, SIGTERM);
  const auto deadline = steady::now() + policy_.stop_grace;
  while (!child.exited && steady::now() < deadline) {
    pump(std::chrono::milliseconds(20));
    reap();
  }
  if (child.exited) return;
  char grace[32];
  std::snprintf(grace, sizeof grace, "%g", std::chrono::duration<double>(policy_.stop_grace).count());
  log_(child.spec.name + " (pid " + std::to_string(child.pid) + ") did not stop in " + grace + " s; killing it");
  kill(child.pid, SIGKILL);
  int status = 0;
  waitpid(child.pid, &status, 0);
  child.exited = true;
  child.status = status;
}

void Supervisor::stop_all() {
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) stop_one(*it);
  for (auto& c : children_)
    if (c.out_fd >= 0) {
      close(c.out_fd);
      c.out_fd = -1;
    }
}

Status Supervisor::respawn(Child& c) {
  if (c.out_fd >= 0) close(c.out_fd);
  c.out_fd = -1;
  const auto s = spawn(c.spec);
  if (!s) {
    log_(s.message());
    return s.status();
  }
  c.pid = s->pid;
  c.out_fd = s->out_fd;
  c.partial.clear();
  c.exited = false;
  c.status = 0;
  c.handled = false;
  c.restart_pending = false;
  return {};
}

// Restarts that are due: first stops what still runs of a cell restart (the last
// started first), then starts them in start order (the cell process last).
bool Supervisor::do_due_restarts(Step& step) {
  const auto now = steady::now();
  for (auto it = children_.rbegin(); it != children_.rend(); ++it)
    if (it->restart_pending && now >= it->restart_at && !it->exited) stop_one(*it);
  for (auto& c : children_) {
    if (!c.restart_pending || now < c.restart_at) continue;
    if (auto s = respawn(c); !s) {
      step.kind = Step::Kind::Failed;
      step.reason = "cannot start " + c.spec.exe + " again";
      return false;
    }
    log_("restarted " + c.spec.name + " (pid " + std::to_string(c.pid) + ")");
    if (c.spec.name == policy_.cell_process) step.cell_restarted = true;
  }
  return true;
}

void Supervisor::schedule_restart(Child& c) {
  const double delay = backoff_delay(policy_, c.restarts);
  ++c.restarts;
  ++restarts_of_[c.spec.name];
  const auto at = steady::now() + std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(delay));
  const bool whole_cell = c.spec.name == policy_.cell_process || policy_.restart_cell_on_any_crash;
  char line[256];
  std::snprintf(line, sizeof line, "%s (pid %d) %s; restarting %s in %.2f s (restart %d of %d)", c.spec.name.c_str(),
                c.pid, describe_status(c.status).c_str(), whole_cell ? "the whole cell" : "it", delay, c.restarts,
                policy_.max_restarts);
  log_(line);
  c.restart_pending = true;
  c.restart_at = at;
  if (!whole_cell) return;
  // The others start afresh with the new world (or the new barrier). They are stopped
  // when the restart is due, so that their fail-safes can act and say so meanwhile;
  // whatever they do until then is part of this restart.
  for (auto& other : children_) {
    if (&other == &c) continue;
    other.handled = true;
    other.restart_pending = true;
    other.restart_at = at;
  }
}

// Applies the policy to one exit; true when it ends the run (step says how).
bool Supervisor::handle_exit(Child& c, Step& step) {
  c.handled = true;
  const std::string how = describe_status(c.status);
  const std::string who = c.spec.name + " (pid " + std::to_string(c.pid) + ") " + how;
  step.pid = c.pid;
  step.status = how;
  if (c.spec.name == policy_.cell_process && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0) {
    step.kind = Step::Kind::Ended;
    return true;
  }
  if (!restartable(policy_, c.spec.name, c.status)) {
    log_(who + "; not restarting it (it would fail again); stopping the others");
    step.kind = Step::Kind::Failed;
    step.reason = c.spec.name + " " + how;
    return true;
  }
  if (c.restarts >= policy_.max_restarts) {
    const std::string crashes = std::to_string(c.restarts + 1), restarts = std::to_string(c.restarts);
    log_(who + "; GIVING UP: it crashed " + crashes + " time(s), restarted " + restarts +
         " time(s) (supervisor.max_restarts = " + std::to_string(policy_.max_restarts) + "); stopping the cell");
    step.kind = Step::Kind::Failed;
    step.reason = c.spec.name + " crashed " + crashes + " time(s), the last " + how + "; gave up after " + restarts +
                  " restart(s)";
    return true;
  }
  schedule_restart(c);
  return false;
}

Step Supervisor::supervise() {
  Step step;
  if (!do_due_restarts(step)) return step;
  reap();
  for (auto& c : children_) {
    if (!c.exited || c.handled) continue;
    if (handle_exit(c, step)) return step;
  }
  step.pid = -1;
  step.status.clear();
  return step;
}

}  // namespace heed::supervisor

// The supervisor with real child processes (/bin/sh, /bin/sleep: posix_spawn, not
// mocks): its restart policy (back-off, giving up after max_restarts, exit codes
// that are not restarted, the cell process), and the order it stops processes in.
#include "heed/core/supervisor.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

extern char** environ;

namespace heed::supervisor {
namespace {

using namespace std::chrono_literals;

// The wait status of `/bin/sh -c script`.
int status_of(const std::string& script) {
  const char* argv[] = {"/bin/sh", "-c", script.c_str(), nullptr};
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, 0), pid);
  return status;
}

ProcessSpec sh(const std::string& name, const std::string& script) { return {name, "/bin/sh", {"-c", script}}; }

// A supervisor whose messages and output are kept for the assertions.
struct Recorded {
  explicit Recorded(Policy p)
      : supervisor(std::move(p), [this](const std::string& m) { log.push_back(m); },
                   [this](const std::string& name, const std::string& line) { output.push_back(name + ": " + line); }) {}
  // Pumps and supervises until the run ends or fails (at most `limit`).
  Step run_until_decided(std::chrono::milliseconds limit = 20s) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      supervisor.pump(10ms);
      Step s = supervisor.supervise();
      if (s.cell_restarted) ++cell_restarts;
      if (s.kind != Step::Kind::Running) return s;
    }
    ADD_FAILURE() << "no decision within " << limit.count() << " ms";
    return {};
  }
  bool logged(const std::string& text) const {
    return std::any_of(log.begin(), log.end(), [&](const std::string& m) { return m.find(text) != std::string::npos; });
  }
  long count_output(const std::string& line) const { return std::count(output.begin(), output.end(), line); }
  // Pumps until `lines` lines equal to `line` were written (the children are ready).
  void wait_for_output(const std::string& line, long lines) {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (count_output(line) < lines && std::chrono::steady_clock::now() < deadline) supervisor.pump(10ms);
    ASSERT_EQ(count_output(line), lines) << "the children did not get ready";
  }
  std::string all_log() const {
    std::string s;
    for (const auto& m : log) s += m + "\n";
    return s;
  }

  std::vector<std::string> log, output;
  int cell_restarts = 0;
  Supervisor supervisor;
};

struct TempDir {
  TempDir() {
    char pattern[] = "/tmp/heed-supervisor-XXXXXX";
    path = mkdtemp(pattern);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::filesystem::path path;
};

std::vector<std::string> lines_of(const std::string& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

bool alive(pid_t pid) { return pid > 0 && kill(pid, 0) == 0; }

TEST(SupervisorPolicy, BackOffDoublesUpToItsCap) {
  Policy p;
  p.backoff_s = 0.5;
  p.backoff_doublings = 3;
  std::vector<double> delays;
  for (int n = 0; n < 6; ++n) delays.push_back(backoff_delay(p, n));
  EXPECT_EQ(delays, (std::vector<double>{0.5, 1.0, 2.0, 4.0, 4.0, 4.0}));
  p.backoff_doublings = 0;
  EXPECT_DOUBLE_EQ(backoff_delay(p, 5), 0.5);
}

TEST(SupervisorPolicy, WhichDeathsAreRestarted) {
  const Policy p;  // cell process "twin"
  const int code1 = status_of("exit 1"), code2 = status_of("exit 2"), code3 = status_of("exit 3"),
            code0 = status_of("exit 0"), killed = status_of("kill -KILL $$");
  EXPECT_EQ(describe_status(code3), "exited with code 3");
  EXPECT_EQ(describe_status(killed), "killed by signal 9 (Killed)");
  EXPECT_TRUE(restartable(p, "perception", code1));
  EXPECT_TRUE(restartable(p, "perception", killed));
  EXPECT_TRUE(restartable(p, "perception", code0));  // a node gone is restarted
  EXPECT_FALSE(restartable(p, "twin", code0));       // the cell process exiting 0 ends the run
  EXPECT_TRUE(restartable(p, "twin", code1));
  EXPECT_FALSE(restartable(p, "perception", code2));  // bad arguments: it would fail again
  EXPECT_FALSE(restartable(p, "perception", code3));
}

TEST(Supervisor, RestartsACrashingProcessWithDoublingBackOffThenGivesUpLoudly) {
  Policy p;
  p.max_restarts = 2;
  p.backoff_s = 0.05;
  Recorded r(p);
  ASSERT_TRUE(r.supervisor.start({sh("node", "echo up; exit 1"), {"twin", "/bin/sleep", {"30"}}}).ok());
  const pid_t twin = r.supervisor.pid_of("twin");
  const Step s = r.run_until_decided();
  EXPECT_EQ(s.kind, Step::Kind::Failed);
  EXPECT_EQ(s.reason, "node crashed 3 time(s), the last exited with code 1; gave up after 2 restart(s)");
  EXPECT_TRUE(r.logged("exited with code 1; restarting it in 0.05 s (restart 1 of 2)")) << r.all_log();
  EXPECT_TRUE(r.logged("exited with code 1; restarting it in 0.10 s (restart 2 of 2)")) << r.all_log();
  EXPECT_TRUE(r.logged("exited with code 1; GIVING UP: it crashed 3 time(s), restarted 2 time(s) "
                       "(supervisor.max_restarts = 2); stopping the cell"))
      << r.all_log();
  EXPECT_EQ(r.count_output("node: up"), 3);
  EXPECT_EQ(r.supervisor.restarts().at("node"), 2);
  EXPECT_EQ(r.supervisor.pid_of("twin"), twin);  // a node's crash leaves the others running
  EXPECT_EQ(r.cell_restarts, 0);
  r.supervisor.stop_all();
  EXPECT_FALSE(alive(twin));
}

TEST(Supervisor, GivesUpAtTheFirstCrashWithoutRestarts) {
  Policy p;
  p.max_restarts = 0;
  Recorded r(p);
  ASSERT_TRUE(r.supervisor.start({sh("node", "kill -SEGV $$"), {"twin", "/bin/sleep", {"30"}}}).ok());
  const Step s = r.run_until_decided();
  EXPECT_EQ(s.kind, Step::Kind::Failed);
  EXPECT_EQ(s.status, "killed by signal 11 (Segmentation fault)");
  EXPECT_TRUE(r.supervisor.restarts().empty());
}

TEST(Supervisor, DoesNotRestartAProcessThatExitsWithAnotherCode) {
  Policy p;
  p.backoff_s = 0.01;
  Recorded r(p);
  ASSERT_TRUE(r.supervisor.start({sh("node", "echo once; exit 3"), {"twin", "/bin/sleep", {"30"}}}).ok());
  const Step s = r.run_until_decided();
  EXPECT_EQ(s.kind, Step::Kind::Failed);
  EXPECT_EQ(s.reason, "node exited with code 3");
  EXPECT_TRUE(r.logged("exited with code 3; not restarting it (it would fail again); stopping the others"));
  EXPECT_EQ(r.count_output("node: once"), 1);
  EXPECT_TRUE(r.supervisor.restarts().empty());
}

TEST(Supervisor, TheCellProcessExitingZeroEndsTheRun) {
  Recorded r(Policy{});
  ASSERT_TRUE(r.supervisor.start({{"node", "/bin/sleep", {"30"}}, sh("twin", "sleep 0.1; echo done; exit 0")}).ok());
  const pid_t twin = r.supervisor.pid_of("twin");
  const Step s = r.run_until_decided();
  EXPECT_EQ(s.kind, Step::Kind::Ended);
  EXPECT_EQ(s.pid, twin);
  EXPECT_EQ(r.count_output("twin: done"), 1);
}

TEST(Supervisor, ACrashOfTheCellProcessRestartsEveryProcessInStartOrder) {
  TempDir dir;
  const std::string starts = dir.file("starts"), crashed = dir.file("crashed");
  Policy p;
  p.backoff_s = 0.05;
  Recorded r(p);
  ASSERT_TRUE(r.supervisor.start(
      {sh("node", "echo node >> " + starts + "; exec sleep 30"),
       sh("twin", "sleep 0.1; echo twin >> " + starts + "; [ -e " + crashed + " ] && exit 0; touch " + crashed +
                      "; sleep 0.2; kill -SEGV $$")})
                  .ok());
  const pid_t node = r.supervisor.pid_of("node");
  const Step s = r.run_until_decided();
  EXPECT_EQ(s.kind, Step::Kind::Ended);  // the restarted twin plays its scenario to the end
  EXPECT_EQ(r.cell_restarts, 1);
  EXPECT_TRUE(r.logged("killed by signal 11 (Segmentation fault); restarting the whole cell in 0.05 s (restart 1 of 3)"))
      << r.all_log();
  EXPECT_FALSE(alive(node));
  EXPECT_NE(r.supervisor.pid_of("node"), node);
  EXPECT_EQ(lines_of(starts), (std::vector<std::string>{"node", "twin", "node", "twin"}));
  EXPECT_EQ(r.supervisor.restarts().at("twin"), 1);
  EXPECT_EQ(r.supervisor.restarts().count("node"), 0u);  // restarted with the cell, not for a crash of its own
}

TEST(Supervisor, StopsProcessesInTheReverseOfTheStartOrder) {
  TempDir dir;
  const std::string stopped = dir.file("stopped");
  Recorded r(Policy{});
  std::vector<ProcessSpec> plan;
  for (const char* name : {"web", "planner", "controller", "perception", "twin"})
    plan.push_back(sh(name, std::string("trap 'echo ") + name + " >> " + stopped +
                                "; exit 0' TERM; echo ready; while :; do sleep 0.02; done"));
  ASSERT_TRUE(r.supervisor.start(plan).ok());
  std::vector<pid_t> pids;
  for (const auto& spec : plan) pids.push_back(r.supervisor.pid_of(spec.name));
  for (const auto& spec : plan) r.wait_for_output(spec.name + ": ready", 1);  // every trap installed
  r.supervisor.stop_all();
  const std::vector<std::string> expected{"twin", "perception", "controller", "planner", "web"};
  EXPECT_EQ(r.supervisor.stop_order(), expected);
  EXPECT_EQ(lines_of(stopped), expected);  // each had exited before the next was told to stop
  for (pid_t pid : pids) EXPECT_FALSE(alive(pid));
}

TEST(Supervisor, KillsAProcessThatIgnoresSigtermAfterTheGracePeriod) {
  Policy p;
  p.stop_grace = 200ms;
  Recorded r(p);
  ASSERT_TRUE(r.supervisor.start({sh("stubborn", "trap '' TERM; echo ready; exec sleep 30")}).ok());
  const pid_t pid = r.supervisor.pid_of("stubborn");
  r.wait_for_output("stubborn: ready", 1);  // SIGTERM ignored from here on
  const auto t0 = std::chrono::steady_clock::now();
  r.supervisor.stop_all();
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 200ms);
  EXPECT_TRUE(r.logged("stubborn (pid " + std::to_string(pid) + ") did not stop in 0.2 s; killing it")) << r.all_log();
  EXPECT_FALSE(alive(pid));
}

TEST(Supervisor, AMissingExecutableFailsTheStartAndStopsWhatStarted) {
  Recorded r(Policy{});
  const auto started = r.supervisor.start({{"node", "/bin/sleep", {"30"}}, {"twin", "/nonexistent/heed-twin", {}}});
  EXPECT_FALSE(started.ok());
  EXPECT_EQ(started.message(), "cannot start /nonexistent/heed-twin: No such file or directory");
  EXPECT_TRUE(r.logged("cannot start /nonexistent/heed-twin: No such file or directory")) << r.all_log();
  EXPECT_EQ(r.supervisor.stop_order(), (std::vector<std::string>{"node"}));
  EXPECT_EQ(r.supervisor.pid_of("node"), -1);
}

}  // namespace
}  // namespace heed::supervisor

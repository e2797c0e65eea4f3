// failsafe_probe: injects process faults into a running `heed run --processes` cell
// and measures the time to a safe stop. Used by failsafe_kill_test.sh.
//
//   failsafe_probe --launcher PID --domain N --faults twin,perception,planner,controller
//                  [--move-timeout S] [--settle S]
//
// For each fault in turn it waits until the arm is commanded to move (|q̇_cmd| above
// 0.05 rad/s), kills that process with SIGKILL (only a child of PID, the launcher
// the test started), and measures from the kill, over DDS:
//   detected_s      the first Event of kind "failsafe" (controller or twin);
//   command_zero_s  the first JointCommand with commanded velocity 0 (perception,
//                   planner: the controller's controlled stop);
//   arm_rest_s      the first JointState with |q̇| < 0.01 rad/s (the twin's hold
//                   when the controller died; the stop's end otherwise);
//   commands_end_s  twin: the last JointCommand seen (the controller stops
//                   commanding without a clock);
//   restarted_s     a new heed-<name> child of the launcher is running.
// It prints one JSON object per fault on stdout and exits 0 when every fault was
// injected and every applicable figure measured, 1 otherwise (the reason on stderr).
#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "heed/core/dds_transport.hpp"

using namespace heed;
using steady = std::chrono::steady_clock;

namespace {

double norm(const msg::ArmVector& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

// The pid of the launcher's child running heed-<name>, or nullopt.
std::optional<pid_t> child_pid(pid_t launcher, const std::string& name) {
  const std::string comm = ("heed-" + name).substr(0, 15);
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string dir = entry.path().filename().string();
    if (dir.empty() || dir.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    if (line.substr(open + 1, close - open - 1) != comm) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == launcher && state != 'Z') return static_cast<pid_t>(std::stol(dir));
  }
  return std::nullopt;
}

struct Figures {
  std::string fault;
  pid_t pid = 0, new_pid = 0;
  double detected_s = -1, command_zero_s = -1, arm_rest_s = -1, commands_end_s = -1, restarted_s = -1;
  double stop_time_assumed_s = 0;  // AttentionState.stop_time_s at the kill (the largest until noticed)
  double max_cmd_speed_after = 0;  // rad/s, largest |q̇_cmd| after the kill
  int moved_while_stopped = 0;     // commands with |q̇_cmd| > 0 between the stop and the clear
  bool cleared = false;            // the controller's failsafe_cleared arrived
  std::string detected_by;
};

}  // namespace

int main(int argc, char** argv) {
  pid_t launcher = 0;
  int domain = 0;
  std::vector<std::string> faults;
  double move_timeout = 40, settle = 1.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--launcher") launcher = static_cast<pid_t>(std::stol(v));
    else if (a == "--domain") domain = std::stoi(v);
    else if (a == "--move-timeout") move_timeout = std::stod(v);
    else if (a == "--settle") settle = std::stod(v);
    else if (a == "--faults") {
      std::stringstream s(v);
      std::string f;
      while (std::getline(s, f, ',')) faults.push_back(f);
    } else {
      std::fprintf(stderr, "failsafe_probe: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (launcher <= 0 || faults.empty()) {
    std::fprintf(stderr, "usage: failsafe_probe --launcher PID --domain N --faults a,b,c\n");
    return 2;
  }

  transport::DdsOptions options;
  options.node_name = "failsafe-probe";
  options.domain_id = domain;
  transport::DdsTransport dds(options);

  const auto t_now = [] { return std::chrono::duration<double>(steady::now().time_since_epoch()).count(); };
  double last_command_at = -1, last_command_speed = 0;
  double kill_at = -1;
  Figures* current = nullptr;
  // The Event reader first: poll() drains readers in creation order, so an Event and
  // a JointCommand that arrive together are seen in the order they were written.
  auto events = dds.reader<msg::Event>([&](const msg::Event& e) {
    std::fprintf(stderr, "probe: event %s %s: %s\n", e.source.c_str(), e.kind.c_str(), e.detail.c_str());
    if (current && kill_at >= 0 && e.kind == "failsafe_cleared" && e.source == "controller") current->cleared = true;
    if (!current || kill_at < 0 || e.kind != "failsafe" || current->detected_s >= 0) return;
    current->detected_s = t_now() - kill_at;
    current->detected_by = e.source;
  });
  auto commands = dds.reader<msg::JointCommand>([&](const msg::JointCommand& c) {
    const double t = t_now();
    last_command_at = t;
    last_command_speed = c.mode == msg::JointCommandMode::Stop ? 0.0 : norm(c.velocity);
    if (!current || kill_at < 0) return;
    current->max_cmd_speed_after = std::max(current->max_cmd_speed_after, last_command_speed);
    // The stop counts once the fail-safe has said so (not a trajectory that happened to end).
    if (current->command_zero_s < 0 && current->detected_s >= 0 && last_command_speed < 1e-9)
      current->command_zero_s = t - kill_at;
    // 1e-3 rad/s: the resume ramps α_s up from 0, so a command the same step as the
    // clear is far slower than that.
    else if (current->command_zero_s >= 0 && !current->cleared && last_command_speed > 1e-3)
      ++current->moved_while_stopped;
  });
  // The stopping time the separation monitor's S_p assumed (T_r + tick + T_s of the
  // executor's stop at the current speed): its last value before the kill, and the
  // largest one after it until the fail-safe noticed the fault.
  double last_stop_time_s = 0;
  auto attention = dds.reader<msg::AttentionState>([&](const msg::AttentionState& a) {
    last_stop_time_s = a.stop_time_s;
    if (current && kill_at >= 0 && current->detected_s < 0)
      current->stop_time_assumed_s = std::max(current->stop_time_assumed_s, a.stop_time_s);
  });
  auto joints = dds.reader<msg::JointState>([&](const msg::JointState& j) {
    if (!current || kill_at < 0) return;
    if (current->arm_rest_s < 0 && norm(j.velocity) < 0.01) current->arm_rest_s = t_now() - kill_at;
  });

  const auto spin_until = [&](double seconds, const std::function<bool()>& done) {
    const auto end = steady::now() + std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(seconds));
    while (steady::now() < end) {
      dds.wait(std::chrono::milliseconds(5));
      if (done()) return true;
    }
    return false;
  };

  bool ok = true;
  std::vector<Figures> all;
  all.reserve(faults.size());
  for (const auto& fault : faults) {
    all.push_back({});
    Figures& f = all.back();
    f.fault = fault;
    current = nullptr;
    kill_at = -1;
    // The arm is moving (commanded) and the process to kill is there.
    double moving_since = -1;
    const bool moving = spin_until(move_timeout, [&] {
      const double t = t_now();
      const bool now_moving = last_command_at > t - 0.05 && last_command_speed > 0.05;
      if (!now_moving) moving_since = -1;
      else if (moving_since < 0) moving_since = t;
      return moving_since >= 0 && t - moving_since > 0.2 && child_pid(launcher, fault).has_value();
    });
    if (!moving) {
      std::fprintf(stderr, "probe: %s: the arm was never commanded to move within %.0f s\n", fault.c_str(),
                   move_timeout);
      ok = false;
      break;
    }
    const auto pid = child_pid(launcher, fault);
    f.pid = *pid;
    f.stop_time_assumed_s = last_stop_time_s;
    current = &f;
    kill_at = t_now();
    std::fprintf(stderr, "probe: kill -9 %s (pid %d)\n", fault.c_str(), f.pid);
    if (::kill(f.pid, SIGKILL) != 0) {
      std::fprintf(stderr, "probe: kill %d: %s\n", f.pid, std::strerror(errno));
      ok = false;
      break;
    }
    // Measure until the process is back (and the stop figures are in), at most 30 s.
    const bool back = spin_until(30.0, [&] {
      if (f.restarted_s < 0) {
        const auto p = child_pid(launcher, fault);
        if (p && *p != f.pid) {
          f.new_pid = *p;
          f.restarted_s = t_now() - kill_at;
        }
      }
      const bool stop_measured = fault == "twin" ? f.detected_s >= 0
                                 : fault == "controller" ? f.arm_rest_s >= 0 && f.detected_s >= 0
                                                         : f.command_zero_s >= 0 && f.detected_s >= 0;
      return f.restarted_s >= 0 && stop_measured;
    });
    if (fault == "twin") f.commands_end_s = last_command_at - kill_at;
    std::printf(
        "{\"fault\":\"%s\",\"pid\":%d,\"new_pid\":%d,\"detected_s\":%.3f,\"detected_by\":\"%s\",\"command_zero_s\":%.3f,"
        "\"arm_rest_s\":%.3f,\"commands_end_s\":%.3f,\"restarted_s\":%.3f,\"max_cmd_speed_after\":%.3f,"
        "\"moved_while_stopped\":%d,\"stop_time_assumed_s\":%.3f}\n",
        f.fault.c_str(), f.pid, f.new_pid, f.detected_s, f.detected_by.c_str(), f.command_zero_s, f.arm_rest_s,
        f.commands_end_s, f.restarted_s, f.max_cmd_speed_after, f.moved_while_stopped, f.stop_time_assumed_s);
    std::fflush(stdout);
    if (!back) {
      std::fprintf(stderr, "probe: %s: not measured within 30 s (restarted %.3f, detected %.3f, zero %.3f, rest %.3f)\n",
                   fault.c_str(), f.restarted_s, f.detected_s, f.command_zero_s, f.arm_rest_s);
      ok = false;
      break;
    }
    current = nullptr;
    spin_until(settle, [] { return false; });
  }
  return ok ? 0 : 1;
}

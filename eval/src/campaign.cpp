// heed eval paper | safety | mirror: the campaigns, their runner and the command line
// (eval.hpp says what each is; report.cpp writes the reports).
#include "files.hpp"
#include "heed/eval/campaign.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "heed/eval/junit.hpp"
#include "heed/eval/mcap_trial_recorder.hpp"
#include "heed/eval/mirror_campaign.hpp"
#include "heed/eval/trace_recorder.hpp"
#include "heed/core/inproc_system.hpp"
#include "heed/eval/inproc_run.hpp"
#include "heed/eval/run_observer.hpp"

#include "heed/perception/costmaps.hpp"
#include "heed/twin/participants.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::eval {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// Ctrl-C in a campaign: the runs under way end (each child stops its run and writes
// its result), no new run starts, and the report covers what ran.
volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string mode_of(const TrialJob& job) { return job.fixed_rate ? "fixed" : "adaptive"; }

// --- the child: one run --------------------------------------------------------

[[noreturn]] void run_child(const TrialJob& job, const RunnerOptions& o, const TrialOutcome& paths) {
  // The event log of the run goes to its log file.
  const int log = ::open(paths.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (log >= 0) {
    ::dup2(log, STDERR_FILENO);
    ::close(log);
  }
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) {
    ::dup2(null, STDOUT_FILENO);
    ::close(null);
  }
  ::alarm(static_cast<unsigned>(std::max(1.0, o.trial_timeout_s)));  // a hung run ends as SIGALRM
  InprocRunOptions in;
  in.scenario = job.scenario_path.string();
  in.config = o.config;
  for (const auto& s : job.sets)
    if (auto set = in.config.set(s); !set) {
      std::fprintf(stderr, "heed eval: --set %s: %s\n", s.c_str(), set.message().c_str());
      std::_Exit(3);
    }
  if (job.fixed_rate) (void)in.config.set("attention.fixed_rate=true");
  in.seed = job.seed;
  in.until_done = true;
  in.print_events = true;
  std::string result;
  in.result_json = &result;
  // The recorder must outlive the system's transports; the child leaves through
  // _Exit, so it is never destroyed (its rows are written first).
  TraceRecorder* recorder = nullptr;
  McapTrialRecorder* mcap = nullptr;
  std::string mcap_error;
  in.attach = [&](InprocSystem& system, RunObserver&, const config::Config&) {
    auto& t = system.make_transport("trace");
    recorder = new TraceRecorder(t);
    system.add_node(*recorder, t);
    if (!paths.mcap.empty()) {
      auto& m = system.make_transport("mcap");
      McapTrialOptions mo;
      mo.max_rate_hz = o.mcap_rate_hz;
      mcap = new McapTrialRecorder(m, mo);
      if (auto s = mcap->open(paths.mcap); !s) mcap_error = s.message();
      system.add_node(*mcap, m);
    }
  };
  const auto start = std::chrono::steady_clock::now();
  const int rc = run_inproc(in);
  if (mcap != nullptr && mcap_error.empty())
    if (auto s = mcap->close(); !s) mcap_error = s.message();
  const double wall = seconds_since(start);
  if (result.empty()) std::_Exit(rc == 0 ? 4 : rc);
  json out;
  try {
    out = json::parse(result);
  } catch (const json::exception&) {
    std::_Exit(5);
  }
  out["wall_s"] = wall;
  out["trace_rows"] = recorder != nullptr ? recorder->rows().size() : 0;
  if (mcap != nullptr) {
    out["mcap_messages"] = mcap_error.empty() ? mcap->messages() : 0;
    if (!mcap_error.empty()) out["mcap_error"] = mcap_error;
  }
  {
    std::ofstream f(paths.run_json);
    f << out.dump(1) << "\n";
    if (!f) std::_Exit(6);
  }
  if (recorder != nullptr)
    if (auto s = recorder->write_csv(paths.trace_csv.string()); !s) {
      std::fprintf(stderr, "heed eval: %s\n", s.message().c_str());
      std::_Exit(7);
    }
  std::fflush(stderr);
  std::_Exit(0);
}

// --- the progress bar ----------------------------------------------------------

class Progress {
 public:
  Progress(bool on, std::string label, std::size_t done_before, std::size_t total)
      : on_(on), tty_(::isatty(STDERR_FILENO) != 0), label_(std::move(label)), done_(done_before), total_(total),
        start_(std::chrono::steady_clock::now()) {}
  void finished(const TrialOutcome& o) {
    ++done_;
    if (!o.success) ++failed_;
    if (!on_) return;
    const double elapsed = seconds_since(start_);
    const double per = elapsed / static_cast<double>(std::max<std::size_t>(1, done_ - before_));
    const double eta = per * static_cast<double>(total_ - done_);
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * static_cast<double>(done_) / static_cast<double>(std::max<std::size_t>(1, total_)));
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    if (tty_)
      std::fprintf(stderr, "\r%s [%s] %zu/%zu  %zu failed  %s %-9s %s  eta %3.0f s ", label_.c_str(), bar.c_str(), done_,
                   total_, failed_, o.job.name.c_str(), mode_of(o.job).c_str(), o.success ? "ok  " : "FAIL", eta);
    else
      std::fprintf(stderr, "%s [%s] %zu/%zu %s %s %s (%.1f s simulated in %.1f s)%s%s\n", label_.c_str(), bar.c_str(),
                   done_, total_, o.job.name.c_str(), mode_of(o.job).c_str(), o.success ? "ok" : "FAIL", o.sim_s,
                   o.wall_s, o.success ? "" : ": ", o.failure.c_str());
    std::fflush(stderr);
  }
  ~Progress() {
    if (on_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool on_, tty_;
  std::string label_;
  std::size_t done_, total_, failed_ = 0, before_ = done_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

// --- reading a result ----------------------------------------------------------

void read_outcome(TrialOutcome& o) {
  std::ifstream f(o.run_json);
  json r;
  try {
    f >> r;
  } catch (const json::exception& e) {
    o.ran = false;
    if (o.crash.empty()) o.crash = "no result (" + std::string(e.what()) + ")";
    o.failure = o.crash;
    return;
  }
  o.ran = true;
  o.sim_s = r.value("duration_s", 0.0);
  o.wall_s = r.value("wall_s", 0.0);
  o.ticks = r.value("ticks", std::int64_t{0});
  if (r.contains("activations"))
    for (int b = 0; b < msg::kBehaviourCount; ++b)
      o.activations[static_cast<std::size_t>(b)] =
          r["activations"].value(std::string(msg::behaviour_name(static_cast<msg::BehaviourId>(b))), std::int64_t{0});
  if (r.contains("min_separation_m") && r["min_separation_m"].is_number()) o.min_separation_m = r["min_separation_m"].get<double>();
  o.contacts = r.value("pfl_violations", r.value("contacts", std::int64_t{0}));
  if (r.contains("contacts_pfl") && r["contacts_pfl"].is_array())
    for (const auto& c : r["contacts_pfl"]) {
      TrialOutcome::PflContact p;
      p.human = c.value("human", "");
      p.segment = c.value("segment", "");
      p.region = c.value("region", "");
      p.by = c.value("object", "").empty() ? c.value("robot_link", "") : c.value("object", "");
      p.kind = c.value("kind", "");
      p.began_s = c.value("began_s", 0.0);
      p.relative_speed_mps = c.value("relative_speed_mps", 0.0);
      const auto number_or_inf = [&](const char* key) {
        return c.contains(key) && c[key].is_number() ? c[key].get<double>() : std::numeric_limits<double>::infinity();
      };
      p.robot_mass_kg = number_or_inf("robot_mass_kg");
      p.energy_j = c.value("energy_j", 0.0);
      p.permissible_energy_j = c.value("permissible_energy_j", 0.0);
      p.ratio = number_or_inf("ratio");
      p.permitted = c.value("permitted", true);
      o.pfl_contacts.push_back(std::move(p));
    }
  o.touches_at_rest = r.value("touches_at_rest", std::int64_t{0});
  o.mcap_messages = r.value("mcap_messages", std::int64_t{0});
  o.task_switches = r.value("task_switches", std::int64_t{0});
  if (r.contains("tasks_completed")) o.tasks_completed = r["tasks_completed"].get<std::vector<std::string>>();
  if (r.contains("safety") && r["safety"].is_object()) {
    const auto& s = r["safety"];
    o.safety_checked = true;
    o.safety_ok = s.value("ok", true);
    o.stop_demands = s.value("stop_demands", std::int64_t{0});
    o.protective_stop_events = s.value("protective_stop_events", std::int64_t{0});
    if (s.contains("min_true_separation_free_m") && s["min_true_separation_free_m"].is_number())
      o.min_separation_free_m = s["min_true_separation_free_m"].get<double>();
  }
  const bool run_ok = r.value("success", false);
  std::string why = r.contains("failure") && r["failure"].is_string() ? r["failure"].get<std::string>() : "";

  // The measured phase: all its segments together.
  PhaseMeasure& p = o.phase;
  double first = -1, last_end = 0;
  if (!o.job.phase.empty() && r.contains("phases"))
    for (const auto& seg : r["phases"]) {
      if (seg.value("task", "") != o.job.phase) continue;
      const auto ticks = seg.value("ticks", std::int64_t{0});
      if (ticks <= 0) continue;
      p.entered = true;
      p.ticks += ticks;
      const double t = static_cast<double>(ticks);
      p.dominant_activations += seg.value("activation_rate_dominant", 0.0) * t;
      p.avoid_activations += seg.value("activation_rate_avoid", 0.0) * t;
      p.attenuation += seg.value("velocity_attenuation", 0.0) * t;
      const double start = seg.value("start_s", 0.0);
      if (first < 0) first = start;
      last_end = std::max(last_end, start + seg.value("duration_s", 0.0));
    }
  if (p.ticks > 0) {
    const double t = static_cast<double>(p.ticks);
    p.dominant_rate = p.dominant_activations / t;
    p.avoid_rate = p.avoid_activations / t;
    p.attenuation /= t;
    p.time_s = last_end - first;
  }
  p.completed = std::find(o.tasks_completed.begin(), o.tasks_completed.end(), o.job.phase) != o.tasks_completed.end();
  // A handover phase completes only with the twin's handover: the controller's GIVE
  // (RECEIVE) ends when its gripper opens (closes), which an object dropped (or a
  // grasp of nothing) would also end.
  if (p.completed && (o.job.phase == "give" || o.job.phase == "receive")) {
    bool handed = false;
    if (r.contains("events") && r["events"].is_array())
      for (const auto& e : r["events"]) {
        if (e.value("kind", "") != "handover" || e.value("source", "") != "twin") continue;
        const std::string detail = e.value("detail", "");  // twin/src/simulation.cpp's handover events
        if (o.job.phase == "give" ? detail.starts_with("robot gave ") : detail.ends_with(" to the robot")) handed = true;
      }
    if (!handed) {
      p.completed = false;
      if (why.empty()) why = o.job.phase + " done by the controller, but no handover in the twin";
    }
  }
  o.success = run_ok && (o.job.phase.empty() || p.completed) && o.contacts == 0;
  if (!o.success) {
    if (why.empty() && !o.job.phase.empty() && !p.completed)
      why = p.entered ? o.job.phase + " selected but not completed" : o.job.phase + " never selected";
    if (why.empty() && o.contacts > 0) why = std::to_string(o.contacts) + " contact(s)";
    if (why.empty()) why = "failed";
    // A person who gave up waiting and walked out (participants.cpp: patience) before
    // the phase completed: said first, and counted apart in the reports.
    if (!o.job.phase.empty() && !p.completed && r.contains("humans_left") && !r["humans_left"].empty()) {
      const auto& left = r["humans_left"][0];
      o.person_left = true;
      char at[32];
      std::snprintf(at, sizeof at, "%.1f", left.value("t_s", 0.0));
      why = left.value("id", std::string("a person")) + " left at " + at + " s; " + why;
    }
    o.failure = why;
  }
}

// --- the runner ------------------------------------------------------------------

std::vector<TrialOutcome> run_trials(const std::vector<TrialJob>& jobs, const RunnerOptions& o) {
  for (const char* dir : {"runs", "traces", "logs"}) fs::create_directories(o.out / dir);
  const bool mcap = o.mcap;
  if (mcap) fs::create_directories(o.out / "mcap");
  std::vector<TrialOutcome> outcomes(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    auto& out = outcomes[i];
    out.job = jobs[i];
    const std::string stem = jobs[i].name + "." + mode_of(jobs[i]);
    out.run_json = o.out / "runs" / (stem + ".json");
    out.trace_csv = o.out / "traces" / (stem + ".csv");
    out.log = o.out / "logs" / (stem + ".log");
    if (mcap) out.mcap = o.out / "mcap" / (stem + ".mcap");
    std::error_code ec;
    fs::remove(out.run_json, ec);
    if (mcap) fs::remove(out.mcap, ec);
  }
  Progress progress(o.progress, o.label, o.done_before, o.total > 0 ? o.total : jobs.size() + o.done_before);
  std::map<pid_t, std::size_t> running;
  std::map<pid_t, std::chrono::steady_clock::time_point> started;
  std::size_t next = 0;
  const int jobs_at_once = std::max(1, o.jobs);
  std::fflush(nullptr);
  struct sigaction action {}, previous_int {}, previous_term {};
  action.sa_handler = on_interrupt;  // no SA_RESTART: waitpid returns on Ctrl-C
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, &previous_int);
  ::sigaction(SIGTERM, &action, &previous_term);
  while ((next < jobs.size() && !g_interrupted) || !running.empty()) {
    while (next < jobs.size() && !g_interrupted && static_cast<int>(running.size()) < jobs_at_once) {
      const pid_t pid = ::fork();
      if (pid == 0) run_child(jobs[next], o, outcomes[next]);
      if (pid < 0) {
        outcomes[next].crash = std::string("fork: ") + std::strerror(errno);
        outcomes[next].failure = outcomes[next].crash;
        progress.finished(outcomes[next]);
        ++next;
        continue;
      }
      running[pid] = next;
      started[pid] = std::chrono::steady_clock::now();
      ++next;
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;  // no children left (should not happen while `running` is not empty)
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    auto& out = outcomes[it->second];
    const double wall = seconds_since(started[pid]);
    running.erase(it);
    started.erase(pid);
    if (WIFSIGNALED(status))
      out.crash = WTERMSIG(status) == SIGALRM ? "timed out after " + std::to_string(static_cast<int>(wall)) + " s wall"
                                               : std::string("crashed: ") + strsignal(WTERMSIG(status));
    else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
      out.crash = "run exited with code " + std::to_string(WEXITSTATUS(status)) + " (see " + out.log.string() + ")";
    read_outcome(out);
    if (!out.crash.empty()) {
      out.success = false;
      out.failure = out.crash;
    }
    if (!out.mcap.empty() && out.success && o.mcap_failed_only) {
      std::error_code ec;
      fs::remove(out.mcap, ec);
      out.mcap.clear();
    }
    progress.finished(out);
  }
  ::sigaction(SIGINT, &previous_int, nullptr);
  ::sigaction(SIGTERM, &previous_term, nullptr);
  if (g_interrupted) {
    std::fprintf(stderr, "\nheed eval: interrupted; %zu of %zu runs started\n", next, jobs.size());
    for (std::size_t i = next; i < outcomes.size(); ++i) outcomes[i].failure = outcomes[i].crash = "not run (interrupted)";
  }
  return outcomes;
}

namespace {
twin::TrialPhase phase_of(const std::string& name) {
  for (const auto p : twin::kTrialPhases)
    if (twin::to_string(p) == name) return p;
  return twin::TrialPhase::Pick;
}

}  // namespace

Result<std::vector<TrialJob>> paper_jobs(int participants, int trials, const std::vector<std::string>& phases,
                                         std::uint64_t seed, bool baseline, const fs::path& out) {
  fs::create_directories(out / "scenarios");
  const auto& people = twin::paper_participants();
  std::vector<TrialJob> all;
  for (int p = 0; p < std::min<int>(participants, static_cast<int>(people.size())); ++p)
    for (const auto& phase : phases)
      for (int trial = 1; trial <= trials; ++trial) {
        auto doc = twin::participant_scenario(people[static_cast<std::size_t>(p)], phase_of(phase), trial, seed);
        if (!doc.ok()) return Error{"generated scenario " + doc.name + " is invalid: " + doc.scenario.message()};
        TrialJob job;
        job.name = doc.name;
        job.participant = people[static_cast<std::size_t>(p)].id;
        job.phase = phase;
        job.trial = trial;
        job.seed = static_cast<long>(doc.scenario->seed);
        job.scenario_path = fs::absolute(out / "scenarios" / (doc.name + ".json"));
        // The paper's experiment has one person: Eq. 13's visibility stop is theirs
        // wherever they stand (SPEC §3 keeps that rule for reproducing it).
        job.sets.push_back("attention.avoid.stop_for_everyone=true");
        if (auto s = write_text(job.scenario_path, doc.json + "\n"); !s) return s;
        // The two modes side by side, so that a short or interrupted campaign pairs them.
        all.push_back(job);
        if (baseline) {
          job.fixed_rate = true;
          all.push_back(job);
        }
      }
  return all;
}

namespace {
// The reach grids are built once here if they are missing or stale, so that the runs
// (several at a time) only load them.
Status prepare_costmaps(const config::Config& config) {
  auto maps = perception::Costmaps::load(config, {});
  if (!maps.costmaps) return Error{"costmaps: " + maps.message};
  return {};
}
}  // namespace

namespace {

// --- shards ------------------------------------------------------------------------
//
// A shard runs the jobs i of the campaign's list with i % shards == shard - 1 (so that
// each shard gets every family alike) and writes DIR/shard.json: the campaign's
// identity (what must agree between shards), its place, and each of its jobs with the
// index in the whole list, everything the runner knew about the run beside its record
// (runs/*.json): the crash text and the MCAP log kept.

json job_json(const TrialOutcome& o, std::size_t index) {
  return json{{"index", index},
              {"name", o.job.name},
              {"participant", o.job.participant},
              {"phase", o.job.phase},
              {"trial", o.job.trial},
              {"seed", o.job.seed},
              {"scenario", o.job.scenario_path.string()},
              {"fixed_rate", o.job.fixed_rate},
              {"sets", o.job.sets},
              {"crash", o.crash},
              {"run", o.run_json.filename().string()},
              {"mcap", o.mcap.empty() ? std::string() : o.mcap.filename().string()}};
}

Status write_manifest(const fs::path& out, const json& identity, const CampaignOptions& a, std::size_t total,
                      const std::vector<std::size_t>& index, const std::vector<TrialOutcome>& outcomes, double wall_s) {
  json jobs = json::array();
  for (std::size_t i = 0; i < outcomes.size(); ++i) jobs.push_back(job_json(outcomes[i], index[i]));
  const json m{{"identity", identity}, {"shard", a.shard},     {"shards", a.shards}, {"total_jobs", total},
               {"jobs_at_once", a.jobs}, {"command", a.command}, {"wall_s", wall_s}, {"jobs", jobs}};
  return write_text(out / "shard.json", m.dump(1) + "\n");
}

// This shard's part of `all`, and the jobs' indexes in it.
std::vector<TrialJob> shard_part(const std::vector<TrialJob>& all, const CampaignOptions& a,
                                 std::vector<std::size_t>& index) {
  std::vector<TrialJob> part;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(a.shards)) == a.shard - 1) {
      part.push_back(all[i]);
      index.push_back(i);
    }
  return part;
}

json paper_identity(const CampaignOptions& a) {
  return json{{"campaign", "paper"}, {"seed", a.seed},         {"participants", a.participants},
              {"trials", a.trials},  {"phases", a.phases},     {"baseline", a.baseline}};
}
json safety_identity(const CampaignOptions& a) {
  return json{{"campaign", "safety"}, {"seed", a.seed}, {"seeds", a.seeds}};
}

std::string mode_stem(const TrialOutcome& o) { return o.job.name + "." + mode_of(o.job); }

}  // namespace

std::vector<JUnitCase> junit_cases(const std::string& campaign, const std::vector<TrialOutcome>& outcomes) {
  std::vector<JUnitCase> cases;
  for (const auto& o : outcomes) {
    JUnitCase c;
    c.classname = campaign + "." + o.job.participant + (campaign == "paper" ? "." + o.job.phase : std::string());
    c.name = mode_stem(o) + " seed " + std::to_string(o.job.seed);
    c.time_s = o.wall_s;
    if (!o.success) {
      c.failure = o.failure.empty() ? std::string("failed") : o.failure;
      c.error = !o.crash.empty() || !o.ran;
      c.failure_type = c.error ? "crash" : o.contacts > 0 ? "contact" : "failure";
    }
    c.system_out = "replay: " + replay_command(o) + "\n";
    if (!o.mcap.empty()) c.system_out += "mcap: " + fs::absolute(o.mcap).string() + "\n";
    c.system_out += "log: " + fs::absolute(o.log).string() + "\n";
    cases.push_back(std::move(c));
  }
  return cases;
}

Status parse_shard(const std::string& text, int& shard, int& shards) {
  const auto slash = text.find('/');
  auto whole = [](const std::string& s, long& v) {
    char* end = nullptr;
    v = std::strtol(s.c_str(), &end, 10);
    return !s.empty() && end != s.c_str() && *end == '\0';
  };
  long k = 0, n = 0;
  if (slash == std::string::npos || !whole(text.substr(0, slash), k) || !whole(text.substr(slash + 1), n))
    return Error{"--shard '" + text + "': expected K/N, e.g. 2/8"};
  if (n < 1 || n > 100000) return Error{"--shard '" + text + "': N must be in [1, 100000]"};
  if (k < 1 || k > n) return Error{"--shard '" + text + "': K must be in [1, " + std::to_string(n) + "]"};
  shard = static_cast<int>(k);
  shards = static_cast<int>(n);
  return {};
}

namespace {

// The report of a paper campaign from its outcomes (a single run or merged shards),
// the JUnit file, the summary line; the exit code.
int finish_paper(const fs::path& out, const CampaignOptions& a, std::vector<TrialOutcome> outcomes, double wall_s,
                 const char* who) {
  PaperCampaign c;
  c.participants = a.participants;
  c.trials = a.trials;
  c.seed = a.seed;
  c.phases = a.phases;
  c.wall_s = wall_s;
  c.jobs = a.jobs;
  c.command = a.command;
  if (!a.junit.empty())
    if (auto s = write_junit(a.junit, "heed eval paper", junit_cases("paper", outcomes), wall_s); !s) {
      std::fprintf(stderr, "%s: --junit: %s\n", who, s.message().c_str());
      return 1;
    }
  for (auto& o : outcomes) (o.job.fixed_rate ? c.fixed : c.adaptive).push_back(std::move(o));
  if (auto s = write_paper_report(out, c); !s) {
    std::fprintf(stderr, "%s: %s\n", who, s.message().c_str());
    return 1;
  }
  std::size_t failed = 0;
  std::int64_t contacts = 0, touches = 0;
  const std::size_t runs = c.adaptive.size() + c.fixed.size();
  for (const auto& o : c.adaptive) {
    failed += o.success ? 0 : 1;
    contacts += o.contacts;
    touches += o.touches_at_rest;
  }
  std::fprintf(stderr,
               "%s: %zu runs in %.1f s (%.1f runs/min); attentional failures %zu/%zu, contacts %lld, "
               "touches at rest %lld; report %s\n",
               who, runs, c.wall_s, 60.0 * static_cast<double>(runs) / std::max(1e-9, c.wall_s), failed,
               c.adaptive.size(), static_cast<long long>(contacts), static_cast<long long>(touches),
               (out / "report.md").c_str());
  return g_interrupted ? 130 : 0;
}

int finish_safety(const fs::path& out, const CampaignOptions& a, std::vector<TrialOutcome> outcomes, double wall_s,
                  const char* who) {
  SafetyCampaign c;
  if (!a.junit.empty())
    if (auto s = write_junit(a.junit, "heed eval safety", junit_cases("safety", outcomes), wall_s); !s) {
      std::fprintf(stderr, "%s: --junit: %s\n", who, s.message().c_str());
      return 1;
    }
  c.runs = std::move(outcomes);
  c.wall_s = wall_s;
  c.seeds = a.seeds;
  c.seed = a.seed;
  c.jobs = a.jobs;
  c.command = a.command;
  if (auto s = write_safety_report(out, c); !s) {
    std::fprintf(stderr, "%s: %s\n", who, s.message().c_str());
    return 1;
  }
  std::int64_t contacts = 0, touches = 0;
  for (const auto& r : c.runs) {
    contacts += r.contacts;
    touches += r.touches_at_rest;
  }
  std::fprintf(stderr, "%s: %zu runs in %.1f s, %lld contact(s), %lld touch(es) at rest; report %s\n", who,
               c.runs.size(), c.wall_s, static_cast<long long>(contacts), static_cast<long long>(touches),
               (out / "report.md").c_str());
  if (g_interrupted) return 130;
  return contacts == 0 ? 0 : 1;
}

// The runner's options of a campaign; `default_mcap` is the --mcap mode when none was
// given (all, failed or none).
RunnerOptions runner_options(const CampaignOptions& a, const config::Config& config, const char* label,
                             const std::string& default_mcap) {
  RunnerOptions ro;
  ro.out = a.out;
  ro.config = config;
  ro.jobs = a.jobs;
  ro.progress = !a.quiet;
  ro.trial_timeout_s = a.timeout_s;
  ro.label = label;
  const std::string& mcap = a.mcap.empty() ? default_mcap : a.mcap;
  ro.mcap = mcap != "none";
  ro.mcap_failed_only = mcap == "failed";
  ro.mcap_rate_hz = a.mcap_rate_hz;
  return ro;
}

// Runs this shard's part of `all`, writes shard.json; the outcomes.
Result<std::vector<TrialOutcome>> run_shard(const std::vector<TrialJob>& all, const CampaignOptions& a,
                                            const RunnerOptions& ro, const json& identity, double& wall_s) {
  std::vector<std::size_t> index;
  const auto part = shard_part(all, a, index);
  const auto start = std::chrono::steady_clock::now();
  auto outcomes = run_trials(part, ro);
  wall_s = seconds_since(start);
  std::vector<std::size_t> kept;
  std::vector<TrialOutcome> ran;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (outcomes[i].crash != "not run (interrupted)") {
      kept.push_back(index[i]);
      ran.push_back(std::move(outcomes[i]));
    }
  if (auto s = write_manifest(ro.out, identity, a, all.size(), kept, ran, wall_s); !s) return s;
  return ran;
}

}  // namespace

namespace {
// The safety sweep's job list: the same for every shard of a campaign (jobs i with
// i % shards == shard - 1 are this shard's, shard_part).
Result<std::vector<TrialJob>> safety_jobs(const CampaignOptions& a, const fs::path& out) {
  fs::create_directories(out / "scenarios");
  const auto starters = twin::list_scenarios();
  const auto& people = twin::paper_participants();
  std::mt19937_64 rng(a.seed * 0x9E3779B97F4A7C15ull + 17);
  std::vector<TrialJob> jobs;
  // Families: each starter scenario (timeline jittered by the seed) and each phase of
  // the participants' trials, in turn.
  std::vector<std::string> families;
  for (const auto& s : starters) families.push_back(s);
  for (const auto p : twin::kTrialPhases) families.push_back("participant-" + std::string(twin::to_string(p)));
  for (int k = 0; k < a.seeds; ++k) {
    TrialJob job;
    const std::string family = families[static_cast<std::size_t>(k) % families.size()];
    job.participant = family;
    job.trial = k + 1;
    const long seed = static_cast<long>(rng() & 0x7FFFFFFF);
    job.seed = seed;
    if (family.rfind("participant-", 0) == 0) {
      const auto phase = phase_of(family.substr(12));
      const auto& who = people[static_cast<std::size_t>(rng() % people.size())];
      auto doc = twin::participant_scenario(who, phase, k + 1, static_cast<std::uint64_t>(seed));
      if (!doc.ok()) return Error{"generated scenario " + doc.name + " is invalid: " + doc.scenario.message()};
      job.name = "s" + std::to_string(k + 1) + "-" + doc.name;
      job.phase = std::string(twin::to_string(phase));
      job.scenario_path = fs::absolute(out / "scenarios" / (job.name + ".json"));
      // Every shard draws the whole list (the seeds follow one another) but writes
      // only the scenarios of its own runs.
      const bool mine = k % a.shards == a.shard - 1;
      if (mine)
        if (auto s = write_text(job.scenario_path, doc.json + "\n"); !s) return s;
    } else {
      auto loaded = twin::load_scenario(family);
      if (!loaded.ok()) return Error{loaded.message()};
      job.name = "s" + std::to_string(k + 1) + "-" + family;
      job.scenario_path = loaded->file;
      // Timing and speed variation of the scripted humans, from the run's seed.
      job.sets = {"twin.human.timing_jitter_s=1.0", "twin.human.speed_jitter=0.25"};
    }
    jobs.push_back(job);
  }
  return jobs;
}
}  // namespace

namespace {
using Finish = int (*)(const fs::path& out, const CampaignOptions& a, std::vector<TrialOutcome> outcomes,
                       double wall_s, const char* who);

// The course of a campaign: the reach grids, the job list, this shard's runs and its
// manifest, then `finish` (the report); the exit code.
int run_campaign(const CampaignOptions& a, const config::Config& config, const char* who,
                 const std::string& default_mcap, const json& identity,
                 const std::function<Result<std::vector<TrialJob>>()>& make_jobs, Finish finish) {
  auto fail = [](const std::string& why) {
    std::fprintf(stderr, "heed eval: %s\n", why.c_str());
    return 1;
  };
  if (auto s = prepare_costmaps(config); !s) return fail(s.message());
  const auto jobs = make_jobs();
  if (!jobs) return fail(jobs.message());
  const RunnerOptions ro = runner_options(a, config, who, default_mcap);
  double wall = 0;
  auto outcomes = run_shard(*jobs, a, ro, identity, wall);
  if (!outcomes) return fail(outcomes.message());
  return finish(a.out, a, std::move(*outcomes), wall, who);
}
}  // namespace

int run_paper_campaign(const CampaignOptions& a, const config::Config& config) {
  return run_campaign(
      a, config, "heed eval paper", "all", paper_identity(a),
      [&a] { return paper_jobs(a.participants, a.trials, a.phases, a.seed, a.baseline, a.out); }, finish_paper);
}

int run_safety_campaign(const CampaignOptions& a, const config::Config& config) {
  return run_campaign(a, config, "heed eval safety", "failed", safety_identity(a), [&a] { return safety_jobs(a, a.out); },
                      finish_safety);
}

// --- heed eval merge ---------------------------------------------------------------

int run_merge(const std::vector<std::string>& dirs, const std::string& out_dir, const std::string& junit) {
  constexpr const char* who = "heed eval merge";
  auto refuse = [&](const std::string& why) {
    std::fprintf(stderr, "%s: %s\n", who, why.c_str());
    return 2;
  };
  if (dirs.empty()) return refuse("which shard directories? heed eval merge DIR... [--out DIR]");
  const fs::path out = out_dir;
  json identity;
  int shards = 0;
  std::size_t total = 0;
  double wall = 0;
  int jobs_at_once = 0;
  std::map<int, std::string> seen;           // shard → its directory
  std::map<std::size_t, TrialOutcome> runs;  // job index → outcome
  std::error_code ec;
  for (const auto& d : dirs) {
    const fs::path dir = d;
    const fs::path file = dir / "shard.json";
    std::ifstream f(file);
    if (!f) return refuse(file.string() + ": cannot read (not the --out directory of a heed eval campaign?)");
    json m;
    try {
      f >> m;
      if (!m.contains("identity") || !m["identity"].is_object() || !m["jobs"].is_array())
        return refuse(file.string() + ": not a shard manifest (no identity or jobs)");
      if (identity.is_null()) {
        identity = m["identity"];
        shards = m.at("shards").get<int>();
        total = m.at("total_jobs").get<std::size_t>();
      } else if (m["identity"] != identity) {
        return refuse(file.string() + " is of another campaign: " + m["identity"].dump() + ", not " + identity.dump());
      } else if (m.at("shards").get<int>() != shards || m.at("total_jobs").get<std::size_t>() != total) {
        return refuse(file.string() + ": split in " + std::to_string(m.at("shards").get<int>()) + " shards of " +
                      std::to_string(m.at("total_jobs").get<std::size_t>()) + " jobs, the first in " +
                      std::to_string(shards) + " of " + std::to_string(total));
      }
      const int k = m.at("shard").get<int>();
      if (const auto it = seen.find(k); it != seen.end())
        return refuse("shard " + std::to_string(k) + "/" + std::to_string(shards) + " given twice: " + it->second +
                      " and " + d);
      seen[k] = d;
      // The shards ran side by side: the campaign took as long as its longest shard.
      wall = std::max(wall, m.value("wall_s", 0.0));
      jobs_at_once = std::max(jobs_at_once, m.value("jobs_at_once", 1));
      for (const auto& j : m["jobs"]) {
        TrialOutcome o;
        const auto index = j.at("index").get<std::size_t>();
        if (index >= total || static_cast<int>(index % static_cast<std::size_t>(shards)) != k - 1)
          return refuse(file.string() + ": job " + std::to_string(index) + " does not belong to shard " +
                        std::to_string(k) + "/" + std::to_string(shards));
        o.job.name = j.at("name").get<std::string>();
        o.job.participant = j.at("participant").get<std::string>();
        o.job.phase = j.at("phase").get<std::string>();
        o.job.trial = j.at("trial").get<int>();
        o.job.seed = j.at("seed").get<long>();
        o.job.scenario_path = j.at("scenario").get<std::string>();
        o.job.fixed_rate = j.at("fixed_rate").get<bool>();
        o.job.sets = j.at("sets").get<std::vector<std::string>>();
        o.crash = j.at("crash").get<std::string>();
        const std::string stem = o.job.name + "." + mode_of(o.job);
        o.run_json = dir / "runs" / j.at("run").get<std::string>();
        o.trace_csv = dir / "traces" / (stem + ".csv");
        o.log = dir / "logs" / (stem + ".log");
        // The merged report names its own copies of the generated scenarios and MCAP logs.
        if (fs::weakly_canonical(o.job.scenario_path.parent_path(), ec) == fs::weakly_canonical(dir / "scenarios", ec)) {
          const auto copy = fs::absolute(out / "scenarios" / o.job.scenario_path.filename());
          fs::create_directories(copy.parent_path());
          fs::copy_file(o.job.scenario_path, copy, fs::copy_options::overwrite_existing, ec);
          if (ec) return refuse("cannot copy " + o.job.scenario_path.string() + ": " + ec.message());
          o.job.scenario_path = copy;
        }
        if (const auto mcap = j.at("mcap").get<std::string>(); !mcap.empty()) {
          o.mcap = out / "mcap" / mcap;
          fs::create_directories(out / "mcap");
          fs::copy_file(dir / "mcap" / mcap, o.mcap, fs::copy_options::overwrite_existing, ec);
          if (ec) return refuse("cannot copy " + (dir / "mcap" / mcap).string() + ": " + ec.message());
        }
        read_outcome(o);
        if (!o.crash.empty()) {
          o.success = false;
          o.failure = o.crash;
        }
        if (!runs.emplace(index, std::move(o)).second)
          return refuse("job " + std::to_string(index) + " is in two shards");
      }
    } catch (const json::exception& e) {
      return refuse(file.string() + ": " + e.what());
    }
  }
  std::string missing;
  for (int k = 1; k <= shards; ++k)
    if (!seen.contains(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k) + "/" + std::to_string(shards);
  if (!missing.empty()) return refuse("shard(s) " + missing + " missing");
  if (runs.size() != total)
    std::fprintf(stderr, "%s: %zu of the campaign's %zu runs are in the shards (the others were interrupted)\n", who,
                 runs.size(), total);
  std::vector<TrialOutcome> outcomes;
  for (auto& [index, o] : runs) outcomes.push_back(std::move(o));
  CampaignOptions a;
  a.seed = identity.at("seed").get<std::uint64_t>();
  a.jobs = jobs_at_once;
  a.junit = junit;
  a.command = "heed eval merge";
  for (const auto& d : dirs) a.command += " " + d;
  a.command += " --out " + out_dir;
  fs::create_directories(out);
  const std::string campaign = identity.at("campaign").get<std::string>();
  if (campaign == "paper") {
    a.participants = identity.at("participants").get<int>();
    a.trials = identity.at("trials").get<int>();
    a.phases = identity.at("phases").get<std::vector<std::string>>();
    a.baseline = identity.at("baseline").get<bool>();
    return finish_paper(out, a, std::move(outcomes), wall, who);
  }
  if (campaign == "safety") {
    a.seeds = identity.at("seeds").get<int>();
    return finish_safety(out, a, std::move(outcomes), wall, who);
  }
  return refuse("unknown campaign '" + campaign + "' in the shard manifests");
}

}  // namespace heed::eval

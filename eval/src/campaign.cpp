// heed eval paper | safety | mirror: the campaigns, their runner and the command line
// (eval.hpp says what each is; report.cpp writes the reports).
#include "files.hpp"
#include "heed/eval/campaign.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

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
    if (auto err = in.config.set(s)) {
      std::fprintf(stderr, "heed eval: --set %s: %s\n", s.c_str(), err->c_str());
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
      if (auto e = mcap->open(paths.mcap)) mcap_error = *e;
      system.add_node(*mcap, m);
    }
  };
  const auto start = std::chrono::steady_clock::now();
  const int rc = run_inproc(in);
  if (mcap != nullptr && mcap_error.empty())
    if (auto e = mcap->close()) mcap_error = *e;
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
  if (recorder != nullptr && !recorder->write_csv(paths.trace_csv.string())) std::_Exit(7);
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
  o.contacts = r.value("moving_contacts", r.value("contacts", std::int64_t{0}));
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

std::vector<TrialJob> paper_jobs(int participants, int trials, const std::vector<std::string>& phases,
                                 std::uint64_t seed, bool baseline, const fs::path& out, std::string& error) {
  fs::create_directories(out / "scenarios");
  const auto& people = twin::paper_participants();
  std::vector<TrialJob> all;
  for (int p = 0; p < std::min<int>(participants, static_cast<int>(people.size())); ++p)
    for (const auto& phase : phases)
      for (int trial = 1; trial <= trials; ++trial) {
        auto doc = twin::participant_scenario(people[static_cast<std::size_t>(p)], phase_of(phase), trial, seed);
        if (!doc.ok()) {
          error = "generated scenario " + doc.name + " is invalid: " + doc.scenario.error;
          return {};
        }
        TrialJob job;
        job.name = doc.name;
        job.participant = people[static_cast<std::size_t>(p)].id;
        job.phase = phase;
        job.trial = trial;
        job.seed = static_cast<long>(doc.scenario.scenario->seed);
        job.scenario_path = fs::absolute(out / "scenarios" / (doc.name + ".json"));
        if (!write_text(job.scenario_path, doc.json + "\n")) {
          error = "cannot write " + job.scenario_path.string();
          return {};
        }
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
std::optional<std::string> prepare_costmaps(const config::Config& config) {
  auto maps = perception::Costmaps::load(config, {});
  if (!maps.costmaps) return maps.message;
  return std::nullopt;
}
}  // namespace

int run_paper_campaign(const CampaignOptions& a, const config::Config& config) {
  if (auto err = prepare_costmaps(config)) {
    std::fprintf(stderr, "heed eval: costmaps: %s\n", err->c_str());
    return 1;
  }
  const fs::path out = a.out;
  std::string error;
  const auto all = paper_jobs(a.participants, a.trials, a.phases, a.seed, a.baseline, out, error);
  if (!error.empty()) {
    std::fprintf(stderr, "heed eval: %s\n", error.c_str());
    return 1;
  }
  RunnerOptions ro;
  ro.out = out;
  ro.config = config;
  ro.jobs = a.jobs;
  ro.progress = !a.quiet;
  ro.trial_timeout_s = a.timeout_s;
  ro.label = "heed eval paper";
  ro.mcap = a.mcap != "none";
  ro.mcap_failed_only = a.mcap == "failed";
  ro.mcap_rate_hz = a.mcap_rate_hz;
  const auto start = std::chrono::steady_clock::now();
  auto outcomes = run_trials(all, ro);
  std::erase_if(outcomes, [](const TrialOutcome& o) { return o.crash == "not run (interrupted)"; });
  PaperCampaign c;
  c.participants = a.participants;
  c.trials = a.trials;
  c.seed = a.seed;
  c.phases = a.phases;
  c.wall_s = seconds_since(start);
  c.jobs = a.jobs;
  c.command = a.command;
  for (auto& o : outcomes) (o.job.fixed_rate ? c.fixed : c.adaptive).push_back(std::move(o));
  const std::string err = write_paper_report(out, c);
  if (!err.empty()) {
    std::fprintf(stderr, "heed eval paper: %s\n", err.c_str());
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
               "heed eval paper: %zu runs in %.1f s (%.1f runs/min); attentional failures %zu/%zu, contacts %lld, "
               "touches at rest %lld; report %s\n",
               runs, c.wall_s, 60.0 * static_cast<double>(runs) / std::max(1e-9, c.wall_s), failed, c.adaptive.size(),
               static_cast<long long>(contacts), static_cast<long long>(touches), (out / "report.md").c_str());
  return g_interrupted ? 130 : 0;
}

int run_safety_campaign(const CampaignOptions& a, const config::Config& config) {
  if (auto err = prepare_costmaps(config)) {
    std::fprintf(stderr, "heed eval: costmaps: %s\n", err->c_str());
    return 1;
  }
  const fs::path out = a.out;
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
      if (!doc.ok()) {
        std::fprintf(stderr, "heed eval: generated scenario %s is invalid: %s\n", doc.name.c_str(),
                     doc.scenario.error.c_str());
        return 1;
      }
      job.name = "s" + std::to_string(k + 1) + "-" + doc.name;
      job.phase = std::string(twin::to_string(phase));
      job.scenario_path = fs::absolute(out / "scenarios" / (job.name + ".json"));
      if (!write_text(job.scenario_path, doc.json + "\n")) return 1;
    } else {
      auto loaded = twin::load_scenario(family);
      if (!loaded.ok()) {
        std::fprintf(stderr, "heed eval: %s\n", loaded.error.c_str());
        return 1;
      }
      job.name = "s" + std::to_string(k + 1) + "-" + family;
      job.scenario_path = loaded.scenario->file;
      // Timing and speed variation of the scripted humans, from the run's seed.
      job.sets = {"twin.human.timing_jitter_s=1.0", "twin.human.speed_jitter=0.25"};
    }
    jobs.push_back(job);
  }
  RunnerOptions ro;
  ro.out = out;
  ro.config = config;
  ro.jobs = a.jobs;
  ro.progress = !a.quiet;
  ro.trial_timeout_s = a.timeout_s;
  ro.label = "heed eval safety";
  ro.mcap = a.mcap != "none";
  ro.mcap_failed_only = a.mcap.empty() || a.mcap == "failed";
  ro.mcap_rate_hz = a.mcap_rate_hz;
  const auto start = std::chrono::steady_clock::now();
  SafetyCampaign c;
  c.runs = run_trials(jobs, ro);
  std::erase_if(c.runs, [](const TrialOutcome& o) { return o.crash == "not run (interrupted)"; });
  c.wall_s = seconds_since(start);
  c.seeds = a.seeds;
  c.seed = a.seed;
  c.jobs = a.jobs;
  c.command = a.command;
  const std::string err = write_safety_report(out, c);
  if (!err.empty()) {
    std::fprintf(stderr, "heed eval safety: %s\n", err.c_str());
    return 1;
  }
  std::int64_t contacts = 0, touches = 0;
  for (const auto& r : c.runs) {
    contacts += r.contacts;
    touches += r.touches_at_rest;
  }
  std::fprintf(stderr, "heed eval safety: %zu runs in %.1f s, %lld contact(s), %lld touch(es) at rest; report %s\n",
               c.runs.size(), c.wall_s, static_cast<long long>(contacts), static_cast<long long>(touches),
               (out / "report.md").c_str());
  if (g_interrupted) return 130;
  return contacts == 0 ? 0 : 1;
}

}  // namespace heed::eval

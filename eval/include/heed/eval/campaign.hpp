// heed eval: evaluation campaigns (ARCHITECTURE.md's command line).
//
//   heed eval paper  [--trials N] [--participants N] [--out DIR] ...
//       the paper's second experiment (§3.2.2) with simulated participants
//       (twin/participants.hpp): for each participant, phase and trial a scenario,
//       run in process in lock-step, in the attentional mode and again in the
//       fixed-rate baseline; writes the report directory (eval/src/report.cpp).
//   heed eval safety --seeds N [--out DIR]
//       randomised seeds over every scenario: contacts, separation, stops, success,
//       the seeds that failed.
//
// Runs execute in child processes (fork), `--jobs` at a time (default 2, the
// machine's cores): each child is one InprocSystem running eval/src/inproc_run.cpp's
// run_inproc, so a run is exactly `heed run FILE --inproc --lockstep --until-done`
// (replayable with that command and its seed), a crash or hang of one trial is a
// failed trial and not a failed campaign, and process-wide state (OMPL's seed) does
// not leak from one run into the next.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/config.hpp"
#include "heed/core/messages.hpp"
#include "heed/core/status.hpp"
#include "heed/eval/junit.hpp"

namespace heed::eval {

// One run of a campaign.
struct TrialJob {
  std::string name;         // unique in the campaign, e.g. "p1-pick-t1" (file stem)
  std::string participant;  // "p1".. (paper) or the scenario family (safety)
  std::string phase;        // the phase measured ("pick", ...); "" = the whole run
  int trial = 0;
  long seed = 0;            // the run's seed (--seed of heed run)
  std::filesystem::path scenario_path;
  bool fixed_rate = false;  // attention.fixed_rate (the baseline)
  std::vector<std::string> sets;  // more --set KEY=VALUE for this run
};

// The figures of the measured phase of one run (all its segments together).
struct PhaseMeasure {
  bool entered = false;       // the executive selected the task at least once
  bool completed = false;     // task_done for it
  std::int64_t ticks = 0;
  double dominant_rate = 0;   // activations of the dominant behaviour / ticks
  double avoid_rate = 0;
  double attenuation = 0;     // mean(1 − α)
  double time_s = 0;          // first selection → end of its last segment
  double dominant_activations = 0, avoid_activations = 0;
};

struct TrialOutcome {
  TrialJob job;
  bool ran = false;           // the child finished and wrote its result
  std::string crash;          // why not (signal, timeout, exit code)
  bool success = false;       // the run met its expect block and the phase completed
  std::string failure;        // "" on success
  bool person_left = false;   // failed, and a person walked out before the phase completed (gave up)
  double sim_s = 0, wall_s = 0;
  std::int64_t ticks = 0;
  std::array<std::int64_t, msg::kBehaviourCount> activations{};
  std::optional<double> min_separation_m;       // perceived c_dist(h, r), handovers' touches as 0
  std::optional<double> min_separation_free_m;  // ground truth, leaving out people handing over
  // Contacts beyond ISO/TS 15066's limits or clamping (heed run --json's
  // pfl_violations; must be 0), and the touches of the arm at rest by a person moving
  // into it outside handovers (RunObserver::contact_began), reported apart.
  std::int64_t contacts = 0, touches_at_rest = 0, task_switches = 0;
  // Every true contact as the PFL judge saw it (heed run --json's contacts_pfl).
  struct PflContact {
    std::string human, segment, region, by, kind;  // by: the robot link or held object
    double began_s = 0, relative_speed_mps = 0, robot_mass_kg = 0, energy_j = 0, permissible_energy_j = 0;
    double ratio = 0;  // infinity where the region permits no transient contact
    bool permitted = true;
  };
  std::vector<PflContact> pfl_contacts;
  std::int64_t stop_demands = 0, protective_stop_events = 0;
  bool safety_checked = false, safety_ok = true;
  std::vector<std::string> tasks_completed;
  PhaseMeasure phase;
  std::filesystem::path run_json, trace_csv, log;
  std::filesystem::path mcap;      // the run's MCAP log (empty when RunnerOptions::mcap is off)
  std::int64_t mcap_messages = 0;  // messages in it (0: not written)
};

struct RunnerOptions {
  std::filesystem::path out;       // runs/, traces/, logs/ go below
  config::Config config;           // --config/--set applied
  int jobs = 2;
  bool progress = true;            // the progress bar on stderr
  double trial_timeout_s = 900;    // wall-clock guard per child
  bool mcap = false;               // an MCAP log per run in out/mcap/ (mcap_trial_recorder.hpp)
  bool mcap_failed_only = false;   // ... kept only for the runs that failed
  double mcap_rate_hz = 100;       // thinning of the 1 kHz topics in it
  std::string label;               // shown beside the progress bar
  std::size_t done_before = 0, total = 0;  // for a bar across several batches
};

// Runs every job (in child processes, options.jobs at a time) and returns their
// outcomes in the order of `jobs`.
std::vector<TrialOutcome> run_trials(const std::vector<TrialJob>& jobs, const RunnerOptions& options);

// The jobs of the paper campaign: for each of the first `participants` participants,
// each phase and trial 1..trials, its scenario written to out/scenarios/; with
// `baseline`, each followed by the same run in the fixed-rate mode. The error if a
// generated scenario does not validate or cannot be written.
Result<std::vector<TrialJob>> paper_jobs(int participants, int trials, const std::vector<std::string>& phases,
                                         std::uint64_t seed, bool baseline, const std::filesystem::path& out);

// Reads a child's result file (runs/<name>.<mode>.json) into `outcome`.
void read_outcome(TrialOutcome& outcome);

// The command that replays one run: `heed run SCENARIO --inproc --lockstep --until-done --seed N ...`.
std::string replay_command(const TrialOutcome& outcome);

// One JUnit test case per run of `campaign` ("paper", "safety"): classname
// campaign.family (safety) or campaign.participant.phase (paper), name the run's id,
// mode and seed, the failure text, the replay command, MCAP and log paths.
std::vector<JUnitCase> junit_cases(const std::string& campaign, const std::vector<TrialOutcome>& outcomes);

// The report of `heed eval paper` (eval/src/report.cpp).
struct PaperCampaign {
  int participants = 5, trials = 4;
  std::uint64_t seed = 0;
  std::vector<std::string> phases;          // in order
  std::vector<TrialOutcome> adaptive, fixed;  // fixed empty without the baseline
  double wall_s = 0;
  int jobs = 2;
  std::string command;                      // how it was started
};
// Writes report.md, report.html, trials.csv, summary.json and the PNG plots into
// `out`; the error names what could not be written.
Status write_paper_report(const std::filesystem::path& out, const PaperCampaign& campaign);

struct SafetyCampaign {
  int seeds = 0;
  std::uint64_t seed = 0;
  std::vector<TrialOutcome> runs;
  double wall_s = 0;
  int jobs = 2;
  std::string command;
};
Status write_safety_report(const std::filesystem::path& out, const SafetyCampaign& campaign);

// What `heed eval paper` and `heed eval safety` are asked to do (the command line's
// options, cli/eval_command.cpp).
struct CampaignOptions {
  int trials = 4, participants = 5;  // paper
  std::vector<std::string> phases{"pick", "give", "place", "receive"};
  bool baseline = true;              // paper: the fixed-rate runs beside
  int seeds = 1000;                  // safety: runs of the sweep
  std::uint64_t seed = 1;            // the campaign's seed
  int jobs = 2;
  bool quiet = false;                // no progress bar
  std::string out;                   // the report directory
  double timeout_s = 900;            // wall-clock limit of one run
  std::string mcap;                  // all | failed | none ("" = the campaign's default)
  double mcap_rate_hz = 100;
  std::string command;               // how it was started, for the report
  std::string junit;                 // a JUnit XML report of the runs to this file ("" = none)
  // Of the campaign's job list, run only the jobs i (0-based) with i % shards == shard - 1;
  // the run records and DIR/shard.json let `heed eval merge` join the shards.
  int shard = 1, shards = 1;
};

// Checks --shard K/N and sets `shard` and `shards`; the error says what is wrong with it.
Status parse_shard(const std::string& text, int& shard, int& shards);

// heed eval merge DIR... --out OUT: the shards' run records (DIR/shard.json, DIR/runs/)
// joined into the report of the whole campaign in OUT, every figure recomputed from the
// runs. Refuses shards of different campaigns, overlapping or missing shards. Returns
// the exit code of the campaign (2 when the shards cannot be merged).
int run_merge(const std::vector<std::string>& dirs, const std::string& out, const std::string& junit);

// Run a campaign and write its report; the exit code of `heed eval` (0 ok, 1 a
// failure or a contact, 130 interrupted).
int run_paper_campaign(const CampaignOptions& options, const config::Config& config);
int run_safety_campaign(const CampaignOptions& options, const config::Config& config);

}  // namespace heed::eval

// heed eval mirror (see heed/eval/mirror_campaign.hpp).
#include "files.hpp"
#include "heed/eval/junit.hpp"
#include "heed/eval/mirror_campaign.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/inproc_system.hpp"
#include "heed/eval/inproc_run.hpp"
#include "heed/eval/run_observer.hpp"

#include "heed/core/robot_model.hpp"
#include "heed/twin/mirror.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::eval {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

struct LevelResult {
  double level = 0;
  twin::Perturbation perturbation;
  twin::DivergenceStats stats;
  std::vector<msg::TwinDivergence> history;
  bool success = false;
  std::string failure;
  double sim_s = 0, wall_s = 0;
  std::int64_t model_steps = 0;
};

std::string level_name(double level) { return fixed(level, 2); }

std::string markdown(const MirrorCampaignOptions& a, const std::vector<LevelResult>& results, long seed, double wall_s) {
  std::ostringstream md;
  md << "# heed eval mirror: side-by-side runs\n\n";
  md << "Scenario `" << a.scenario << "`, seed " << seed << ", " << results.size()
     << " perturbation levels, in process and in lock step; " << fixed(wall_s, 1) << " s wall in all.\n";
  md << "Command: `" << a.command << "`\n\n";
  md << "The sim twin plays the robot with a perturbed plant; the mirror twin (the unperturbed model) re-synchronises "
        "to the reported state every "
     << fixed(results.empty() ? 0.1 : (results.front().history.empty() ? 0.1 : results.front().history.front().horizon_s), 3)
     << " s and predicts the next window open loop from the commands it sees. Errors at each window's end; "
        "separation: |predicted − actual| minimum human–arm distance over the window (windows with a tracked person).\n\n";
  md << "| level | masses × | friction (N m) | latency (ms) | noise (mrad) | windows | joint error mean / p95 / max (mrad) "
        "| EE error mean / p95 / max (mm) | separation error mean / p95 / max (mm) | sep. windows | run |\n";
  md << "|---:|---:|---:|---:|---:|---:|---|---|---|---:|---|\n";
  for (const auto& r : results) {
    const auto& s = r.stats;
    const auto& p = r.perturbation;
    md << "| " << fixed(r.level, 2) << " | " << fixed(p.mass_scale(), 2) << " | " << fixed(p.friction(), 2) << " | "
       << fixed(p.latency() * 1e3, 1) << " | " << fixed(p.noise() * 1e3, 2) << " | " << s.windows << " | "
       << fixed(s.joint_mean * 1e3, 3) << " / " << fixed(s.joint_p95 * 1e3, 3) << " / " << fixed(s.joint_max * 1e3, 3)
       << " | " << fixed(s.ee_mean * 1e3, 3) << " / " << fixed(s.ee_p95 * 1e3, 3) << " / " << fixed(s.ee_max * 1e3, 3)
       << " | " << fixed(s.separation_mean * 1e3, 3) << " / " << fixed(s.separation_p95 * 1e3, 3) << " / "
       << fixed(s.separation_max * 1e3, 3) << " | " << s.separation_windows << " | "
       << (r.success ? "success" : "failure: " + r.failure) << " |\n";
  }
  md << "\nPer-window values: `divergence.csv`; this table: `mirror.csv`.\n";
  return md.str();
}

std::string csv_table(const std::vector<LevelResult>& results) {
  std::ostringstream c;
  c << "level,mass_scale,friction_nm,latency_s,noise_rad,windows,joint_mean_rad,joint_p95_rad,joint_max_rad,ee_mean_m,"
       "ee_p95_m,ee_max_m,separation_windows,separation_mean_m,separation_p95_m,separation_max_m,success,sim_s,wall_s\n";
  for (const auto& r : results) {
    const auto& s = r.stats;
    const auto& p = r.perturbation;
    c << r.level << ',' << p.mass_scale() << ',' << p.friction() << ',' << p.latency() << ',' << p.noise() << ','
      << s.windows << ',' << s.joint_mean << ',' << s.joint_p95 << ',' << s.joint_max << ',' << s.ee_mean << ','
      << s.ee_p95 << ',' << s.ee_max << ',' << s.separation_windows << ',' << s.separation_mean << ','
      << s.separation_p95 << ',' << s.separation_max << ',' << (r.success ? 1 : 0) << ',' << r.sim_s << ','
      << r.wall_s << '\n';
  }
  return c.str();
}

std::string csv_windows(const std::vector<LevelResult>& results) {
  std::ostringstream c;
  c.precision(9);
  c << "level,stamp_s,max_joint_error_rad,end_effector_error_m,predicted_min_separation_m,actual_min_separation_m\n";
  for (const auto& r : results)
    for (const auto& d : r.history)
      c << r.level << ',' << static_cast<double>(d.stamp_ns) * 1e-9 << ',' << d.max_joint_error << ','
        << d.end_effector_error << ',' << d.predicted_min_separation << ',' << d.actual_min_separation << '\n';
  return c.str();
}

// The scenario as a file, its duration limit cut to `duration_s` if given. A run cut
// short ends before the scenario's tasks can be done: its scenario keeps every
// expectation but the completion ones (`expect.tasks`, `expect.success`), so that the
// run is judged on what happened before the cut (contacts, separation, safety).
Result<fs::path> scenario_file(const MirrorCampaignOptions& a, const fs::path& out) {
  auto loaded = twin::load_scenario(a.scenario);
  if (!loaded.ok()) return Error{loaded.message()};
  const auto& s = *loaded;
  if (!a.duration_s) return s.file.empty() ? fs::path(a.scenario) : s.file;
  std::ifstream in(s.file);
  std::stringstream text;
  text << in.rdbuf();
  json doc = json::parse(text.str(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return Error{"cannot read " + s.file.string()};
  if (*a.duration_s < s.duration_limit_s) {
    doc["duration_limit_s"] = *a.duration_s;
    if (doc.contains("expect") && doc["expect"].is_object()) {
      doc["expect"].erase("tasks");
      doc["expect"].erase("success");
    }
  }
  const fs::path path = fs::absolute(out / "scenarios" / (s.name + ".json"));
  if (auto written = write_text(path, doc.dump(2) + "\n"); !written) return written;
  return path;
}

}  // namespace

int run_mirror_campaign(const MirrorCampaignOptions& a, const config::Config& config) {
  const fs::path out = a.out;
  const auto path = scenario_file(a, out);
  if (!path) {
    std::fprintf(stderr, "heed eval mirror: %s\n", path.message().c_str());
    return 2;
  }
  const auto scenario = twin::load_scenario(path->string());
  if (!scenario.ok()) {
    std::fprintf(stderr, "heed eval mirror: %s\n", scenario.message().c_str());
    return 2;
  }
  const long seed = a.seed.value_or(static_cast<long>(scenario->seed));
  const auto robot = model::RobotModel::load_default();
  std::vector<LevelResult> results;
  const auto start = std::chrono::steady_clock::now();
  for (const double level : a.levels) {
    LevelResult r;
    r.level = level;
    config::Config run_config = config;
    if (auto s = run_config.set("twin.perturbation.level=" + fixed(level, 6)); !s) {
      std::fprintf(stderr, "heed eval mirror: level %g: %s\n", level, s.message().c_str());
      return 2;
    }
    r.perturbation = twin::Perturbation::from_config(run_config);
    std::unique_ptr<twin::MirrorNode> mirror;
    std::string result;
    InprocRunOptions in;
    in.scenario = path->string();
    in.config = run_config;
    in.seed = seed;
    in.until_done = true;
    in.result_json = &result;
    in.print_events = false;
    in.attach = [&](InprocSystem& system, RunObserver&, const config::Config& c) {
      auto& t = system.make_transport("mirror");
      // The mirror follows the sim twin of this run, whatever twin.mirror.source says
      // (a ROS 2 robot is followed in a real side-by-side run, not in this campaign).
      auto options = twin::MirrorOptions::from_config(c);
      options.source = twin::MirrorSource::Heed;
      mirror = std::make_unique<twin::MirrorNode>(t, robot, options);
      system.add_node(*mirror, t);
    };
    const auto run_start = std::chrono::steady_clock::now();
    const int rc = run_inproc(in);
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
    if (rc == 130) {
      std::fprintf(stderr, "heed eval mirror: interrupted\n");
      return 130;
    }
    if (mirror) {
      r.history = mirror->history();
      r.model_steps = mirror->model_steps();
    }
    r.stats = twin::summarise(r.history);
    const json j = json::parse(result, nullptr, false);
    if (j.is_object()) {
      r.success = j.value("success", false);
      if (j.contains("failure") && j["failure"].is_string()) r.failure = j["failure"].get<std::string>();
      if (j.contains("duration_s") && j["duration_s"].is_number()) r.sim_s = j["duration_s"].get<double>();
      const auto run_file = out / "runs" / (level_name(level) + ".json");
      if (auto s = write_text(run_file, j.dump(2) + "\n"); !s)
        std::fprintf(stderr, "heed eval mirror: %s\n", s.message().c_str());
    } else {
      r.failure = "no result (exit " + std::to_string(rc) + ")";
    }
    if (r.sim_s <= 0 && !r.history.empty()) r.sim_s = static_cast<double>(r.history.back().stamp_ns) * 1e-9;
    if (!a.quiet)
      std::fprintf(stderr,
                   "heed eval mirror: level %.2f: %d windows, joint error mean %.3f mrad, EE error mean %.3f mm, "
                   "separation error mean %.3f mm; run %s (%.1f s wall)\n",
                   level, r.stats.windows, r.stats.joint_mean * 1e3, r.stats.ee_mean * 1e3,
                   r.stats.separation_mean * 1e3, r.success ? "success" : "failure", r.wall_s);
    results.push_back(std::move(r));
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string md = markdown(a, results, seed, wall_s);
  for (const auto& [file, text] : {std::pair{out / "mirror.md", md}, std::pair{out / "mirror.csv", csv_table(results)},
                                    std::pair{out / "divergence.csv", csv_windows(results)}})
    if (auto s = write_text(file, text); !s) {
      std::fprintf(stderr, "heed eval mirror: %s\n", s.message().c_str());
      return 1;
    }
  std::fputs(md.c_str(), stdout);
  if (!a.junit.empty()) {
    // One testcase per level: the run's own verdict, and the mirror's (it must publish
    // its divergence); the command that replays the level's run.
    std::vector<JUnitCase> cases;
    for (const auto& r : results) {
      JUnitCase c;
      c.classname = "mirror." + scenario->name;
      c.name = "level " + level_name(r.level) + " seed " + std::to_string(seed);
      c.time_s = r.wall_s;
      if (!r.success) c.failure = r.failure.empty() ? std::string("failed") : r.failure;
      else if (r.stats.windows == 0) c.failure = "the mirror published no divergence";
      c.system_out = "replay: heed run " + path->string() + " --inproc --lockstep --until-done --seed " +
                     std::to_string(seed) + " --set twin.perturbation.level=" + fixed(r.level, 6) + "\n";
      cases.push_back(std::move(c));
    }
    if (auto s = write_junit(a.junit, "heed eval mirror", cases, wall_s); !s) {
      std::fprintf(stderr, "heed eval mirror: --junit: %s\n", s.message().c_str());
      return 1;
    }
  }
  for (const auto& r : results)
    if (r.stats.windows == 0) {
      std::fprintf(stderr, "heed eval mirror: level %.2f: the mirror published no divergence\n", r.level);
      return 1;
    }
  return 0;
}

}  // namespace heed::eval

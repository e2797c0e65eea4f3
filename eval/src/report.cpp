// The reports of heed eval: Markdown and HTML from one list of sections, the raw
// per-run CSV, a summary JSON (what tests and scripts read) and PNG plots.
//
// Table 3 and Table 4 follow the paper (§3.2.2): per phase the activation rate of the
// dominant behaviour and of AVOID (activations / attention ticks of the phase), the
// velocity attenuation mean(1 − α), mean ± standard deviation (sample) over the
// trials that entered the phase; the time from the first selection of the task to
// the end of its last segment, and the failures as a share of the trials. The
// paper's Table 4 values are not legible in the stored text of the paper: the
// report says so instead of inventing them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>

#include <md4c-html.h>
#include <nlohmann/json.hpp>

#include "files.hpp"
#include "heed/eval/campaign.hpp"
#include "heed/eval/trace_recorder.hpp"
#include "heed/core/plot.hpp"

namespace heed::eval {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// --- the paper's published figures (Table 3) ----------------------------------------

struct PaperPhase {
  const char* phase;
  double dominant, dominant_sd, avoid, avoid_sd, attenuation, attenuation_sd;
};
constexpr PaperPhase kPaper[] = {
    {"pick", 0.28, 0.15, 0.26, 0.12, 0.49, 0.20},
    {"give", 0.18, 0.04, 0.61, 0.25, 0.62, 0.24},
    {"place", 0.27, 0.09, 0.31, 0.15, 0.45, 0.17},
    {"receive", 0.11, 0.05, 0.72, 0.25, 0.59, 0.20},
};
const PaperPhase* paper_of(const std::string& phase) {
  for (const auto& p : kPaper)
    if (phase == p.phase) return &p;
  return nullptr;
}

// --- statistics ------------------------------------------------------------------------

struct Stat {
  std::size_t n = 0;
  double mean = std::nan(""), sd = std::nan(""), min = std::nan(""), max = std::nan("");
};
Stat stat(const std::vector<double>& v) {
  Stat s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}
// What the separation and contact figures of both reports mean.
constexpr const char* kSeparationAndContacts =
    "Minimum separation: perceived c_dist(h, r) over the run, where a handover's hand at the gripper counts as 0. "
    "Minimum true separation outside handovers: on ground truth, leaving out a person while they hand an object "
    "over. A contact is a true body touching the arm moving (must be 0); a touch at rest is a person moving into "
    "the arm stopped or stopping (slower than 0.05 m/s, in a protective stop or commanded still), counted apart "
    "(docs/handover.md).";

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string fmt(double v, int digits = 2) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
std::string pm(const Stat& s, int digits = 2) {
  if (s.n == 0) return "–";
  return fmt(s.mean, digits) + " ± " + fmt(s.sd, digits);
}
json stat_json(const Stat& s) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"n", s.n}, {"mean", num(s.mean)}, {"std", num(s.sd)}, {"min", num(s.min)}, {"max", num(s.max)}};
}

// The figures of one phase in one mode.
struct PhaseSummary {
  std::string phase;
  std::size_t trials = 0, entered = 0, succeeded = 0, contacts = 0, touches = 0, left = 0;
  double min_separation_free = std::nan("");  // ground truth, outside handovers
  Stat dominant, avoid, attenuation, time, separation, activations_per_s, dominant_plus_avoid;
  double min_separation = std::nan("");
  std::vector<const TrialOutcome*> failures;
  bool runs() const { return entered > 0 && succeeded > 0; }
  double failure_rate() const { return trials ? static_cast<double>(trials - succeeded) / static_cast<double>(trials) : std::nan(""); }
};

PhaseSummary summarise(const std::vector<TrialOutcome>& runs, const std::string& phase) {
  PhaseSummary s;
  s.phase = phase;
  std::vector<double> dom, av, att, time, sep, per_s, da;
  for (const auto& o : runs) {
    if (o.job.phase != phase) continue;
    ++s.trials;
    if (o.success) ++s.succeeded;
    else s.failures.push_back(&o);
    if (o.person_left) ++s.left;
    s.contacts += static_cast<std::size_t>(o.contacts);
    s.touches += static_cast<std::size_t>(o.touches_at_rest);
    if (o.min_separation_free_m)
      s.min_separation_free = std::fmin(s.min_separation_free, *o.min_separation_free_m);  // NaN: none yet
    if (o.min_separation_m) {
      sep.push_back(*o.min_separation_m);
      s.min_separation = std::fmin(s.min_separation, *o.min_separation_m);
    }
    if (!o.phase.entered) continue;
    ++s.entered;
    dom.push_back(o.phase.dominant_rate);
    av.push_back(o.phase.avoid_rate);
    att.push_back(o.phase.attenuation);
    time.push_back(o.phase.time_s);
    da.push_back(o.phase.dominant_activations + o.phase.avoid_activations);
    double all = 0;
    for (auto a : o.activations) all += static_cast<double>(a);
    if (o.sim_s > 0) per_s.push_back(all / o.sim_s);
  }
  s.dominant = stat(dom);
  s.avoid = stat(av);
  s.attenuation = stat(att);
  s.time = stat(time);
  s.separation = stat(sep);
  s.activations_per_s = stat(per_s);
  s.dominant_plus_avoid = stat(da);
  return s;
}

// --- one document, two renderings ------------------------------------------------------

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
struct Section {
  std::string title;
  std::vector<std::string> paragraphs;  // plain text; `code` in backticks kept
  std::optional<Table> table;
  std::vector<std::pair<std::string, std::string>> images;  // file, caption
  std::vector<std::string> after;       // paragraphs after the table
};

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}
std::string markdown(const std::string& title, const std::vector<Section>& sections) {
  std::ostringstream o;
  o << "# " << title << "\n\n";
  for (const auto& s : sections) {
    o << "## " << s.title << "\n\n";
    for (const auto& p : s.paragraphs) o << p << "\n\n";
    if (s.table) {
      o << "|";
      for (const auto& h : s.table->header) o << " " << h << " |";
      o << "\n|";
      for (std::size_t i = 0; i < s.table->header.size(); ++i) o << (i == 0 ? "---|" : "---:|");
      o << "\n";
      for (const auto& r : s.table->rows) {
        o << "|";
        for (const auto& c : r) o << " " << c << " |";
        o << "\n";
      }
      o << "\n";
    }
    for (const auto& p : s.after) o << p << "\n\n";
    for (const auto& [file, caption] : s.images) o << "![" << caption << "](" << file << ")\n\n*" << caption << "*\n\n";
  }
  return o.str();
}

// The Markdown rendering (markdown()) as an HTML page: md4c renders the body (tables
// on, raw HTML escaped) inside the report's page template and style.
Result<std::string> html(const std::string& title, const std::vector<Section>& sections) {
  const std::string md = markdown(title, sections);
  std::string body;
  const int rc = md_html(
      md.data(), static_cast<MD_SIZE>(md.size()),
      [](const MD_CHAR* text, MD_SIZE size, void* out) { static_cast<std::string*>(out)->append(text, size); }, &body,
      MD_FLAG_TABLES | MD_FLAG_NOHTML, 0);
  if (rc != 0) return Error{"md4c could not render the report's Markdown (" + title + ")"};
  std::ostringstream o;
  o << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(title)
    << "</title>\n<style>body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;"
       "color:#222}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.3em .6em;"
       "text-align:right}td:first-child,th:first-child{text-align:left}th{background:#f3f3f3}img{max-width:100%;"
       "border:1px solid #ddd}code{background:#f3f3f3;padding:0 .2em}p>em:only-child{color:#555}"
       "</style></head><body>\n"
    << body << "</body></html>\n";
  return o.str();
}

std::string mode_name(const TrialOutcome& o) { return o.job.fixed_rate ? "fixed" : "adaptive"; }


// The run's MCAP log relative to the report directory ("" when it has none).
std::string mcap_rel(const TrialOutcome& o) {
  if (o.mcap.empty()) return "";
  std::error_code ec;
  if (!fs::exists(o.mcap, ec)) return "";
  return "mcap/" + o.mcap.filename().string();
}
// A Markdown link to it, with its message count ("–" when there is none).
std::string mcap_link(const TrialOutcome& o) {
  const auto rel = mcap_rel(o);
  if (rel.empty()) return "–";
  return "[" + o.mcap.filename().string() + "](" + rel + ") (" + std::to_string(o.mcap_messages) + " msgs)";
}
// The MCAP summary of a campaign: files, messages, bytes.
json mcap_json(const std::vector<const TrialOutcome*>& runs) {
  std::int64_t files = 0, messages = 0;
  std::uintmax_t bytes = 0;
  for (const auto* o : runs) {
    const auto rel = mcap_rel(*o);
    if (rel.empty()) continue;
    ++files;
    messages += o->mcap_messages;
    std::error_code ec;
    const auto n = fs::file_size(o->mcap, ec);
    if (!ec) bytes += n;
  }
  return json{{"dir", "mcap"}, {"files", files}, {"messages", messages}, {"bytes", bytes}};
}
std::string mcap_paragraph(const json& m) {
  if (m["files"].get<std::int64_t>() == 0) return "";
  return "MCAP logs: " + std::to_string(m["files"].get<std::int64_t>()) + " file(s) in `mcap/` (" +
         std::to_string(m["messages"].get<std::int64_t>()) + " messages, " +
         fmt(static_cast<double>(m["bytes"].get<std::uintmax_t>()) / 1e6, 1) +
         " MB), one per run: every heed topic but Clock, StepAck and Heartbeat, as JSON with its JSON Schema "
         "(the web recorder's channels), stamped in simulated time; joint state and commands thinned to "
         "`--mcap-rate` (default 100 Hz). Replay one into the dashboard with the dashboard process "
         "running (`heed-web`) and `heed replay mcap/<run>.mcap` (at its simulated pace; `--speed X` for "
         "faster), or open it in Foxglove.";
}

// --- the raw CSV ----------------------------------------------------------------------

// --- contacts judged by ISO/TS 15066 (power and force limiting) ---------------------------

std::string ratio_text(double r) { return std::isfinite(r) ? fmt(r, 3) : "∞"; }

// Per body region: the contacts, how many were permitted, the highest ratio of energy
// to the region's permissible transient energy; then every violation with its run,
// seed and replay command (RunObserver, pfl_judge.hpp).
std::vector<Section> pfl_sections(const std::vector<const TrialOutcome*>& runs) {
  struct Region {
    std::size_t contacts = 0, permitted = 0, clamping = 0;
    double max_ratio = 0;
  };
  std::map<std::string, Region> regions;
  Table violations{{"run", "seed", "region", "contact", "kind", "v_rel m/s", "m_R kg", "E J", "E_max J", "ratio", "replay"}};
  for (const auto* o : runs)
    for (const auto& c : o->pfl_contacts) {
      Region& r = regions[c.region];
      ++r.contacts;
      if (c.permitted) ++r.permitted;
      if (c.kind == "quasi_static") ++r.clamping;
      r.max_ratio = std::max(r.max_ratio, c.ratio);
      if (!c.permitted)
        violations.rows.push_back({o->job.name, std::to_string(o->job.seed), c.region,
                                   c.human + " " + c.segment + " by " + c.by + " at " + fmt(c.began_s, 3) + " s", c.kind,
                                   fmt(c.relative_speed_mps, 3), std::isfinite(c.robot_mass_kg) ? fmt(c.robot_mass_kg, 2) : "∞",
                                   fmt(c.energy_j, 4), fmt(c.permissible_energy_j, 4), ratio_text(c.ratio),
                                   "`" + replay_command(*o) + "`"});
    }
  Section s{"Contacts judged by ISO/TS 15066"};
  s.paragraphs.push_back(
      "Every true contact of a person with the arm or the object it holds (the twin's Bullet contact points), "
      "judged by power and force limiting (ISO/TS 15066:2016 Annex A; docs/handover.md): the energy ½ μ v_rel² "
      "against the body region's permissible transient energy F²/(2k), μ from the region's mass and the robot's "
      "effective mass along the contact normal (the URDF's mass matrix). A contact within its limit is permitted; "
      "a clamping (quasi-static) contact, or one beyond the limit, is a violation and fails its run.");
  Table t{{"body region", "contacts", "permitted", "clamping", "highest ratio"}};
  for (const auto& [name, r] : regions)
    t.rows.push_back({name, std::to_string(r.contacts), std::to_string(r.permitted), std::to_string(r.clamping),
                      ratio_text(r.max_ratio)});
  if (t.rows.empty()) s.paragraphs.push_back("No contact in these runs.");
  else s.table = t;
  Section v{"ISO/TS 15066 violations"};
  if (violations.rows.empty()) {
    v.paragraphs.push_back("None.");
  } else {
    v.paragraphs.push_back(std::to_string(violations.rows.size()) +
                           " contact(s) clamping or beyond the region's limit, each with the command that replays its run.");
    v.table = violations;
  }
  return {s, v};
}

// The same for summary.json.
json pfl_json(const std::vector<const TrialOutcome*>& runs) {
  json regions = json::object(), violations = json::array();
  const auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  double max_ratio = 0;
  std::size_t contacts = 0;
  for (const auto* o : runs)
    for (const auto& c : o->pfl_contacts) {
      ++contacts;
      max_ratio = std::max(max_ratio, c.ratio);
      json& r = regions[c.region];
      if (r.is_null()) r = {{"contacts", 0}, {"permitted", 0}, {"max_ratio", 0.0}};
      r["contacts"] = r["contacts"].get<int>() + 1;
      if (c.permitted) r["permitted"] = r["permitted"].get<int>() + 1;
      if (!r["max_ratio"].is_null() && (!std::isfinite(c.ratio) || c.ratio > r["max_ratio"].get<double>()))
        r["max_ratio"] = finite(c.ratio);
      if (!c.permitted)
        violations.push_back({{"run", o->job.name}, {"seed", o->job.seed}, {"region", c.region}, {"human", c.human},
                              {"segment", c.segment}, {"by", c.by}, {"kind", c.kind}, {"began_s", c.began_s},
                              {"relative_speed_mps", c.relative_speed_mps}, {"robot_mass_kg", finite(c.robot_mass_kg)},
                              {"energy_j", c.energy_j}, {"permissible_energy_j", c.permissible_energy_j},
                              {"ratio", finite(c.ratio)}, {"replay", replay_command(*o)}});
    }
  return {{"contacts", contacts}, {"max_ratio", finite(max_ratio)}, {"regions", regions}, {"violations", violations}};
}

std::string trials_csv(const std::vector<const TrialOutcome*>& runs) {
  std::ostringstream o;
  o << "name,participant,phase,trial,mode,seed,success,failure,sim_s,wall_s,phase_entered,phase_completed,"
       "phase_ticks,dominant_rate,avoid_rate,attenuation,phase_time_s,min_separation_m,contacts,task_switches,"
       "stop_demands,protective_stop_events,ticks";
  for (int b = 0; b < msg::kBehaviourCount; ++b) o << ",activations_" << msg::behaviour_name(static_cast<msg::BehaviourId>(b));
  o << ",scenario,mcap,mcap_messages,touches_at_rest,min_true_separation_free_m\n";
  for (const auto* r : runs) {
    std::string why = r->failure;
    std::replace(why.begin(), why.end(), '"', '\'');
    o << r->job.name << "," << r->job.participant << "," << r->job.phase << "," << r->job.trial << ","
      << mode_name(*r) << "," << r->job.seed << "," << (r->success ? 1 : 0) << ",\"" << why << "\","
      << fmt(r->sim_s, 3) << "," << fmt(r->wall_s, 3) << "," << (r->phase.entered ? 1 : 0) << ","
      << (r->phase.completed ? 1 : 0) << "," << r->phase.ticks << "," << fmt(r->phase.dominant_rate, 4) << ","
      << fmt(r->phase.avoid_rate, 4) << "," << fmt(r->phase.attenuation, 4) << "," << fmt(r->phase.time_s, 3) << ","
      << (r->min_separation_m ? fmt(*r->min_separation_m, 4) : "") << "," << r->contacts << "," << r->task_switches
      << "," << r->stop_demands << "," << r->protective_stop_events << "," << r->ticks;
    for (auto a : r->activations) o << "," << a;
    o << "," << r->job.scenario_path.string() << "," << mcap_rel(*r) << "," << r->mcap_messages << ","
      << r->touches_at_rest << "," << (r->min_separation_free_m ? fmt(*r->min_separation_free_m, 4) : "") << "\n";
  }
  return o.str();
}

// --- plots ------------------------------------------------------------------------------

using plot::Rgb;
using plot::kBlack, plot::kGrey, plot::kBlue, plot::kOrange, plot::kGreen, plot::kRed, plot::kPurple, plot::kLight;

// Writes the figure; the error names the file.
Status write_figure(const plot::Figure& f, const fs::path& file) { return f.write_png(file); }

// Three panels (dominant, AVOID, attenuation), a group of bars per phase: attentional,
// fixed-rate, paper; whiskers ± one standard deviation.
Status plot_phase_bars(const fs::path& file, const std::vector<PhaseSummary>& adaptive,
                     const std::vector<PhaseSummary>& fixed) {
  const int w = 1240, h = 470;
  plot::Figure c(w, h);
  c.title("Activation rates and velocity attenuation per phase (mean ± 1 SD)");
  const char* titles[3] = {"Dominant activation rate", "AVOID activation rate", "Velocity attenuation 1 − α"};
  const char* units[3] = {"activations per tick", "activations per tick", "1 − α"};
  const double panel_w = 340;
  for (int k = 0; k < 3; ++k) {
    const double left = 75 + k * (panel_w + 70);
    auto p = c.axes({left, 70, left + panel_w, 370}, {0, static_cast<double>(adaptive.size()), "phase"},
                    {0, 1.0, units[k], 0.2}, titles[k], plot::Numbers::YOnly);
    std::vector<std::pair<double, std::string>> names;
    for (std::size_t i = 0; i < adaptive.size(); ++i) {
      const auto* paper = paper_of(adaptive[i].phase);
      const Stat* a = k == 0 ? &adaptive[i].dominant : k == 1 ? &adaptive[i].avoid : &adaptive[i].attenuation;
      const Stat* f = nullptr;
      if (i < fixed.size()) f = k == 0 ? &fixed[i].dominant : k == 1 ? &fixed[i].avoid : &fixed[i].attenuation;
      struct Bar {
        double mean, sd;
        Rgb color;
      };
      std::vector<Bar> bars{{a->mean, a->sd, kBlue}};
      bars.push_back(f != nullptr ? Bar{f->mean, f->sd, kGrey} : Bar{std::nan(""), 0, kGrey});
      if (paper != nullptr) {
        const double pmn = k == 0 ? paper->dominant : k == 1 ? paper->avoid : paper->attenuation;
        const double psd = k == 0 ? paper->dominant_sd : k == 1 ? paper->avoid_sd : paper->attenuation_sd;
        bars.push_back({pmn, psd, kOrange});
      }
      const double x0 = static_cast<double>(i) + 0.12;
      const double bw = 0.76 / 3.0;
      for (std::size_t b = 0; b < bars.size(); ++b) {
        if (!std::isfinite(bars[b].mean)) continue;
        const double xa = x0 + bw * static_cast<double>(b), xb = xa + bw * 0.85;
        p.rect(xa, 0, xb, std::clamp(bars[b].mean, 0.0, 1.0), bars[b].color);
        if (std::isfinite(bars[b].sd) && bars[b].sd > 0)
          p.whisker((xa + xb) / 2, std::clamp(bars[b].mean - bars[b].sd, 0.0, 1.0),
                    std::clamp(bars[b].mean + bars[b].sd, 0.0, 1.0), kBlack);
      }
      names.emplace_back(static_cast<double>(i) + 0.5, adaptive[i].phase);
    }
    p.categories(names);
  }
  c.legend_row(75, 440, {{"heed attentional", kBlue}, {"heed fixed-rate", kGrey}, {"paper, Table 3", kOrange}});
  return write_figure(c, file);
}

// A Fig. 6-style trace of one run: (a) the human's distances, (b) the dominant
// behaviour's and AVOID's periods with their activations, (c) α and α_s; the
// executive state as a band on top.
Status plot_trace(const fs::path& file, const std::vector<TraceRow>& rows, int dominant, const std::string& title) {
  const int w = 1240, h = 960;
  plot::Figure c(w, h);
  c.title(title);
  if (rows.empty()) {
    c.text(w / 2.0, h / 2.0, "no trace rows recorded", 16, kBlack, plot::Align::Centre);
    return write_figure(c, file);
  }
  const double t0 = rows.front().t_s, t1 = std::max(t0 + 1.0, rows.back().t_s);
  const double L = 80, R = 1220;
  auto band = c.axes({L, 60, R, 76}, {t0, t1, ""}, {0, 1, ""}, "", plot::Numbers::None);
  const Rgb state_colors[5] = {kLight, kBlue, kGreen, kOrange, kPurple};  // idle, pick, place, give, receive
  for (std::size_t i = 1; i < rows.size(); ++i)
    band.rect(rows[i - 1].t_s, 0, rows[i].t_s, 1, state_colors[std::min<int>(4, rows[i].state)]);
  c.text(L - 6, 72, "state", 11, kBlack, plot::Align::Right);
  c.legend_row(L, 96, {{"idle", state_colors[0]}, {"pick", state_colors[1]}, {"place", state_colors[2]},
                       {"give", state_colors[3]}, {"receive", state_colors[4]}});

  std::vector<double> t, pelvis, body, alpha, alpha_s, dom, avo;
  const int avoid = 2;
  for (const auto& r : rows) {
    t.push_back(r.t_s);
    pelvis.push_back(r.pelvis_distance_m >= 0 ? r.pelvis_distance_m : std::nan(""));
    body.push_back(r.body_distance_m >= 0 ? r.body_distance_m : std::nan(""));
    alpha.push_back(r.alpha);
    alpha_s.push_back(r.alpha_s);
    dom.push_back(dominant >= 0 ? r.period[static_cast<std::size_t>(dominant)] : std::nan(""));
    avo.push_back(r.period[avoid]);
  }
  auto a = c.axes({L, 130, R, 360}, {t0, t1, "time (s)"}, {0, 5.0, "distance (m)", 1},
                  "(a) The human's distance to the robot", plot::Numbers::YOnly);
  a.line(t, pelvis, kBlue, 2, "pelvis distance");
  a.line(t, body, kGreen, 2, "body–robot distance c(h, r)");
  a.legend();
  auto b = c.axes({L, 410, R, 670}, {t0, t1, "time (s)"}, {0, 11.0, "period (ticks)", 2},
                  "(b) Periods of the dominant behaviour and AVOID; activations as ticks below 1",
                  plot::Numbers::YOnly);
  if (dominant >= 0) b.steps(t, dom, kBlue, 2, "dominant period");
  b.steps(t, avo, kOrange, 2, "AVOID period");
  for (const auto& r : rows) {
    if (dominant >= 0 && r.activated[static_cast<std::size_t>(dominant)]) b.segment(r.t_s, 0, r.t_s, 0.45, kBlue);
    if (r.activated[avoid]) b.segment(r.t_s, 0.55, r.t_s, 1.0, kOrange);
  }
  b.legend();
  auto d = c.axes({L, 720, R, 900}, {t0, t1, "time (s)"}, {-1.05, 1.05, "α", 0.5},
                  "(c) Attention α and its velocity scale α_s");
  d.steps(t, alpha, kRed, 1, "α");
  d.line(t, alpha_s, kBlue, 2, "α_s");
  d.legend();
  return write_figure(c, file);
}

// α_s against the body–robot distance, every 5th tick of every run with a human
// tracked: attentional (blue), fixed-rate (grey); the attentional mean per 0.1 m bin
// as a red line.
Status plot_alpha_distance(const fs::path& file, const std::vector<std::vector<TraceRow>>& adaptive,
                         const std::vector<std::vector<TraceRow>>& fixed) {
  const int w = 1000, h = 640;
  plot::Figure c(w, h);
  c.title("Velocity scale α_s against the body–robot distance");
  auto p = c.axes({80, 50, 970, 570}, {0, 3.0, "body–robot distance c(h, r) (m)", 0.5}, {-1.05, 1.05, "α_s", 0.25});
  std::vector<double> sum(31, 0.0), count(31, 0.0);
  for (const auto* set : {&fixed, &adaptive}) {
    std::vector<double> xs, ys;
    for (const auto& rows : *set)
      for (std::size_t i = 0; i < rows.size(); i += 5) {
        const auto& r = rows[i];
        if (r.body_distance_m < 0 || r.body_distance_m > 3.0) continue;
        xs.push_back(r.body_distance_m);
        ys.push_back(r.alpha_s);
        if (set == &adaptive) {
          const auto bin = static_cast<std::size_t>(std::min(30.0, std::floor(r.body_distance_m / 0.1)));
          sum[bin] += r.alpha_s;
          count[bin] += 1;
        }
      }
    p.points(xs, ys, set == &adaptive ? kBlue : kGrey, 1.5, set == &adaptive ? "attentional, every 5th tick"
                                                                               : "fixed-rate, every 5th tick");
  }
  std::vector<double> mx, my;
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (count[k] < 3) continue;
    mx.push_back((static_cast<double>(k) + 0.5) * 0.1);
    my.push_back(sum[k] / count[k]);
  }
  p.line(mx, my, kRed, 3, "attentional mean per 0.1 m");
  p.points(mx, my, kRed, 3.5);
  p.legend();
  return write_figure(c, file);
}

// The index of a task's dominant behaviour (SPEC §4), −1 for a phase that is no task.
int dominant_index(const std::string& phase) {
  const auto state = msg::state_from_name(phase);
  if (!state || *state == msg::ExecutiveState::Idle) return -1;
  return static_cast<int>(msg::dominant_of(*state));
}

}  // namespace

std::string replay_command(const TrialOutcome& o) {
  std::string c = "heed run " + o.job.scenario_path.string() + " --inproc --lockstep --until-done --seed " +
                  std::to_string(o.job.seed);
  if (o.job.fixed_rate) c += " --attention fixed";
  for (const auto& s : o.job.sets) c += " --set " + s;
  return c;
}

namespace {

// --- pieces both reports share ------------------------------------------------------

double runs_per_minute(std::size_t runs, double wall_s) {
  return 60.0 * static_cast<double>(runs) / std::max(1e-9, wall_s);
}

// Simulated seconds of all runs, and the wall seconds their children took.
struct RunTime {
  double sim = 0, child_wall = 0;
  double sim_per_wall() const { return sim / std::max(1e-9, child_wall); }
};
RunTime run_time(const std::vector<const TrialOutcome*>& runs) {
  RunTime t;
  for (const auto* o : runs) {
    t.sim += o->sim_s;
    t.child_wall += o->wall_s;
  }
  return t;
}

// A section that has nothing to list.
Section none_section(std::string title) {
  Section s{std::move(title)};
  s.paragraphs.push_back("None.");
  return s;
}

// The section of the runs that failed: "None.", or their count, how to replay them
// (`how` ends that sentence) and `table` with a row per failed run from `row`.
Section failures_section(std::string title, const std::vector<const TrialOutcome*>& runs, const std::string& how,
                         Table table, const std::function<std::vector<std::string>(const TrialOutcome&)>& row) {
  std::vector<const TrialOutcome*> failed;
  for (const auto* o : runs)
    if (!o->success) failed.push_back(o);
  if (failed.empty()) return none_section(std::move(title));
  Section s{std::move(title)};
  s.paragraphs.push_back(std::to_string(failed.size()) + " run(s) failed. Replay one with its command (from the "
                         "source tree, or with HEED_ROOT set)" + how + ".");
  for (const auto* o : failed) table.rows.push_back(row(*o));
  s.table = std::move(table);
  return s;
}

// report.md, report.html and trials.csv.
Status write_documents(const fs::path& out, const std::string& title, const std::vector<Section>& doc,
                       const std::vector<const TrialOutcome*>& runs) {
  if (auto s = write_text(out / "report.md", markdown(title, doc)); !s) return s;
  const auto page = html(title, doc);
  if (!page) return page.status();
  if (auto s = write_text(out / "report.html", *page); !s) return s;
  return write_text(out / "trials.csv", trials_csv(runs));
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// --- the paper campaign's report ------------------------------------------------------

constexpr const char* kPaperTitle = "heed: the paper's attentional HRI experiment in simulation";

// Its figures: per phase in each mode, and every run.
struct PaperFigures {
  std::vector<PhaseSummary> adaptive, fixed;  // fixed empty without the baseline
  std::vector<const TrialOutcome*> all;
  bool baseline = false;
  RunTime time;
};

PaperFigures paper_figures(const PaperCampaign& c) {
  PaperFigures f;
  for (const auto& p : c.phases) {
    f.adaptive.push_back(summarise(c.adaptive, p));
    if (!c.fixed.empty()) f.fixed.push_back(summarise(c.fixed, p));
  }
  f.baseline = !c.fixed.empty();
  for (const auto& o : c.adaptive) f.all.push_back(&o);
  for (const auto& o : c.fixed) f.all.push_back(&o);
  f.time = run_time(f.all);
  return f;
}

Section paper_campaign_section(const PaperCampaign& c, const PaperFigures& f) {
  Section s{"Campaign"};
  s.paragraphs.push_back("The paper's second experiment (§3.2.2) with " + std::to_string(c.participants) +
                         " simulated participants (twin/participants.hpp), " + std::to_string(c.trials) +
                         " trial(s) each per phase: " + std::to_string(c.adaptive.size()) + " attentional runs" +
                         (f.baseline ? " and the same " + std::to_string(c.fixed.size()) +
                                           " scenarios with the fixed-rate baseline (`attention.fixed_rate`)"
                                     : "") +
                         ", in process, lock-step, campaign seed " + std::to_string(c.seed) + ".");
  s.paragraphs.push_back("Command: `" + c.command + "`. " + std::to_string(f.all.size()) + " runs in " +
                         fmt(c.wall_s, 1) + " s wall with " + std::to_string(c.jobs) + " at a time (" +
                         fmt(runs_per_minute(f.all.size(), c.wall_s), 1) + " runs per minute); " +
                         fmt(f.time.sim, 0) + " s simulated, " + fmt(f.time.sim_per_wall(), 1) +
                         " simulated s per wall s of one run.");
  s.paragraphs.push_back(
      "Each phase's trial is one scenario (scenarios/<name>.json): pick — a bystander watches while the robot "
      "picks the box; place — the robot picks and places it in the basket while a bystander mostly looks "
      "elsewhere; give — the robot picks the box and hands it to the participant who asks for it; receive — the "
      "participant brings the box and offers it. Only the named phase is measured in its trial.");
  return s;
}

// "mean ± sd" of the paper's Table 3, "–" for a phase it does not have.
std::string paper_pm(const PaperPhase* p, double PaperPhase::*mean, double PaperPhase::*sd) {
  return p ? fmt(p->*mean) + " ± " + fmt(p->*sd) : "–";
}

Section table3_section(const PaperFigures& f) {
  Section s{"Table 3: activations and velocity attenuation"};
  s.paragraphs.push_back("Activation rate = activations of the behaviour / attention ticks (10 ms) of the phase; "
                         "attenuation = mean(1 − α) over the phase; mean ± standard deviation over the trials that "
                         "entered the phase (n). Paper: Table 3 of the paper (5 subjects × 4 trials per phase).");
  Table t{{"phase", "n", "dominant (heed)", "dominant (paper)", "AVOID (heed)", "AVOID (paper)", "1 − α (heed)",
           "1 − α (paper)"}};
  for (const auto& p : f.adaptive) {
    const auto* pp = paper_of(p.phase);
    t.rows.push_back({p.phase, std::to_string(p.entered), pm(p.dominant),
                      paper_pm(pp, &PaperPhase::dominant, &PaperPhase::dominant_sd), pm(p.avoid),
                      paper_pm(pp, &PaperPhase::avoid, &PaperPhase::avoid_sd), pm(p.attenuation),
                      paper_pm(pp, &PaperPhase::attenuation, &PaperPhase::attenuation_sd)});
  }
  s.table = t;
  s.images.push_back({"phase_bars.png", "Per-phase means ± std: heed attentional, heed fixed-rate, the paper"});
  return s;
}

Section table4_section(const PaperFigures& f) {
  Section s{"Table 4: time and failures"};
  s.paragraphs.push_back("Time: from the task's first selection to the end of its last segment (s), over the trials "
                         "that entered the phase. Failures: trials whose phase did not complete, or whose run failed "
                         "its expectations (contact, task failure, time limit), as a share of all trials; a person "
                         "who waited out their patience and walked out before the phase completed counts as a "
                         "failure, as in the paper, and is also counted apart. The paper's "
                         "Table 4 values are not legible in the stored text of the paper, so they are not repeated here.");
  Table t{{"phase", "trials", "time s (heed)", "failures (heed)", "of which the person gave up and left"}};
  for (const auto& p : f.adaptive)
    t.rows.push_back({p.phase, std::to_string(p.trials), pm(p.time, 1),
                      fmt(100.0 * p.failure_rate(), 0) + " % (" + std::to_string(p.trials - p.succeeded) + "/" +
                          std::to_string(p.trials) + ")",
                      std::to_string(p.left)});
  s.table = t;
  return s;
}

// One row of the attentional-against-fixed-rate table.
std::vector<std::string> comparison_row(const PhaseSummary& a, const PhaseSummary& f) {
  return {a.phase,
          fmt(a.dominant.mean) + " / " + fmt(f.dominant.mean),
          fmt(a.avoid.mean) + " / " + fmt(f.avoid.mean),
          fmt(a.dominant_plus_avoid.mean, 0) + " / " + fmt(f.dominant_plus_avoid.mean, 0),
          fmt(a.activations_per_s.mean, 0) + " / " + fmt(f.activations_per_s.mean, 0),
          fmt(a.time.mean, 1) + " / " + fmt(f.time.mean, 1),
          std::to_string(a.trials - a.succeeded) + "/" + std::to_string(a.trials) + " / " +
              std::to_string(f.trials - f.succeeded) + "/" + std::to_string(f.trials),
          fmt(a.min_separation, 2) + " / " + fmt(f.min_separation, 2),
          fmt(a.min_separation_free, 2) + " / " + fmt(f.min_separation_free, 2),
          std::to_string(a.contacts) + " / " + std::to_string(f.contacts),
          std::to_string(a.touches) + " / " + std::to_string(f.touches)};
}

Section comparison_section(const PaperFigures& f) {
  Section s{"Attentional against fixed-rate"};
  s.paragraphs.push_back("The same scenarios and seeds with every behaviour sensed every tick (`--attention fixed`). "
                         "Activations = activations of the dominant behaviour and AVOID in the phase, per trial; "
                         "all/s = activations of all seven behaviours per simulated second of the run.");
  s.paragraphs.push_back(kSeparationAndContacts);
  Table t{{"phase", "dominant rate att./fixed", "AVOID rate att./fixed", "activations att./fixed",
           "all/s att./fixed", "time s att./fixed", "failures att./fixed", "min separation m att./fixed",
           "min true separation outside handovers m att./fixed", "contacts att./fixed", "touches at rest att./fixed"}};
  for (std::size_t i = 0; i < f.adaptive.size(); ++i) t.rows.push_back(comparison_row(f.adaptive[i], f.fixed[i]));
  s.table = t;
  std::string not_running;
  for (const auto& a : f.adaptive)
    if (!a.runs()) not_running += (not_running.empty() ? "" : ", ") + a.phase;
  if (!not_running.empty())
    s.after.push_back("Phases that did not complete in any attentional trial (the comparison says nothing about "
                      "them yet): " + not_running + ".");
  return s;
}

// The attentional run whose trace is shown: a successful one of the most eventful
// phase, else any that ran; nullptr when none ran.
const TrialOutcome* shown_run(const PaperCampaign& c) {
  for (const char* want : {"give", "receive", "place", "pick"})
    for (const auto& o : c.adaptive)
      if (o.job.phase == want && o.success && o.ran) return &o;
  for (const auto& o : c.adaptive)
    if (o.ran) return &o;
  return nullptr;
}

// The traces section and its plots (trace.png, alpha_distance.png); `plot_error` names
// a plot that could not be written.
Section traces_section(const fs::path& out, const PaperCampaign& c, std::string& plot_error) {
  std::vector<std::vector<TraceRow>> traces_a, traces_f;
  for (const auto& o : c.adaptive)
    if (o.ran) traces_a.push_back(read_trace_csv(o.trace_csv.string()));
  for (const auto& o : c.fixed)
    if (o.ran) traces_f.push_back(read_trace_csv(o.trace_csv.string()));
  Section s{"Traces"};
  if (const TrialOutcome* shown = shown_run(c)) {
    const auto rows = read_trace_csv(shown->trace_csv.string());
    if (auto p = plot_trace(out / "trace.png", rows, dominant_index(shown->job.phase),
                            "Trial " + shown->job.name + " (attentional, seed " + std::to_string(shown->job.seed) + ")");
        !p)
      plot_error = p.message();
    s.images.push_back({"trace.png", "Fig. 6-style trace of " + shown->job.name +
                                         ": executive state, the human's distances, the periods and activations of "
                                         "the dominant behaviour and AVOID, α and α_s"});
  }
  if (auto p = plot_alpha_distance(out / "alpha_distance.png", traces_a, traces_f); !p) plot_error = p.message();
  s.images.push_back({"alpha_distance.png", "The speed profile α_s against the human's distance to the robot, every run"});
  s.paragraphs.push_back("Raw data: `trials.csv` (one row per run), `runs/*.json` (each run's `heed run --json` "
                         "object), `traces/*.csv` (one row per attention tick), `logs/*.log` (each run's events), "
                         "`scenarios/*.json` (each trial's scenario), `mcap/*.mcap` (each run's topics).");
  return s;
}

Section paper_runs_section(const std::vector<const TrialOutcome*>& all, const json& mcap) {
  Section s{"Runs"};
  s.paragraphs.push_back("Every run with its result and its MCAP log.");
  const auto para = mcap_paragraph(mcap);
  if (!para.empty()) s.paragraphs.push_back(para);
  Table t{{"run", "mode", "seed", "result", "min separation m", "contacts", "touches at rest", "MCAP"}};
  for (const auto* o : all)
    t.rows.push_back({o->job.name, mode_name(*o), std::to_string(o->job.seed), o->success ? "ok" : "FAIL: " + o->failure,
                      o->min_separation_m ? fmt(*o->min_separation_m, 3) : "–", std::to_string(o->contacts),
                      std::to_string(o->touches_at_rest), mcap_link(*o)});
  s.table = t;
  return s;
}

json phase_json(const PhaseSummary& p) {
  json failures = json::array();
  for (const auto* o : p.failures)
    failures.push_back({{"run", o->job.name}, {"seed", o->job.seed}, {"why", o->failure}, {"replay", replay_command(*o)},
                        {"mcap", mcap_rel(*o)}});
  return json{{"trials", p.trials},
              {"entered", p.entered},
              {"succeeded", p.succeeded},
              {"failures", p.trials - p.succeeded},
              {"failure_rate", number_or_null(p.failure_rate())},
              {"contacts", p.contacts},
              {"touches_at_rest", p.touches},
              {"failures_person_left", p.left},
              {"min_true_separation_free_m", number_or_null(p.min_separation_free)},
              {"dominant_rate", stat_json(p.dominant)},
              {"avoid_rate", stat_json(p.avoid)},
              {"attenuation", stat_json(p.attenuation)},
              {"time_s", stat_json(p.time)},
              {"dominant_plus_avoid_activations", stat_json(p.dominant_plus_avoid)},
              {"activations_per_s", stat_json(p.activations_per_s)},
              {"min_separation_m", number_or_null(p.min_separation)},
              {"failed_runs", failures}};
}

// summary.json of the paper campaign: what tests and scripts read.
json paper_summary(const PaperCampaign& c, const PaperFigures& f, const json& mcap) {
  json summary{{"campaign", "paper"},
               {"participants", c.participants},
               {"trials", c.trials},
               {"seed", c.seed},
               {"runs", f.all.size()},
               {"wall_s", c.wall_s},
               {"jobs", c.jobs},
               {"runs_per_minute", runs_per_minute(f.all.size(), c.wall_s)},
               {"simulated_s", f.time.sim},
               {"sim_s_per_wall_s_of_a_run", f.time.sim_per_wall()},
               {"phases", c.phases},
               {"pfl", pfl_json(f.all)},
               {"mcap", mcap}};
  json paper = json::object();
  for (const auto& p : kPaper)
    paper[p.phase] = {{"dominant_rate", {p.dominant, p.dominant_sd}},
                      {"avoid_rate", {p.avoid, p.avoid_sd}},
                      {"attenuation", {p.attenuation, p.attenuation_sd}}};
  summary["paper_table3"] = paper;
  json adaptive = json::object(), fixed = json::object();
  for (const auto& p : f.adaptive) adaptive[p.phase] = phase_json(p);
  for (const auto& p : f.fixed) fixed[p.phase] = phase_json(p);
  summary["adaptive"] = adaptive;
  if (f.baseline) summary["fixed"] = fixed;
  return summary;
}

}  // namespace

Status write_paper_report(const fs::path& out, const PaperCampaign& c) {
  fs::create_directories(out);
  const PaperFigures f = paper_figures(c);
  std::vector<Section> doc{paper_campaign_section(c, f), table3_section(f), table4_section(f)};
  if (f.baseline) doc.push_back(comparison_section(f));
  doc.push_back(failures_section("Failures", f.all, "", Table{{"run", "mode", "seed", "why", "replay", "MCAP"}},
                                 [](const TrialOutcome& o) -> std::vector<std::string> {
                                   return {o.job.name, mode_name(o), std::to_string(o.job.seed), o.failure,
                                           "`" + replay_command(o) + "`", mcap_link(o)};
                                 }));
  std::string plot_error;
  if (auto p = plot_phase_bars(out / "phase_bars.png", f.adaptive, f.fixed); !p) plot_error = p.message();
  doc.push_back(traces_section(out, c, plot_error));
  for (auto& section : pfl_sections(f.all)) doc.push_back(std::move(section));
  const json mcap = mcap_json(f.all);
  doc.push_back(paper_runs_section(f.all, mcap));
  if (auto s = write_documents(out, kPaperTitle, doc, f.all); !s) return s;
  if (auto s = write_text(out / "summary.json", paper_summary(c, f, mcap).dump(2) + "\n"); !s) return s;
  if (!plot_error.empty()) return Error{plot_error};
  return {};
}

namespace {

// --- the safety sweep's report --------------------------------------------------------

// A failure's reason with its numbers replaced by '#', so that runs failing the same
// way fall in one row.
std::string reason_class(const std::string& failure) {
  std::string why;
  bool digits = false;
  for (char ch : failure) {
    const bool d = (ch >= '0' && ch <= '9') || (digits && ch == '.');
    if (d && !digits) why += '#';
    if (!d) why += ch;
    digits = d;
  }
  return why;
}

// The figures of one scenario family.
struct Family {
  int runs = 0, successes = 0, with_contact = 0;
  std::int64_t contacts = 0, demands = 0;
  double min_sep = std::nan("");
};

// The sweep's figures over its runs.
struct SafetyFigures {
  std::vector<const TrialOutcome*> all, touched;
  std::vector<double> seps, free_seps;
  std::int64_t contacts = 0, touches = 0, demands = 0, stop_events = 0;
  std::size_t ok = 0, safety_bad = 0, with_contact = 0, with_touch = 0, not_finished = 0, with_stop = 0;
  std::map<std::string, Family> by_family;
  std::map<std::string, int> by_reason;  // failures by reason_class
  RunTime time;
};

void add_to_family(Family& f, const TrialOutcome& o) {
  ++f.runs;
  if (o.success) ++f.successes;
  if (o.contacts > 0) ++f.with_contact;
  f.contacts += o.contacts;
  f.demands += o.stop_demands;
  if (o.min_separation_m) f.min_sep = std::fmin(f.min_sep, *o.min_separation_m);  // NaN: none yet
}

SafetyFigures safety_figures(const SafetyCampaign& c) {
  SafetyFigures f;
  for (const auto& o : c.runs) f.all.push_back(&o);
  for (const auto* o : f.all) {
    if (o->min_separation_m) f.seps.push_back(*o->min_separation_m);
    if (o->min_separation_free_m) f.free_seps.push_back(*o->min_separation_free_m);
    f.contacts += o->contacts;
    f.touches += o->touches_at_rest;
    if (o->touches_at_rest > 0) {
      ++f.with_touch;
      f.touched.push_back(o);
    }
    f.demands += o->stop_demands;
    f.stop_events += o->protective_stop_events;
    if (o->success) ++f.ok;
    if (o->safety_checked && !o->safety_ok) ++f.safety_bad;
    if (o->contacts > 0) ++f.with_contact;
    if (!o->crash.empty() || !o->ran) ++f.not_finished;
    if (o->stop_demands > 0 || o->protective_stop_events > 0) ++f.with_stop;
    add_to_family(f.by_family[o->job.participant], *o);
    if (!o->success) ++f.by_reason[reason_class(o->failure)];
  }
  f.time = run_time(f.all);
  return f;
}

// The sweep's figures as rows of (figure, value).
std::vector<std::vector<std::string>> sweep_rows(const SafetyFigures& f) {
  const Stat st = stat(f.seps), fst = stat(f.free_seps);
  const double n = static_cast<double>(f.all.size());
  return {{"contacts beyond ISO/TS 15066's limits or clamping (must be 0)", std::to_string(f.contacts)},
          {"runs with a contact", std::to_string(f.with_contact)},
          {"touches of the arm at rest (a person moving into it, < 0.05 m/s)", std::to_string(f.touches)},
          {"runs with a touch at rest", std::to_string(f.with_touch)},
          {"runs whose safety invariants failed", std::to_string(f.safety_bad)},
          {"runs that did not finish (crash, timeout)", std::to_string(f.not_finished)},
          {"success rate", fmt(100.0 * static_cast<double>(f.ok) / std::max<double>(1, n), 1) + " % (" +
                               std::to_string(f.ok) + "/" + std::to_string(f.all.size()) + ")"},
          {"protective stop demands (separation monitor)", std::to_string(f.demands)},
          {"protective stop events (controller)", std::to_string(f.stop_events)},
          {"runs with a protective stop", std::to_string(f.with_stop)},
          {"minimum separation m: min", fmt(st.min, 3)},
          {"minimum separation m: 5th percentile", fmt(percentile(f.seps, 0.05), 3)},
          {"minimum separation m: median", fmt(percentile(f.seps, 0.5), 3)},
          {"minimum separation m: mean ± std", pm(st, 3)},
          {"minimum separation m: max", fmt(st.max, 3)},
          {"minimum true separation outside handovers m: min", fmt(fst.min, 3)},
          {"minimum true separation outside handovers m: 5th percentile", fmt(percentile(f.free_seps, 0.05), 3)},
          {"minimum true separation outside handovers m: median", fmt(percentile(f.free_seps, 0.5), 3)}};
}

Section sweep_section(const SafetyCampaign& c, const SafetyFigures& f) {
  Section s{"Sweep"};
  s.paragraphs.push_back(std::to_string(f.all.size()) + " runs with randomised seeds (campaign seed " +
                         std::to_string(c.seed) + "), in process, lock-step: the starter scenarios with their "
                         "humans' timelines jittered by the run's seed (±1 s, ±25 % speed), and participant trials "
                         "of every phase. Command: `" + c.command + "`; " + fmt(c.wall_s, 1) + " s wall, " +
                         fmt(runs_per_minute(f.all.size(), c.wall_s), 1) + " runs per minute, " +
                         fmt(f.time.sim_per_wall(), 1) + " simulated s per wall s of a run.");
  Table t{{"figure", "value"}};
  t.rows = sweep_rows(f);
  s.paragraphs.push_back(kSeparationAndContacts);
  s.table = t;
  return s;
}

Section touches_section(const SafetyFigures& f) {
  const std::string title = "Touches of the arm at rest";
  if (f.touched.empty()) return none_section(title);
  Section s{title};
  Table t{{"run", "seed", "touches", "result", "replay", "MCAP"}};
  for (const auto* o : f.touched)
    t.rows.push_back({o->job.name, std::to_string(o->job.seed), std::to_string(o->touches_at_rest),
                      o->success ? "ok" : "FAIL: " + o->failure, "`" + replay_command(*o) + "`", mcap_link(*o)});
  s.table = t;
  return s;
}

Section separation_section(const SafetyFigures& f) {
  Section s{"Minimum separation distribution"};
  Table t{{"minimum separation (m)", "runs"}};
  const double edges[] = {0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 1e9};
  for (std::size_t k = 0; k + 1 < std::size(edges); ++k) {
    const auto n =
        std::count_if(f.seps.begin(), f.seps.end(), [&](double v) { return v >= edges[k] && v < edges[k + 1]; });
    t.rows.push_back({"[" + fmt(edges[k]) + ", " + (edges[k + 1] > 1e8 ? std::string("∞") : fmt(edges[k + 1])) + ")",
                      std::to_string(n)});
  }
  s.table = t;
  return s;
}

Section families_section(const SafetyFigures& f) {
  Section s{"By scenario family"};
  Table t{{"family", "runs", "successes", "runs with a contact", "contacts", "stop demands", "min separation m"}};
  for (const auto& [family, g] : f.by_family)
    t.rows.push_back({family, std::to_string(g.runs), std::to_string(g.successes), std::to_string(g.with_contact),
                      std::to_string(g.contacts), std::to_string(g.demands), fmt(g.min_sep, 3)});
  s.table = t;
  return s;
}

Section reasons_section(const SafetyFigures& f) {
  const std::string title = "Failures by reason";
  if (f.by_reason.empty()) return none_section(title);
  Section s{title};
  s.paragraphs.push_back("The failing runs grouped by their reason (numbers shown as #).");
  std::vector<std::pair<std::string, int>> rows(f.by_reason.begin(), f.by_reason.end());
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  Table t{{"reason", "runs"}};
  for (const auto& [why, n] : rows) t.rows.push_back({why, std::to_string(n)});
  s.table = t;
  return s;
}

Section mcap_section(const json& mcap) {
  const auto para = mcap_paragraph(mcap);
  Section s{"MCAP logs"};
  s.paragraphs.push_back(para.empty() ? std::string("None written (`--mcap none`, or no run failed with `--mcap failed`).")
                                      : para);
  return s;
}

json failed_runs_json(const std::vector<const TrialOutcome*>& all) {
  json failed = json::array();
  for (const auto* o : all)
    if (!o->success)
      failed.push_back({{"run", o->job.name}, {"seed", o->job.seed}, {"why", o->failure}, {"replay", replay_command(*o)},
                        {"contacts", o->contacts},
                        {"min_separation_m", o->min_separation_m ? json(*o->min_separation_m) : json(nullptr)},
                        {"mcap", mcap_rel(*o)}});
  return failed;
}

json families_json(const std::map<std::string, Family>& by_family) {
  json families = json::object();
  for (const auto& [family, f] : by_family)
    families[family] = {{"runs", f.runs}, {"successes", f.successes}, {"runs_with_contact", f.with_contact},
                        {"contacts", f.contacts}, {"stop_demands", f.demands},
                        {"min_separation_m", number_or_null(f.min_sep)}};
  return families;
}

// summary.json of the sweep.
json safety_summary(const SafetyCampaign& c, const SafetyFigures& f, const json& mcap) {
  json reasons = json::object();
  for (const auto& [why, n] : f.by_reason) reasons[why] = n;
  const auto share = [&f](std::size_t k) {
    return f.all.empty() ? json(nullptr) : json(static_cast<double>(k) / static_cast<double>(f.all.size()));
  };
  const auto percentile_or_null = [&f](double q) { return f.seps.empty() ? json(nullptr) : json(percentile(f.seps, q)); };
  return json{{"campaign", "safety"},
              {"runs", f.all.size()},
              {"seed", c.seed},
              {"wall_s", c.wall_s},
              {"contacts", f.contacts},
              {"touches_at_rest", f.touches},
              {"runs_with_touch_at_rest", f.with_touch},
              {"min_true_separation_free_m", stat_json(stat(f.free_seps))},
              {"safety_invariant_failures", f.safety_bad},
              {"successes", f.ok},
              {"success_rate", share(f.ok)},
              {"protective_stop_demands", f.demands},
              {"protective_stop_events", f.stop_events},
              {"min_separation_m", stat_json(stat(f.seps))},
              {"min_separation_m_percentiles", {{"p5", percentile_or_null(0.05)}, {"p50", percentile_or_null(0.5)}}},
              {"runs_with_contact", f.with_contact},
              {"runs_not_finished", f.not_finished},
              {"runs_with_protective_stop", f.with_stop},
              {"families", families_json(f.by_family)},
              {"failures_by_reason", reasons},
              {"pfl", pfl_json(f.all)},
              {"mcap", mcap},
              {"failed_runs", failed_runs_json(f.all)}};
}

}  // namespace

Status write_safety_report(const fs::path& out, const SafetyCampaign& c) {
  fs::create_directories(out);
  const SafetyFigures f = safety_figures(c);
  std::vector<Section> doc{sweep_section(c, f), touches_section(f), separation_section(f), families_section(f),
                           reasons_section(f)};
  doc.push_back(failures_section(
      "Failing seeds", f.all, ", or its MCAP log with `heed replay`",
      Table{{"run", "seed", "why", "contacts", "min separation m", "replay", "MCAP"}},
      [](const TrialOutcome& o) -> std::vector<std::string> {
        return {o.job.name, std::to_string(o.job.seed), o.failure, std::to_string(o.contacts),
                o.min_separation_m ? fmt(*o.min_separation_m, 3) : "–", "`" + replay_command(o) + "`", mcap_link(o)};
      }));
  for (auto& section : pfl_sections(f.all)) doc.push_back(std::move(section));
  const json mcap = mcap_json(f.all);
  doc.push_back(mcap_section(mcap));
  if (auto s = write_documents(out, "heed: safety sweep", doc, f.all); !s) return s;
  return write_text(out / "summary.json", safety_summary(c, f, mcap).dump(2) + "\n");
}

}  // namespace heed::eval

// heed eval paper, short form, driven as a user drives it (through the heed binary):
// a campaign of one participant and one trial per phase in both attention modes runs,
// its report directory is complete and its numbers are finite, every failure is
// listed with its seed and a replay command, and the attentional mode activates the
// behaviours less than the fixed-rate baseline on every phase that completes, with no
// more failures and no contact. Every run has its MCAP log (mcap/<run>.mcap, linked
// from the report), readable with heed's reader and with @mcap/core, with the
// channels a replay needs and messages on each.
//
// Phases whose attentional trial does not complete (give/receive while the
// controller's handover is being finished) are left out of the comparison; the test
// prints which ones, and the report says so too. Lock-step runs: the numbers do not
// depend on the machine's load, only the wall time does (generous timeout).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "heed/mcap/mcap.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool finite_or_null(const json& v) { return v.is_null() || (v.is_number() && std::isfinite(v.get<double>())); }

// The channels a replay of a trial needs (mcap_trial_recorder.hpp), each with messages.
constexpr const char* kTrialChannels[] = {"heed/JointState",     "heed/WorldTruth", "heed/SpatialFacts",
                                          "heed/AttentionState", "heed/Event",      "heed/ScenarioStatus",
                                          "heed/HumanSkeleton"};

void check_mcap_logs(const fs::path& out, const json& summary, const std::string& md) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(out / "mcap"))
    if (e.path().extension() == ".mcap") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files.size(), summary["runs"].get<std::size_t>()) << "one MCAP log per run";
  EXPECT_EQ(summary["mcap"]["files"].get<std::size_t>(), files.size());
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    EXPECT_NE(md.find("mcap/" + f.filename().string()), std::string::npos) << "linked from report.md";
    heed::mcap::Reader reader;
    ASSERT_TRUE(reader.open(f).ok());
    std::map<std::string, int> per_topic;
    while (auto m = reader.next()) ++per_topic[reader.channels().at(m->channel_id).topic];
    EXPECT_TRUE(reader.complete()) << reader.stop_reason();
    for (const char* ch : kTrialChannels) EXPECT_GT(per_topic[ch], 0) << ch;
    EXPECT_EQ(per_topic.count("heed/Clock"), 0u);
  }
  // And with @mcap/core, the reader Foxglove's tools use (node, zstd and the npm
  // packages come from deploy/install-deps.sh).
  std::string cmd = "HEED_WEB_DIR=" + std::string(HEED_WEB_DIR) + " node " + HEED_MCAP_READ_MJS;
  for (const auto& f : files) cmd += " " + f.string();
  cmd += " > " + (out / "mcap_read.jsonl").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream lines(out / "mcap_read.jsonl");
  std::size_t n = 0;
  for (std::string line; std::getline(lines, line);) {
    const json r = json::parse(line);
    SCOPED_TRACE(r["file"].get<std::string>());
    ++n;
    EXPECT_EQ(r["error"].get<std::string>(), "");
    EXPECT_GT(r["messages"].get<long>(), 0);
    for (const char* ch : kTrialChannels) EXPECT_GT(r["per_topic"].value(ch, 0), 0) << ch;
  }
  EXPECT_EQ(n, files.size());
}

TEST(EvalPaper, ShortCampaignReportAndAttentionAgainstFixedRate) {
  const fs::path out = fs::temp_directory_path() / ("heed-eval-test-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const long seed = 1;
  std::printf("campaign seed %ld, report %s\n", seed, out.c_str());
  const std::string cmd = std::string(HEED_BIN) + " eval paper --participants 1 --trials 1 --seed " +
                          std::to_string(seed) + " --jobs 2 --timeout 600 --out " + out.string() + " 2>&1";
  std::printf("%s\n", cmd.c_str());
  ASSERT_EQ(std::system(cmd.c_str()), 0);

  // The report directory.
  for (const char* f : {"report.md", "report.html", "trials.csv", "summary.json", "phase_bars.png", "trace.png",
                        "alpha_distance.png"})
    EXPECT_TRUE(fs::exists(out / f) && fs::file_size(out / f) > 0) << f;
  const std::string md = read(out / "report.md");
  for (const char* heading : {"Table 3", "Table 4", "Attentional against fixed-rate", "Failures",
                              "Contacts judged by ISO/TS 15066", "ISO/TS 15066 violations"})
    EXPECT_NE(md.find(heading), std::string::npos) << heading;
  for (const char* paper : {"0.28 ± 0.15", "0.61 ± 0.25", "0.45 ± 0.17", "0.59 ± 0.20"})
    EXPECT_NE(md.find(paper), std::string::npos) << "paper value " << paper;
  const std::string html = read(out / "report.html");
  EXPECT_NE(html.find("<table>"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"phase_bars.png\""), std::string::npos);
  EXPECT_NE(html.find("<th align=\"right\">"), std::string::npos);  // md4c's numeric columns
  // One CSV row per run: 4 phases × 2 modes, plus the header.
  const std::string csv = read(out / "trials.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8);

  const json s = json::parse(read(out / "summary.json"));
  ASSERT_EQ(s["runs"].get<int>(), 8);
  ASSERT_TRUE(s.contains("fixed"));
  std::vector<std::string> compared, left_out;
  for (const char* phase : {"pick", "give", "place", "receive"}) {
    SCOPED_TRACE(phase);
    const auto& a = s["adaptive"][phase];
    const auto& f = s["fixed"][phase];
    for (const auto* m : {&a, &f}) {
      for (const char* k : {"dominant_rate", "avoid_rate", "attenuation", "time_s", "dominant_plus_avoid_activations"})
        for (const char* v : {"mean", "std"}) EXPECT_TRUE(finite_or_null((*m)[k][v])) << k << "." << v;
      EXPECT_TRUE(finite_or_null((*m)["min_separation_m"]));
      EXPECT_EQ((*m)["trials"].get<int>(), 1);
      // Every failure is listed with its seed and a replay command.
      EXPECT_EQ((*m)["failed_runs"].size(), (*m)["failures"].get<std::size_t>());
      for (const auto& fr : (*m)["failed_runs"]) {
        EXPECT_TRUE(fr["seed"].is_number_integer());
        EXPECT_NE(fr["replay"].get<std::string>().find("--seed " + std::to_string(fr["seed"].get<long>())),
                  std::string::npos);
        EXPECT_NE(md.find(fr["run"].get<std::string>()), std::string::npos);
      }
    }
    // The fixed-rate baseline senses every behaviour every tick.
    if (f["entered"].get<int>() > 0) {
      EXPECT_GT(f["dominant_rate"]["mean"].get<double>(), 0.99);
      EXPECT_GT(f["avoid_rate"]["mean"].get<double>(), 0.99);
    }
    if (a["succeeded"].get<int>() == 0) {
      left_out.push_back(phase);
      continue;
    }
    compared.push_back(phase);
    const double a_dom = a["dominant_rate"]["mean"].get<double>(), f_dom = f["dominant_rate"]["mean"].get<double>();
    const double a_av = a["avoid_rate"]["mean"].get<double>(), f_av = f["avoid_rate"]["mean"].get<double>();
    std::printf("%-8s dominant %.3f vs %.3f, AVOID %.3f vs %.3f, all/s %.0f vs %.0f, failures %d vs %d\n", phase, a_dom,
                f_dom, a_av, f_av, a["activations_per_s"]["mean"].get<double>(),
                f["activations_per_s"]["mean"].get<double>(), a["failures"].get<int>(), f["failures"].get<int>());
    EXPECT_LT(a_dom, f_dom);
    EXPECT_LT(a_av, f_av);
    EXPECT_LT(a["activations_per_s"]["mean"].get<double>(), f["activations_per_s"]["mean"].get<double>());
    EXPECT_LE(a["failures"].get<int>(), f["failures"].get<int>());
    EXPECT_EQ(a["contacts"].get<int>(), 0);  // with the arm moving; touches at rest are counted apart
    EXPECT_GE(a["touches_at_rest"].get<int>(), 0);
  }
  std::string list;
  for (const auto& p : left_out) list += " " + p;
  std::printf("compared phases: %zu; left out (no attentional trial completed):%s\n", compared.size(),
              list.empty() ? " none" : list.c_str());
  // Pick and place complete in process today; the comparison must cover them.
  EXPECT_GE(compared.size(), 2u);
  check_mcap_logs(out, s, md);
  fs::remove_all(out);
}

// heed eval safety, short form (4 seeds: the first four starter scenarios with jittered
// timelines): the report has every figure the safety report carries (contacts, minimum
// separation distribution, protective stops, success rate, failures with seeds and a
// replay command), the per-family and per-reason tables add up, and with the default
// --mcap failed exactly the failed runs keep their MCAP log. Contacts and failures are
// not asserted here (the 1,000-seed sweep measures them).
TEST(EvalSafety, ShortSweepReportIsComplete) {
  const fs::path out = fs::temp_directory_path() / ("heed-eval-safety-test-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(HEED_BIN) + " eval safety --seeds 4 --seed 1 --jobs 2 --timeout 600 --quiet --out " +
                          out.string() + " 2>&1";
  std::printf("%s\n", cmd.c_str());
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc) && (WEXITSTATUS(rc) == 0 || WEXITSTATUS(rc) == 1)) << rc;  // 1: a contact
  const std::string md = read(out / "report.md");
  for (const char* heading : {"## Sweep", "## Minimum separation distribution", "## By scenario family",
                              "## Failures by reason", "## Failing seeds", "## Contacts judged by ISO/TS 15066",
                              "## ISO/TS 15066 violations", "## MCAP logs"})
    EXPECT_NE(md.find(heading), std::string::npos) << heading;
  for (const char* row : {"contacts beyond ISO/TS 15066's limits or clamping (must be 0)", "runs with a contact",
                          "touches of the arm at rest", "success rate", "protective stop demands",
                          "runs with a protective stop", "minimum separation m: median",
                          "minimum true separation outside handovers m: median"})
    EXPECT_NE(md.find(row), std::string::npos) << row;
  const json s = json::parse(read(out / "summary.json"));
  ASSERT_EQ(s["runs"].get<int>(), 4);
  EXPECT_EQ((rc == 0), s["contacts"].get<long>() == 0);
  EXPECT_GE(s["touches_at_rest"].get<long>(), 0);
  // The PFL summary: its violations are the contacts that fail.
  ASSERT_TRUE(s.contains("pfl")) << s.dump();
  EXPECT_EQ(s["pfl"]["violations"].size(), static_cast<std::size_t>(s["contacts"].get<long>()));
  EXPECT_TRUE(finite_or_null(s["min_true_separation_free_m"]["mean"]));
  EXPECT_NE(md.find("## Touches of the arm at rest"), std::string::npos);
  for (const char* k : {"mean", "std"}) EXPECT_TRUE(finite_or_null(s["min_separation_m"][k])) << k;
  EXPECT_TRUE(finite_or_null(s["min_separation_m_percentiles"]["p50"]));
  const int failed = 4 - s["successes"].get<int>();
  ASSERT_EQ(s["failed_runs"].size(), static_cast<std::size_t>(failed));
  int by_reason = 0, by_family = 0;
  for (const auto& [why, n] : s["failures_by_reason"].items()) by_reason += n.get<int>();
  for (const auto& [family, f] : s["families"].items()) by_family += f["runs"].get<int>();
  EXPECT_EQ(by_reason, failed);
  EXPECT_EQ(by_family, 4);
  for (const auto& fr : s["failed_runs"]) {
    EXPECT_NE(fr["replay"].get<std::string>().find("--seed " + std::to_string(fr["seed"].get<long>())), std::string::npos);
    EXPECT_NE(md.find(fr["run"].get<std::string>()), std::string::npos);
  }
  // --mcap failed (the sweep's default): the failed runs' logs only.
  EXPECT_EQ(s["mcap"]["files"].get<int>(), failed);
  for (const auto& fr : s["failed_runs"]) {
    const auto rel = fr["mcap"].get<std::string>();
    ASSERT_FALSE(rel.empty()) << fr["run"];
    heed::mcap::Reader reader;
    ASSERT_TRUE(reader.open(out / rel).ok()) << rel;
    long n = 0;
    while (reader.next()) ++n;
    EXPECT_TRUE(reader.complete()) << rel << ": " << reader.stop_reason();
    EXPECT_GT(n, 0) << rel;
  }
  std::size_t files = 0;
  if (fs::exists(out / "mcap"))
    for (const auto& e : fs::directory_iterator(out / "mcap")) files += e.path().extension() == ".mcap" ? 1 : 0;
  EXPECT_EQ(files, static_cast<std::size_t>(failed));
  std::printf("%d of 4 runs failed, %ld contact(s)\n", failed, s["contacts"].get<long>());
  fs::remove_all(out);
}

}  // namespace

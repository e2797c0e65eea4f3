// heed eval paper | safety | mirror: the command line of the evaluation campaigns
// (heed::eval runs them and writes their reports).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "heed/core/config.hpp"
#include "heed/eval/campaign.hpp"
#include "heed/eval/mirror_campaign.hpp"

namespace heed::cli {
namespace {

// The parameter file with every --set applied; the message (and exit code 2) if one
// is refused.
std::optional<config::Config> load_config(const char* who, const std::string& file,
                                          const std::vector<std::string>& sets) {
  config::Config config;
  try {
    config = file.empty() ? config::Config::load_default() : config::Config::load(file);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", who, e.what());
    return std::nullopt;
  }
  for (const auto& s : sets)
    if (auto err = config.set(s)) {
      std::fprintf(stderr, "%s: --set %s: %s\n", who, s.c_str(), err->c_str());
      return std::nullopt;
    }
  return config;
}

constexpr const char* kUsage =
    "usage: heed eval paper  [--trials N] [--participants N] [--phases LIST] [--no-baseline] [options]\n"
    "       heed eval safety --seeds N [options]\n"
    "       heed eval mirror [--levels LIST] [--scenario NAME] [--duration S] (heed eval mirror --help)\n"
    "\n"
    "paper:  the paper's second experiment (sect. 3.2.2) with five simulated participants,\n"
    "        N trials each per phase (pick, give, place, receive), attentional and fixed-rate;\n"
    "        writes report.md, report.html, trials.csv, summary.json, PNG plots, per-run\n"
    "        traces, logs and scenarios into --out.\n"
    "safety: N randomised seeds over every scenario (starter scenarios with jittered\n"
    "        timelines, and participant trials): contacts, minimum separation, protective\n"
    "        stops, success rate, the seeds of every failure with the command to replay it.\n"
    "\n"
    "options:\n"
    "  --trials N         trials per participant and phase (paper; default 4)\n"
    "  --participants N   the first N of the five participants (paper; default 5)\n"
    "  --phases LIST      comma-separated subset of pick,give,place,receive (default all)\n"
    "  --no-baseline      skip the fixed-rate campaign\n"
    "  --mcap MODE        MCAP log per run in DIR/mcap/: all, failed (kept only for the\n"
    "                     runs that failed) or none (default: paper all, safety failed)\n"
    "  --no-mcap          the same as --mcap none\n"
    "  --mcap-rate HZ     the 1 kHz topics (joint state, commands) thinned to HZ (default 100)\n"
    "  --seeds N          runs of the safety sweep (default 1000)\n"
    "  --seed N           the campaign's seed (default 1)\n"
    "  --jobs N           runs at once (default 2)\n"
    "  --out DIR          report directory (default eval-paper / eval-safety)\n"
    "  --config FILE      parameter file (default config/heed.json)\n"
    "  --set KEY=VALUE    override a parameter (repeatable)\n"
    "  --timeout S        wall-clock limit of one run (default 900)\n"
    "  --quiet            no progress bar\n";

struct EvalArgs {
  std::string what;
  eval::CampaignOptions options;
  std::string config_file;
  std::vector<std::string> sets;
};

std::optional<EvalArgs> parse_args(int argc, char** argv, std::string& error) {
  EvalArgs args;
  auto& a = args.options;
  for (int i = 0; i < argc; ++i) a.command += (i ? " " : "heed ") + std::string(argv[i]);
  if (argc < 2) {
    error = "heed eval: which campaign? paper | safety | mirror";
    return std::nullopt;
  }
  args.what = argv[1];
  auto value = [&](int& i, const char* flag) -> std::optional<std::string> {
    if (i + 1 >= argc) {
      error = std::string("heed eval: ") + flag + " needs a value";
      return std::nullopt;
    }
    return std::string(argv[++i]);
  };
  auto integer = [&](int& i, const char* flag, long lo, long hi) -> std::optional<long> {
    auto v = value(i, flag);
    if (!v) return std::nullopt;
    char* end = nullptr;
    const long n = std::strtol(v->c_str(), &end, 10);
    if (end == v->c_str() || *end != '\0' || n < lo || n > hi) {
      error = "heed eval: " + std::string(flag) + " = '" + *v + "': expected an integer in [" + std::to_string(lo) +
              ", " + std::to_string(hi) + "]";
      return std::nullopt;
    }
    return n;
  };
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--trials") {
      auto n = integer(i, "--trials", 1, 1000);
      if (!n) return std::nullopt;
      a.trials = static_cast<int>(*n);
    } else if (arg == "--participants") {
      auto n = integer(i, "--participants", 1, 5);
      if (!n) return std::nullopt;
      a.participants = static_cast<int>(*n);
    } else if (arg == "--seeds") {
      auto n = integer(i, "--seeds", 1, 1000000);
      if (!n) return std::nullopt;
      a.seeds = static_cast<int>(*n);
    } else if (arg == "--seed") {
      auto n = integer(i, "--seed", 0, 2147483647);
      if (!n) return std::nullopt;
      a.seed = static_cast<std::uint64_t>(*n);
    } else if (arg == "--jobs") {
      auto n = integer(i, "--jobs", 1, 64);
      if (!n) return std::nullopt;
      a.jobs = static_cast<int>(*n);
    } else if (arg == "--timeout") {
      auto n = integer(i, "--timeout", 1, 86400);
      if (!n) return std::nullopt;
      a.timeout_s = static_cast<double>(*n);
    } else if (arg == "--phases") {
      auto v = value(i, "--phases");
      if (!v) return std::nullopt;
      a.phases.clear();
      std::stringstream ss(*v);
      std::string p;
      while (std::getline(ss, p, ',')) {
        if (p != "pick" && p != "give" && p != "place" && p != "receive") {
          error = "heed eval: --phases: '" + p + "': expected pick, give, place or receive";
          return std::nullopt;
        }
        a.phases.push_back(p);
      }
    } else if (arg == "--mcap") {
      auto v = value(i, "--mcap");
      if (!v) return std::nullopt;
      if (*v != "all" && *v != "failed" && *v != "none") {
        error = "heed eval: --mcap: '" + *v + "': expected all, failed or none";
        return std::nullopt;
      }
      a.mcap = *v;
    } else if (arg == "--no-mcap") {
      a.mcap = "none";
    } else if (arg == "--mcap-rate") {
      auto n = integer(i, "--mcap-rate", 0, 1000);
      if (!n) return std::nullopt;
      a.mcap_rate_hz = static_cast<double>(*n);
    } else if (arg == "--no-baseline") {
      a.baseline = false;
    } else if (arg == "--quiet") {
      a.quiet = true;
    } else if (arg == "--out") {
      auto v = value(i, "--out");
      if (!v) return std::nullopt;
      a.out = *v;
    } else if (arg == "--config") {
      auto v = value(i, "--config");
      if (!v) return std::nullopt;
      args.config_file = *v;
    } else if (arg == "--set") {
      auto v = value(i, "--set");
      if (!v) return std::nullopt;
      args.sets.push_back(*v);
    } else {
      error = "heed eval: unknown option '" + arg + "'";
      return std::nullopt;
    }
  }
  if (a.out.empty()) a.out = "eval-" + args.what;
  return args;
}

constexpr const char* kMirrorUsage =
    "usage: heed eval mirror [--levels LIST] [--scenario NAME|FILE] [--seed N] [--duration S]\n"
    "                        [--out DIR] [--config FILE] [--set KEY=VALUE] [--quiet]\n"
    "\n"
    "Side-by-side runs: for each perturbation level L, the scenario in process and in lock\n"
    "step, its sim twin playing the robot with twin.perturbation.level = L (link masses,\n"
    "joint friction, command latency, sensor noise: twin.perturbation.*), beside a mirror\n"
    "twin with the unperturbed model that predicts each next twin.mirror.horizon_s open\n"
    "loop. Reports the divergence per level: joint error, end-effector error, error of\n"
    "the predicted minimum separation (mean, p95, max over the 100 ms windows).\n"
    "\n"
    "options:\n"
    "  --levels LIST      comma-separated perturbation levels (default 0,0.5,1,2)\n"
    "  --scenario NAME    scenario name or file (default pick-and-give)\n"
    "  --seed N           the runs' seed (default the scenario's)\n"
    "  --duration S       end each run after S simulated seconds (default the scenario's limit)\n"
    "  --out DIR          report directory (default eval-mirror)\n"
    "  --config FILE      parameter file (default config/heed.json)\n"
    "  --set KEY=VALUE    override a parameter (repeatable)\n"
    "  --quiet            no line per run on stderr\n"
    "\n"
    "writes DIR/mirror.md, DIR/mirror.csv (one row per level), DIR/divergence.csv (one row\n"
    "per window), DIR/runs/L.json (each run's observer result).\n";

struct MirrorArgs {
  eval::MirrorCampaignOptions options;
  std::string config_file;
  std::vector<std::string> sets;
};

std::optional<double> number(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0' || !(v == v)) return std::nullopt;
  return v;
}

std::optional<MirrorArgs> parse_mirror(int argc, char** argv, std::string& error) {
  MirrorArgs args;
  auto& a = args.options;
  for (int i = 0; i < argc; ++i) a.command += (i ? " " : "heed ") + std::string(argv[i]);
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::optional<std::string> {
      if (i + 1 >= argc) {
        error = "heed eval mirror: " + arg + " needs a value";
        return std::nullopt;
      }
      return std::string(argv[++i]);
    };
    if (arg == "--quiet") {
      a.quiet = true;
      continue;
    }
    const auto v = value();
    if (!v) return std::nullopt;
    if (arg == "--levels") {
      a.levels.clear();
      std::stringstream s(*v);
      std::string item;
      while (std::getline(s, item, ',')) {
        const auto level = number(item);
        if (!level || *level < 0 || *level > 100) {
          error = "heed eval mirror: --levels: '" + item + "' is not a level in [0, 100]";
          return std::nullopt;
        }
        a.levels.push_back(*level);
      }
      if (a.levels.empty()) {
        error = "heed eval mirror: --levels needs at least one level";
        return std::nullopt;
      }
    } else if (arg == "--scenario") {
      a.scenario = *v;
    } else if (arg == "--seed") {
      const auto n = number(*v);
      if (!n || *n < 0 || *n != static_cast<double>(static_cast<long>(*n))) {
        error = "heed eval mirror: --seed '" + *v + "': expected a non-negative integer";
        return std::nullopt;
      }
      a.seed = static_cast<long>(*n);
    } else if (arg == "--duration") {
      const auto n = number(*v);
      if (!n || *n <= 0) {
        error = "heed eval mirror: --duration '" + *v + "': expected seconds > 0";
        return std::nullopt;
      }
      a.duration_s = *n;
    } else if (arg == "--out") {
      a.out = *v;
    } else if (arg == "--config") {
      args.config_file = *v;
    } else if (arg == "--set") {
      args.sets.push_back(*v);
    } else {
      error = "heed eval mirror: unknown option " + arg;
      return std::nullopt;
    }
  }
  return args;
}

int eval_mirror_main(int argc, char** argv) {
  for (int i = 2; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kMirrorUsage, stdout);
      return 0;
    }
  std::string error;
  const auto args = parse_mirror(argc, argv, error);
  if (!args) {
    std::fprintf(stderr, "%s\n\n%s", error.c_str(), kMirrorUsage);
    return 2;
  }
  const auto config = load_config("heed eval mirror", args->config_file, args->sets);
  if (!config) return 2;
  return eval::run_mirror_campaign(args->options, *config);
}

}  // namespace

int eval_main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "mirror") == 0) return eval_mirror_main(argc, argv);
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  std::string error;
  const auto args = parse_args(argc, argv, error);
  if (!args) {
    std::fprintf(stderr, "%s\n\n%s", error.c_str(), kUsage);
    return 2;
  }
  if (args->what != "paper" && args->what != "safety") {
    std::fprintf(stderr, "heed eval: unknown campaign '%s'\n\n%s", args->what.c_str(), kUsage);
    return 2;
  }
  const auto config = load_config("heed eval", args->config_file, args->sets);
  if (!config) return 2;
  if (args->what == "paper") return eval::run_paper_campaign(args->options, *config);
  return eval::run_safety_campaign(args->options, *config);
}

}  // namespace heed::cli

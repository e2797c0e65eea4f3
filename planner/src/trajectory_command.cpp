// `heed trajectory`: the soft-motion generator from the command line.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/status.hpp"
#include "heed/planner/commands.hpp"
#include "heed/planner/soft_motion.hpp"

namespace heed::planner {

namespace {

struct Arguments {
  std::string from, to, vmax, amax, jmax;
  std::vector<std::string> via;
  double period = 0.01;
  bool json = false;
  bool csv = false;
};

void add_options(CLI::App& app, Arguments& a) {
  app.add_option("--from", a.from, "start configuration: comma-separated joint positions, rad (e.g. 0,0.5,0,-1,0,0.5,0)")
      ->type_name("Q")
      ->required();
  app.add_option("--to", a.to, "goal configuration, rad, as many values as --from")->type_name("Q")->required();
  app.add_option("--via", a.via, "a via point the trajectory blends through, rad (repeatable, in order)")
      ->type_name("Q")
      ->allow_extra_args(false);
  app.add_option("--vmax", a.vmax,
                 "velocity bound, rad/s: one value or one per joint (default: the robot's limits x "
                 "motion.velocity_scale for 7 joints, else 1)")
      ->type_name("V");
  app.add_option("--amax", a.amax, "acceleration bound, rad/s^2: one value or one per joint (default: motion.acceleration_max)")
      ->type_name("A");
  app.add_option("--jmax", a.jmax, "jerk bound, rad/s^3: one value or one per joint (default: motion.jerk_max)")
      ->type_name("J");
  app.add_option("--period", a.period, "sampling period of the --json/--csv output, s (default: 0.01)")
      ->type_name("S")
      ->check(command_line::above(0));
  auto* json = app.add_flag("--json", a.json, "print the sampled trajectory as one JSON object");
  app.add_flag("--csv", a.csv, "print the sampled trajectory as CSV (t, q*, v*, a*, j*)")->excludes(json);
  app.footer(
      "Without --json or --csv it prints the duration in seconds.\n"
      "Exit status: 0 ok, 1 no trajectory (the reason is printed), 2 bad arguments.");
}

// Comma-separated numbers; the error names the item that is not one.
Result<std::vector<double>> parse_vector(std::string_view text) {
  std::vector<double> values;
  std::size_t item = 0;
  while (true) {
    const auto comma = text.find(',');
    std::string piece(text.substr(0, comma));
    ++item;
    // Trim spaces.
    const auto first = piece.find_first_not_of(" \t");
    const auto last = piece.find_last_not_of(" \t");
    piece = first == std::string::npos ? "" : piece.substr(first, last - first + 1);
    double value = 0.0;
    const auto* begin = piece.data();
    const auto* end = piece.data() + piece.size();
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    if (piece.empty() || ec != std::errc() || ptr != end)
      return Error{"item " + std::to_string(item) + " ('" + piece + "') is not a number"};
    values.push_back(value);
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return values;
}

std::string num(double v) {
  if (v == 0.0) v = 0.0;  // no "-0"
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

}  // namespace

int trajectory_main(int argc, char** argv) {
  Arguments args;
  CLI::App app(
      "Generates a soft-motion trajectory (bounded velocity, acceleration and jerk on every joint, joints "
      "synchronised, via points blended) from one joint configuration to another through the via points.",
      "heed trajectory");
  command_line::format(app);
  add_options(app, args);
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  auto fail = [&app](const std::string& message) { return command_line::usage_error(app, message); };
  // A joint vector option: its values, or the error naming the option and the item.
  auto vector_of = [](const char* name, const std::string& text) -> Result<std::vector<double>> {
    auto parsed = parse_vector(text);
    if (!parsed) return Error{std::string(name) + " '" + text + "': " + parsed.message()};
    return parsed;
  };
  const auto from = vector_of("--from", args.from);
  if (!from) return fail(from.message());
  const auto to = vector_of("--to", args.to);
  if (!to) return fail(to.message());
  std::vector<std::vector<double>> via;
  for (const auto& v : args.via) {
    auto parsed = vector_of("--via", v);
    if (!parsed) return fail(parsed.message());
    via.push_back(std::move(parsed).value());
  }
  std::optional<std::vector<double>> vmax, amax, jmax;
  for (auto [name, text, out] : {std::tuple{"--vmax", &args.vmax, &vmax}, std::tuple{"--amax", &args.amax, &amax},
                                 std::tuple{"--jmax", &args.jmax, &jmax}}) {
    if (text->empty()) continue;
    auto parsed = vector_of(name, *text);
    if (!parsed) return fail(parsed.message());
    *out = std::move(parsed).value();
  }
  const double period = args.period;
  const bool json = args.json, csv = args.csv;
  const std::size_t dofs = from->size();
  if (to->size() != dofs)
    return fail("--to has " + std::to_string(to->size()) + " values, --from has " +
                std::to_string(dofs));
  for (std::size_t i = 0; i < via.size(); ++i)
    if (via[i].size() != dofs)
      return fail("--via #" + std::to_string(i + 1) + " has " + std::to_string(via[i].size()) +
                  " values, --from has " + std::to_string(dofs));

  double default_a = 2.0;
  double default_j = 10.0;
  double velocity_scale = 0.5;
  try {
    const auto config = config::Config::load_default();
    default_a = config.number("motion.acceleration_max");
    default_j = config.number("motion.jerk_max");
    velocity_scale = config.number("motion.velocity_scale");
  } catch (const std::exception&) {
    // No parameter file: the documented fallbacks above.
  }
  std::optional<std::vector<double>> robot_vmax;
  if (!vmax && dofs == static_cast<std::size_t>(model::kArmDof)) {
    try {
      const auto limits = model::RobotModel::load_default().velocity_limits();
      robot_vmax = std::vector<double>(limits.data(), limits.data() + limits.size());
      for (double& v : *robot_vmax) v *= velocity_scale;
    } catch (const std::exception&) {
      // No robot model: 1 rad/s.
    }
  }
  if (!vmax && robot_vmax) vmax = robot_vmax;
  auto expand = [&](const std::optional<std::vector<double>>& given, double fallback,
                    const char* name, std::vector<double>& out) -> std::optional<std::string> {
    if (!given) { out.assign(dofs, fallback); return std::nullopt; }
    if (given->size() == 1) { out.assign(dofs, (*given)[0]); }
    else if (given->size() == dofs) { out = *given; }
    else
      return std::string(name) + " has " + std::to_string(given->size()) +
             " values: expected 1 or " + std::to_string(dofs);
    for (std::size_t j = 0; j < dofs; ++j)
      if (!(out[j] > 0.0))
        return std::string(name) + " value " + num(out[j]) + " (joint " + std::to_string(j) +
               "): must be > 0";
    return std::nullopt;
  };
  SoftMotionInput input;
  input.start = *from;
  input.goal = *to;
  input.via = via;
  if (auto e = expand(vmax, 1.0, "--vmax", input.max_velocity)) return fail(*e);
  if (auto e = expand(amax, default_a, "--amax", input.max_acceleration)) return fail(*e);
  if (auto e = expand(jmax, default_j, "--jmax", input.max_jerk)) return fail(*e);

  SoftMotionOutput output;
  if (const auto status = generate(input, output); status != SoftMotionStatus::Ok) {
    std::cerr << "heed trajectory: " << to_string(status) << ": " << output.message << "\n";
    return status == SoftMotionStatus::InvalidInput ? 2 : 1;
  }
  const SoftMotionTrajectory& tr = output.trajectory;
  if (!json && !csv) {
    std::cout << num(tr.duration()) << "\n";
    return 0;
  }
  const auto steps = static_cast<long>(std::ceil(tr.duration() / period - 1e-9));
  std::vector<double> q(dofs), v(dofs), a(dofs), j3(dofs);
  std::ostringstream out;
  if (csv) {
    out << "t";
    for (const char* name : {"q", "v", "a", "j"})
      for (std::size_t j = 0; j < dofs; ++j) out << "," << name << j;
    out << "\n";
  } else {
    out << "{\"duration_s\":" << num(tr.duration()) << ",\"dofs\":" << dofs
        << ",\"sample_period_s\":" << num(period) << ",\"points\":[";
  }
  for (long s = 0; s <= steps; ++s) {
    const double t = std::min(tr.duration(), static_cast<double>(s) * period);
    tr.at(t, q, v, a, j3);
    if (csv) {
      out << num(t);
      for (const auto* values : {&q, &v, &a, &j3})
        for (double x : *values) out << "," << num(x);
      out << "\n";
    } else {
      out << (s ? "," : "") << "{\"t\":" << num(t);
      const std::pair<const char*, const std::vector<double>*> fields[] = {
          {"q", &q}, {"v", &v}, {"a", &a}, {"j", &j3}};
      for (const auto& [name, values] : fields) {
        out << ",\"" << name << "\":[";
        for (std::size_t j = 0; j < dofs; ++j) out << (j ? "," : "") << num((*values)[j]);
        out << "]";
      }
      out << "}";
    }
  }
  if (json) out << "]}\n";
  std::cout << out.str();
  return 0;
}

}  // namespace heed::planner

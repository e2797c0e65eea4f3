// `heed costmaps build | show` (commands.hpp).
#include "heed/perception/commands.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "heed/core/command_line.hpp"
#include "heed/core/config.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/plot.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/human_view.hpp"

namespace heed::perception {
namespace {

struct Arguments {
  std::string out;
  std::string config_file;
  bool force = false;
  bool refuse = false;
  int threads = 0;
};

// `build` and `show` as CLI11 subcommands; the options common to both on each.
void add_commands(CLI::App& app, Arguments& a) {
  auto common = [&a](CLI::App* sub) {
    sub->add_option("--config", a.config_file, "parameter file (default: config/heed.json)")->type_name("FILE");
    sub->add_flag("--refuse", a.refuse, "fail instead of rebuilding a missing, stale or corrupt grid");
  };
  auto* build = app.add_subcommand(
      "build", "precompute the reachability grids (robot, human arm) into costmap.grid.cache_dir; files that are "
               "valid are kept");
  common(build);
  build->add_flag("--force", a.force, "rebuild every grid, valid or not");
  build->add_option("--threads", a.threads, "worker threads; 0: one per core (default: 0)")
      ->type_name("N")
      ->check(command_line::at_least(0));
  auto* show = app.add_subcommand(
      "show", "write PNG slices of every costmap (distance, field of view, human and robot reachable space)");
  common(show);
  show->add_option("--out", a.out, "where the PNG files go (default: the cache dir's png/)")->type_name("DIR");
  for (auto* sub : {build, show}) command_line::format(*sub);
}

// A panel: a slice of a scalar field over a rectangle, drawn at `pixels_per_m`.
struct Panel {
  std::string title;
  double u0, u1, v0, v1;  // extent along the panel's horizontal and vertical axes (m)
  std::function<double(double u, double v)> cost;   // NaN: not defined (grey)
  std::function<void(plot::Axes&)> overlay;
  std::string u_title = "x (m)", v_title = "y (m)";
};

int draw(const std::filesystem::path& file, const std::string& caption, const std::vector<Panel>& panels,
         const std::string& axis_note) {
  constexpr double kPixelsPerM = 100.0;
  constexpr int kLeft = 62, kGap = 72, kTop = 62, kBottom = 78, kBar = 110;
  int width = kLeft, height = 0;
  for (const Panel& p : panels) {
    width += static_cast<int>((p.u1 - p.u0) * kPixelsPerM) + kGap;
    height = std::max(height, static_cast<int>((p.v1 - p.v0) * kPixelsPerM));
  }
  width += kBar - kGap + 20;
  plot::Figure figure(width, height + kTop + kBottom);
  figure.title(caption);
  double x0 = kLeft;
  for (const Panel& p : panels) {
    const double w = (p.u1 - p.u0) * kPixelsPerM, h = (p.v1 - p.v0) * kPixelsPerM;
    auto axes = figure.axes({x0, kTop, x0 + w, kTop + h}, {p.u0, p.u1, p.u_title, 0.5}, {p.v0, p.v1, p.v_title, 0.5},
                            p.title);
    axes.heat([&](double u, double v) { return plot::heat_colour(p.cost(u, v)); });
    if (p.overlay) p.overlay(axes);
    x0 += w + kGap;
  }
  x0 += 20 - kGap;
  figure.colour_bar({x0, kTop, x0 + 16, kTop + static_cast<double>(height)}, {0, 1, "cost", 0.1}, plot::heat_colour);
  figure.text(kLeft, kTop + height + kBottom - 10, axis_note, 12, {60, 60, 60});
  if (auto s = figure.write_png(file); !s) {
    std::fprintf(stderr, "heed costmaps show: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("wrote %s\n", file.c_str());
  return 0;
}

// World point (u, v) of a panel → the cost.
int show(const Costmaps& maps, const std::filesystem::path& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  const CostmapOptions& o = maps.options();
  // A standing human at the origin facing +x, as the model builds them.
  const model::HumanModel human_model;
  const model::HumanFrames frames = human_model.compute(human_model.rest_posture());
  msg::HumanSkeleton skeleton;
  skeleton.id = "h";
  skeleton.tracked = true;
  skeleton.joints = model::HumanModel::joints_message(frames);
  skeleton.gaze = geometry::to_msg(frames.gaze);
  HumanView h;
  view_from_skeleton(skeleton, h);
  const HumanSegment seg = h.segment(o.head_radius);
  auto human_marks = [&](bool top) {
    return [&, top](plot::Axes& axes) {
      for (const auto& c : h.body)
        axes.segment(c.a.x(), top ? c.a.y() : c.a.z(), c.b.x(), top ? c.b.y() : c.b.z(), plot::kWhite, 2);
    };
  };
  int status = 0;
  const double z_chest = frames[model::HumanJoint::Chest].z();
  status |= draw(out / "distance.png", "Distance costmap 1 − min(c_dist, D)/D, D = " + std::to_string(o.closeness_range).substr(0, 4) + " m",
                 {{"Top view at z = " + std::to_string(z_chest).substr(0, 4) + " m", -2, 2, -2, 2,
                   [&](double u, double v) { return closeness_cost(human_distance(seg, {u, v, z_chest}), o.closeness_range); },
                   human_marks(true)},
                  {"Side view at y = 0", -2, 2, -0.2, 2.6,
                   [&](double u, double v) { return closeness_cost(human_distance(seg, {u, 0, v}), o.closeness_range); },
                   human_marks(false), "x (m)", "z (m)"}},
                 "Human at the origin facing +x (white: the body); segment head–feet plus a head sphere of r = " + std::to_string(o.head_radius).substr(0, 4) + " m");
  status |= draw(out / "visibility.png", "Field-of-view costmap c_visib = θ/π",
                 {{"Top view at eye height", -2, 2, -2, 2,
                   [&](double u, double v) { return visibility_cost(h.eyes, h.gaze, {u, v, h.eyes.z()}); },
                   human_marks(true)},
                  {"Side view at y = 0", -2, 2, -0.2, 2.6,
                   [&](double u, double v) { return visibility_cost(h.eyes, h.gaze, {u, 0, v}); }, human_marks(false),
                   "x (m)", "z (m)"}},
                 "Gaze along +x from the eyes; 0.5 = 90° off the gaze");
  const ShoulderFrame right = h.shoulders[1], left = h.shoulders[0];
  auto reach_cost = [&](const Eigen::Vector3d& p) {
    const double r = maps.human_reach_cost(right, 1, p);
    return r >= 1.0 ? std::nan("") : r;  // unreachable in grey
  };
  auto both_arms = [&](const Eigen::Vector3d& p) {
    const double r = std::min(maps.human_reach_cost(right, 1, p), maps.human_reach_cost(left, 0, p));
    return r >= 1.0 ? std::nan("") : r;
  };
  const double zs = right.shoulder.z(), ys = right.shoulder.y();
  status |= draw(out / "human_reach.png", "Human reachable space (right arm, GIK + comfort)",
                 {{"Top view at shoulder height", -1.2, 1.2, -1.5, 1.0,
                   [&](double u, double v) { return reach_cost({u, v, zs}); }, human_marks(true)},
                  {"Side view through the shoulder", -1.2, 1.2, 0.2, 2.4,
                   [&](double u, double v) { return reach_cost({u, ys, v}); }, human_marks(false), "x (m)", "z (m)"},
                  {"Both arms, top view", -1.2, 1.2, -1.5, 1.5,
                   [&](double u, double v) { return both_arms({u, v, zs}); }, human_marks(true)}},
                 "Grey: unreachable within " + std::to_string(o.unreachable_tolerance).substr(0, 4) + " m; human at the origin facing +x (white: the body)");
  auto robot_cost = [&](const Eigen::Vector3d& p) {
    const double r = maps.robot_reach_cost(p);
    return r >= 1.0 ? std::nan("") : r;
  };
  auto robot_marks = [&](bool top) {
    return [&, top](plot::Axes& axes) {
      const auto pts = [&] {
        model::ArmFrames f;
        maps.kinematics().frames(maps.kinematics().rest_posture(), f);
        return f;
      }();
      for (int j = 0; j + 1 < model::kArmDof; ++j) {
        const auto& a = pts.origin[static_cast<std::size_t>(j)];
        const auto& b = pts.origin[static_cast<std::size_t>(j + 1)];
        axes.segment(a.x(), top ? a.y() : a.z(), b.x(), top ? b.y() : b.z(), plot::kWhite, 2.5);
      }
    };
  };
  status |= draw(out / "robot_reach.png", "Robot reachable space (LWR IK + comfort)",
                 {{"Top view at z = 0.40 m", -1.0, 1.0, -1.0, 1.0, [&](double u, double v) { return robot_cost({u, v, 0.4}); }, robot_marks(true)},
                  {"Side view at y = 0", -1.0, 1.0, -0.6, 1.2, [&](double u, double v) { return robot_cost({u, 0, v}); }, robot_marks(false), "x (m)", "z (m)"}},
                 "Robot base at the origin; white: the arm at rest; grey: unreachable");
  return status;
}

}  // namespace

int costmaps_main(int argc, char** argv) {
  Arguments a;
  CLI::App app("The costmap grids: build them ahead of a run, or look at them.", "heed costmaps");
  command_line::format_commands(app);
  add_commands(app, a);
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  const std::string command = app.got_subcommand("build") ? "build" : "show";
  const auto loaded_config = config::load_with_sets(a.config_file);
  if (!loaded_config) {
    std::fprintf(stderr, "heed costmaps: %s\n", loaded_config.message().c_str());
    return command_line::kUsageError;
  }
  const config::Config& cfg = *loaded_config;
  LoadOptions options;
  options.policy = a.refuse ? LoadPolicy::Refuse : LoadPolicy::Rebuild;
  options.force_rebuild = a.force && command == "build";
  options.threads = a.threads;
  auto loaded = Costmaps::load(cfg, options);
  std::fputs(loaded.message.c_str(), loaded.costmaps ? stdout : stderr);
  if (!loaded.costmaps) return 1;
  if (command == "build") return 0;
  const auto out = a.out.empty() ? loaded.costmaps->options().cache_dir / "png" : std::filesystem::path(a.out);
  return show(*loaded.costmaps, out);
}

}  // namespace heed::perception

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
#include "heed/perception/costmaps.hpp"
#include "heed/perception/human_view.hpp"
#include "png_image.hpp"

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
  app.require_subcommand(1);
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
  std::function<void(Image&, int x0, int y0, double scale)> overlay;
};

int draw(const std::filesystem::path& file, const std::string& caption, const std::vector<Panel>& panels,
         const std::string& axis_note) {
  constexpr double kPixelsPerM = 100.0;
  constexpr int kMargin = 30, kTop = 40, kBar = 60;
  int width = kMargin, height = 0;
  for (const Panel& p : panels) {
    width += static_cast<int>((p.u1 - p.u0) * kPixelsPerM) + kMargin;
    height = std::max(height, static_cast<int>((p.v1 - p.v0) * kPixelsPerM));
  }
  width += kBar;
  Image image(width, height + kTop + 40);
  image.text(kMargin, 8, caption, {0, 0, 0}, 2);
  int x0 = kMargin;
  for (const Panel& p : panels) {
    const int w = static_cast<int>((p.u1 - p.u0) * kPixelsPerM), h = static_cast<int>((p.v1 - p.v0) * kPixelsPerM);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double u = p.u0 + (x + 0.5) / kPixelsPerM, v = p.v1 - (y + 0.5) / kPixelsPerM;
        image.set(x0 + x, kTop + y, cost_colour(p.cost(u, v)));
      }
    // 0.5 m grid ticks on the border, and the axes through 0.
    for (double u = std::ceil(p.u0 * 2) / 2; u <= p.u1; u += 0.5)
      image.line(x0 + static_cast<int>((u - p.u0) * kPixelsPerM), kTop + h, x0 + static_cast<int>((u - p.u0) * kPixelsPerM), kTop + h + 5, {0, 0, 0});
    for (double v = std::ceil(p.v0 * 2) / 2; v <= p.v1; v += 0.5)
      image.line(x0 - 5, kTop + static_cast<int>((p.v1 - v) * kPixelsPerM), x0, kTop + static_cast<int>((p.v1 - v) * kPixelsPerM), {0, 0, 0});
    if (p.overlay) p.overlay(image, x0 - static_cast<int>(p.u0 * kPixelsPerM), kTop + static_cast<int>(p.v1 * kPixelsPerM), kPixelsPerM);
    image.text(x0, kTop + h + 10, p.title, {0, 0, 0}, 1);
    x0 += w + kMargin;
  }
  // Colour bar 0 (bottom) .. 1 (top).
  for (int y = 0; y < height; ++y) image.fill_rect(x0, kTop + y, x0 + 15, kTop + y + 1, cost_colour(1.0 - static_cast<double>(y) / height));
  image.text(x0 + 18, kTop, "1", {0, 0, 0});
  image.text(x0 + 18, kTop + height - 7, "0", {0, 0, 0});
  image.text(kMargin, kTop + height + 25, axis_note, {60, 60, 60}, 1);
  const std::string error = image.write_png(file);
  if (!error.empty()) {
    std::fprintf(stderr, "heed costmaps show: %s\n", error.c_str());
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
    return [&, top](Image& img, int ox, int oy, double s) {
      for (const auto& c : h.body) {
        const double ua = top ? c.a.x() : c.a.x(), va = top ? c.a.y() : c.a.z();
        const double ub = top ? c.b.x() : c.b.x(), vb = top ? c.b.y() : c.b.z();
        img.line(ox + static_cast<int>(ua * s), oy - static_cast<int>(va * s), ox + static_cast<int>(ub * s), oy - static_cast<int>(vb * s), {255, 255, 255});
      }
    };
  };
  int status = 0;
  const double z_chest = frames[model::HumanJoint::Chest].z();
  status |= draw(out / "distance.png", "DISTANCE COSTMAP 1-MIN(CDIST,D)/D, D=" + std::to_string(o.closeness_range).substr(0, 4) + " M",
                 {{"TOP VIEW AT Z=" + std::to_string(z_chest).substr(0, 4), -2, 2, -2, 2,
                   [&](double u, double v) { return closeness_cost(human_distance(seg, {u, v, z_chest}), o.closeness_range); },
                   human_marks(true)},
                  {"SIDE VIEW AT Y=0", -2, 2, -0.2, 2.6,
                   [&](double u, double v) { return closeness_cost(human_distance(seg, {u, 0, v}), o.closeness_range); },
                   human_marks(false)}},
                 "HUMAN AT THE ORIGIN FACING +X; SEGMENT HEAD-FEET PLUS HEAD SPHERE R=" + std::to_string(o.head_radius).substr(0, 4) + " M");
  status |= draw(out / "visibility.png", "FIELD OF VIEW COSTMAP CVISIB = THETA/PI",
                 {{"TOP VIEW AT EYE HEIGHT", -2, 2, -2, 2,
                   [&](double u, double v) { return visibility_cost(h.eyes, h.gaze, {u, v, h.eyes.z()}); },
                   human_marks(true)},
                  {"SIDE VIEW AT Y=0", -2, 2, -0.2, 2.6,
                   [&](double u, double v) { return visibility_cost(h.eyes, h.gaze, {u, 0, v}); }, human_marks(false)}},
                 "GAZE ALONG +X FROM THE EYES; 0.5 = 90 DEG OFF THE GAZE (K VISIBILITY)");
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
  status |= draw(out / "human_reach.png", "HUMAN REACHABLE SPACE (RIGHT ARM, GIK + COMFORT)",
                 {{"TOP VIEW AT SHOULDER HEIGHT", -1.2, 1.2, -1.5, 1.0,
                   [&](double u, double v) { return reach_cost({u, v, zs}); }, human_marks(true)},
                  {"SIDE VIEW THROUGH THE SHOULDER", -1.2, 1.2, 0.2, 2.4,
                   [&](double u, double v) { return reach_cost({u, ys, v}); }, human_marks(false)},
                  {"BOTH ARMS, TOP VIEW", -1.2, 1.2, -1.5, 1.5,
                   [&](double u, double v) { return both_arms({u, v, zs}); }, human_marks(true)}},
                 "GREY: UNREACHABLE WITHIN " + std::to_string(o.unreachable_tolerance).substr(0, 4) + " M; HUMAN AT THE ORIGIN FACING +X");
  auto robot_cost = [&](const Eigen::Vector3d& p) {
    const double r = maps.robot_reach_cost(p);
    return r >= 1.0 ? std::nan("") : r;
  };
  auto robot_marks = [&](bool top) {
    return [&, top](Image& img, int ox, int oy, double s) {
      const auto pts = [&] {
        model::ArmFrames f;
        maps.kinematics().frames(maps.kinematics().rest_posture(), f);
        return f;
      }();
      for (int j = 0; j + 1 < model::kArmDof; ++j) {
        const auto& a = pts.origin[static_cast<std::size_t>(j)];
        const auto& b = pts.origin[static_cast<std::size_t>(j + 1)];
        img.line(ox + static_cast<int>(a.x() * s), oy - static_cast<int>((top ? a.y() : a.z()) * s),
                 ox + static_cast<int>(b.x() * s), oy - static_cast<int>((top ? b.y() : b.z()) * s), {255, 255, 255});
      }
    };
  };
  status |= draw(out / "robot_reach.png", "ROBOT REACHABLE SPACE (LWR IK + COMFORT)",
                 {{"TOP VIEW AT Z=0.40", -1.0, 1.0, -1.0, 1.0, [&](double u, double v) { return robot_cost({u, v, 0.4}); }, robot_marks(true)},
                  {"SIDE VIEW AT Y=0", -1.0, 1.0, -0.6, 1.2, [&](double u, double v) { return robot_cost({u, 0, v}); }, robot_marks(false)}},
                 "ROBOT BASE AT THE ORIGIN; WHITE: THE ARM AT REST; GREY: UNREACHABLE");
  return status;
}

}  // namespace

int costmaps_main(int argc, char** argv) {
  Arguments a;
  CLI::App app("The costmap grids: build them ahead of a run, or look at them.", "heed costmaps");
  command_line::format(app);
  add_commands(app, a);
  if (auto exit = command_line::parse(app, argc, argv)) return *exit;
  const std::string command = app.got_subcommand("build") ? "build" : "show";
  config::Config cfg;
  try {
    cfg = a.config_file.empty() ? config::Config::load_default() : config::Config::load(a.config_file);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "heed costmaps: %s\n", e.what());
    return command_line::kUsageError;
  }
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

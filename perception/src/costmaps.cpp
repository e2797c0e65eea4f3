#include "heed/perception/costmaps.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "heed/core/config.hpp"
#include "heed/perception/grid_file.hpp"
#include "heed/perception/human_reach.hpp"

namespace heed::perception {
namespace {

std::string hex(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

std::string number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::uint64_t file_fingerprint(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  return fnv1a(text.data(), text.size());
}

std::string common_parameters(const CostmapOptions& o, double extent) {
  std::ostringstream s;
  s << "format=" << kGridFormatVersion << "\n"
    << "resolution_m=" << number(o.resolution) << "\n"
    << "extent_m=" << number(extent) << "\n"
    << "w_displacement=" << number(o.weights.displacement) << "\n"
    << "w_potential=" << number(o.weights.potential) << "\n"
    << "w_limits=" << number(o.weights.limits) << "\n"
    << "unreachable_tolerance_m=" << number(o.unreachable_tolerance) << "\n";
  return s.str();
}

// Loads one grid, rebuilding it when the policy allows. Appends to `log`.
bool load_one(const std::filesystem::path& file, const std::string& kind, const std::string& parameters,
              const ReachSampler& sampler, const GridSpec& spec, const LoadOptions& options, ReachGrid& out,
              std::string& log) {
  GridFileResult why{GridFileStatus::Missing, file.string() + ": rebuild forced"};
  if (!options.force_rebuild) {
    GridFileContents contents;
    why = read_grid_file(file, kind, parameters, contents);
    if (why.ok()) {
      ReachGrid g;
      g.grid = std::move(contents.grid);
      if (!(g.grid.spec() == spec)) {
        why = {GridFileStatus::Stale, file.string() + ": grid dimensions differ from the parameters"};
      } else if (!g.parse_metadata(contents.metadata)) {
        why = {GridFileStatus::Corrupt, file.string() + ": corrupt costmap file: bad metadata"};
      } else {
        out = std::move(g);
        log += "loaded " + file.string() + "\n";
        return true;
      }
    }
  }
  if (options.policy == LoadPolicy::Refuse) {
    log += why.message + "; refusing to use it (run `heed costmaps build`)\n";
    return false;
  }
  if (!options.force_rebuild) log += why.message + "; rebuilding\n";
  const auto start = std::chrono::steady_clock::now();
  out = build_reach_grid(sampler, spec, options.threads);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char line[256];
  std::snprintf(line, sizeof line, "built %s: %d x %d x %d nodes at %.3f m, %lld reachable, %.2f s\n", kind.c_str(),
                spec.size[0], spec.size[1], spec.size[2], spec.resolution,
                static_cast<long long>(out.reachable_nodes), seconds);
  log += line;
  if (options.write_files) {
    const GridFileResult w = write_grid_file(file, kind, parameters, out.grid, out.metadata());
    if (!w.ok()) {
      log += w.message + "\n";
      return false;
    }
    log += "wrote " + file.string() + "\n";
  }
  return true;
}

}  // namespace

CostmapOptions CostmapOptions::from_config(const config::Config& c) {
  CostmapOptions o;
  o.head_radius = c.number("costmap.distance.head_radius_m");
  o.closeness_range = c.number("costmap.distance.closeness_range_m");
  o.visibility_threshold = c.number("costmap.visibility.threshold");
  o.reach_threshold = c.number("costmap.reach.threshold");
  o.weights.displacement = c.number("costmap.reach.w_displacement");
  o.weights.potential = c.number("costmap.reach.w_potential");
  o.weights.limits = c.number("costmap.reach.w_limits");
  o.unreachable_tolerance = c.number("costmap.reach.unreachable_tolerance_m");
  o.resolution = c.number("costmap.grid.resolution_m");
  o.human_extent = c.number("costmap.grid.human_extent_m");
  o.robot_extent = c.number("costmap.grid.robot_extent_m");
  std::filesystem::path dir = c.string("costmap.grid.cache_dir");
  o.cache_dir = dir.is_absolute() ? dir : config::data_root() / dir;
  return o;
}

GridSpec robot_reach_spec(const CostmapOptions& o) {
  return GridSpec::centred({0, 0, 0}, o.robot_extent, o.resolution);
}
GridSpec human_reach_spec(const CostmapOptions& o) {
  return GridSpec::centred({0, 0, 0}, o.human_extent, o.resolution);
}

Costmaps::~Costmaps() = default;

CostmapsLoad Costmaps::load(const config::Config& config, const LoadOptions& options) {
  CostmapsLoad result;
  std::unique_ptr<Costmaps> maps(new Costmaps());
  maps->options_ = CostmapOptions::from_config(config);
  const CostmapOptions& o = maps->options_;
  try {
    const std::filesystem::path urdf = model::default_robot_urdf();
    maps->robot_model_ = std::make_shared<const model::RobotModel>(model::RobotModel::load(urdf));
    maps->kinematics_ = std::make_shared<const model::ArmKinematics>(*maps->robot_model_);
    maps->robot_sampler_ = std::make_unique<RobotReach>(*maps->robot_model_, *maps->kinematics_, o.weights,
                                                        o.unreachable_tolerance);
    maps->robot_parameters_ = "kind=robot_reach\n" + common_parameters(o, o.robot_extent) +
                              "model=" + hex(file_fingerprint(urdf)) + "\n";
    std::string human_fingerprint;
    maps->human_sampler_ = make_human_reach(o.weights, o.unreachable_tolerance, human_fingerprint);
    maps->human_parameters_ = "kind=human_reach\n" + common_parameters(o, o.human_extent) +
                              "model=" + human_fingerprint + "\n";
  } catch (const std::exception& e) {
    result.message = std::string("costmaps: cannot load the models: ") + e.what();
    return result;
  }
  std::string log;
  const bool robot_ok = load_one(o.cache_dir / "robot_reach.grid", "robot_reach", maps->robot_parameters_,
                                 *maps->robot_sampler_, robot_reach_spec(o), options, maps->robot_reach_, log);
  const bool human_ok = load_one(o.cache_dir / "human_reach.grid", "human_reach", maps->human_parameters_,
                                 *maps->human_sampler_, human_reach_spec(o), options, maps->human_reach_, log);
  result.message = log;
  if (robot_ok && human_ok) result.costmaps = std::move(maps);
  return result;
}

}  // namespace heed::perception

// The costmaps of SPEC §2 as the rest of heed uses them: distance and visibility
// (computed directly: a few ns, exact) and the two reachability grids (precomputed by
// `heed costmaps build`, loaded at start, looked up with trilinear interpolation after
// moving the point into the agent's frame).
//
//   auto loaded = heed::perception::Costmaps::load(config, {});  // builds if needed
//   if (!loaded.costmaps) { print(loaded.message); return 1; }
//   const Costmaps& maps = *loaded.costmaps;
//   double c = maps.robot_reach_cost(object_position);
//
// Grid files live in costmap.grid.cache_dir (relative to the data root) as
// robot_reach.grid and human_reach.grid; each records the parameters it was built
// with (weights, tolerance, resolution, extent, a fingerprint of the kinematic model).
// A missing, stale (parameters changed), corrupt or other-version file is never used:
// with LoadPolicy::Rebuild it is rebuilt and `message` says why; with
// LoadPolicy::Refuse loading fails and `message` says why and what to run.
//
// Frames. The robot grid is in the robot base frame (= world). The human grid is the
// right arm's, in the right shoulder frame: origin at the shoulder, x forward (the
// torso's heading), y to the human's left, z up. The left arm uses the same grid
// mirrored in y (the body model is symmetric).
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "heed/core/kinematics.hpp"
#include "heed/perception/comfort.hpp"
#include "heed/perception/distance.hpp"
#include "heed/perception/reach_grid.hpp"
#include "heed/perception/visibility.hpp"

namespace heed::config { class Config; }

namespace heed::perception {

struct CostmapOptions {
  double head_radius = 0.3;           // costmap.distance.head_radius_m
  double closeness_range = 1.0;       // costmap.distance.closeness_range_m
  double visibility_threshold = 0.5;  // costmap.visibility.threshold
  double reach_threshold = 0.5;       // costmap.reach.threshold
  ComfortWeights weights;             // costmap.reach.w_*
  double unreachable_tolerance = 0.02;
  double resolution = 0.05;           // costmap.grid.resolution_m
  double human_extent = 1.0;          // costmap.grid.human_extent_m
  double robot_extent = 1.0;          // costmap.grid.robot_extent_m
  std::filesystem::path cache_dir;    // absolute (data root applied)

  static CostmapOptions from_config(const config::Config& config);
};

// Where an arm's reach grid frame is: the shoulder and the torso heading.
struct ShoulderFrame {
  ShoulderFrame() = default;
  ShoulderFrame(const Eigen::Vector3d& shoulder_position, double heading)
      : shoulder(shoulder_position), yaw(heading), cos_yaw(std::cos(heading)), sin_yaw(std::sin(heading)) {}
  Eigen::Vector3d shoulder{0, 0, 1.4};
  double yaw = 0.0;  // heading of the torso's x axis (rad, about world z)
  double cos_yaw = 1.0, sin_yaw = 0.0;  // of yaw, so a lookup needs no trigonometry
};

enum class LoadPolicy { Rebuild, Refuse };

struct LoadOptions {
  LoadPolicy policy = LoadPolicy::Rebuild;
  bool force_rebuild = false;  // rebuild even valid files (`heed costmaps build --force`)
  int threads = 0;             // for building; 0 = all cores
  bool write_files = true;     // store what was built
};

class Costmaps;

struct [[nodiscard]] CostmapsLoad {
  std::unique_ptr<Costmaps> costmaps;  // null on failure
  std::string message;                 // what was loaded/rebuilt and why, or the failure
};

class Costmaps {
 public:
  static CostmapsLoad load(const config::Config& config, const LoadOptions& options);
  ~Costmaps();

  const CostmapOptions& options() const { return options_; }
  const model::RobotModel& robot_model() const { return *robot_model_; }
  const model::ArmKinematics& kinematics() const { return *kinematics_; }
  const ReachGrid& robot_reach() const { return robot_reach_; }
  const ReachGrid& human_reach() const { return human_reach_; }
  // The direct computations the grids were built from (IK per call; slow).
  const ReachSampler& robot_reach_sampler() const { return *robot_sampler_; }
  const ReachSampler& human_reach_sampler() const { return *human_sampler_; }
  // The parameter texts the grid files must carry.
  const std::string& robot_reach_parameters() const { return robot_parameters_; }
  const std::string& human_reach_parameters() const { return human_parameters_; }

  // --- real-time safe lookups ----------------------------------------------------
  // c_reach(r, p): p in the world (= robot base) frame.
  double robot_reach_cost(const Eigen::Vector3d& p) const { return robot_reach_.lookup(p); }
  // c_reach(h, p) of one arm (0 left, 1 right).
  double human_reach_cost(const ShoulderFrame& shoulder, int arm, const Eigen::Vector3d& p) const {
    return human_reach_.lookup(to_shoulder_frame(shoulder, arm, p));
  }
  // The point in the right-arm grid's frame (mirrored for the left arm).
  static Eigen::Vector3d to_shoulder_frame(const ShoulderFrame& shoulder, int arm, const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - shoulder.shoulder;
    const double c = shoulder.cos_yaw, s = shoulder.sin_yaw;
    Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    if (arm == 0) local.y() = -local.y();
    return local;
  }
  double distance_cost(const HumanSegment& human, const Eigen::Vector3d& p) const {
    return closeness_cost(human_distance(human, p), options_.closeness_range);
  }

 private:
  Costmaps() = default;

  CostmapOptions options_;
  std::shared_ptr<const model::RobotModel> robot_model_;
  std::shared_ptr<const model::ArmKinematics> kinematics_;
  std::unique_ptr<ReachSampler> robot_sampler_;
  std::unique_ptr<ReachSampler> human_sampler_;
  std::string robot_parameters_;
  std::string human_parameters_;
  ReachGrid robot_reach_;
  ReachGrid human_reach_;
};

// The grid specs the options imply.
GridSpec robot_reach_spec(const CostmapOptions& options);
GridSpec human_reach_spec(const CostmapOptions& options);

}  // namespace heed::perception

// The configuration cost of SPEC §2.4 (the paper's Eq. 19) that the human-aware
// planner minimises:
//
//   cost(h, q) = Σ_i Σ_j w_j c_j(h, FK(q, g_i))
//
// over the robot's interest points g_i, the humans in the scene and the costmaps c_j:
// closeness 1 − min(c_dist, D)/D (§2.1), visibility θ/π (§2.2) and the human's
// reachability (§2.3).
//
// Two implementations:
// - CostmapCost: perception's ConfigurationCost (perception/configuration_cost.hpp)
//   over the loaded Costmaps: five interest points (A3, A4, A5, A6 origins and the
//   tcp), the human's reach grids looked up for both arms. This is SPEC §2.4's cost
//   and the one the planner process uses.
// - HumanAwareCost: the same closeness and visibility terms over elbow, wrist and tcp,
//   with a reachability hook (`reach`) that is 0 until set: for callers that have no
//   costmaps (no reach grid built).
// Both evaluate from ArmFrames, so the planner shares one forward kinematics between
// the validity check and the cost of a state.
//
// The planner only sees a ConfigurationCostFn, so any other cost can be plugged in.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "heed/core/kinematics.hpp"
#include "heed/planner/scene.hpp"

namespace heed::perception {
class Costmaps;
class ConfigurationCost;
struct HumanView;
}  // namespace heed::perception

namespace heed::config { class Config; }

namespace heed::planner {

using ConfigurationCostFn = std::function<double(const model::JointVector&)>;

struct HumanCostWeights {
  double distance = 1.0;         // planner.cost.w_distance
  double visibility = 1.0;       // planner.cost.w_visibility
  double reach = 0.5;            // planner.cost.w_reach
  double closeness_range = 1.0;  // costmap.distance.closeness_range_m (D)
  double head_radius = 0.3;      // costmap.distance.head_radius_m (R)

  static HumanCostWeights from_config(const config::Config& config);
};

class HumanAwareCost {
 public:
  // c_reach(h, p) in [0, 1] for a world point; unset means 0.
  using ReachFn = std::function<double(const HumanModel&, const Eigen::Vector3d&)>;

  HumanAwareCost(const model::RobotModel& model, const model::ArmKinematics& kinematics,
                 HumanCostWeights weights);
  void set_humans(std::vector<HumanModel> humans) { humans_ = std::move(humans); }
  void set_reach(ReachFn reach) { reach_ = std::move(reach); }

  // Eq. 19 summed over the humans. Allocation-free.
  double operator()(const model::JointVector& q) const;
  double operator()(const model::ArmFrames& frames) const;
  // The cost of one world point against one human (the inner sum of Eq. 19).
  double point_cost(const HumanModel& human, const Eigen::Vector3d& point) const;
  // World positions of the interest points at q: elbow, wrist, tcp.
  std::array<Eigen::Vector3d, 3> interest_points(const model::JointVector& q) const;
  std::array<Eigen::Vector3d, 3> interest_points(const model::ArmFrames& frames) const;

  ConfigurationCostFn as_function() const;

 private:
  const model::ArmKinematics* kinematics_;
  HumanCostWeights weights_;
  std::array<int, 3> links_{};
  std::vector<HumanModel> humans_;
  ReachFn reach_;
};

// Eq. 19 as perception computes it (see the top of this file). The humans' views
// (eyes, shoulders, reach-grid frames) are built from HumanModel::facts.
class CostmapCost {
 public:
  CostmapCost(std::shared_ptr<const perception::Costmaps> costmaps, const model::ArmKinematics& kinematics,
              HumanCostWeights weights);
  ~CostmapCost();
  CostmapCost(CostmapCost&&) noexcept;
  CostmapCost& operator=(CostmapCost&&) noexcept;

  void set_humans(const std::vector<HumanModel>& humans);
  // Allocation-free.
  double operator()(const model::JointVector& q) const;
  double operator()(const model::ArmFrames& frames) const;

 private:
  std::shared_ptr<const perception::Costmaps> costmaps_;
  std::unique_ptr<perception::ConfigurationCost> cost_;
  const model::ArmKinematics* kinematics_;
  std::vector<perception::HumanView> humans_;
};

}  // namespace heed::planner

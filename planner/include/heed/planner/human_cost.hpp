// The configuration cost of SPEC §2.4 (the paper's Eq. 19) that the human-aware
// planner minimises:
//
//   cost(h, q) = Σ_i Σ_j w_j c_j(h, FK(q, g_i))
//
// over the robot's interest points g_i (elbow, wrist, tool centre point), the humans
// in the scene and the costmaps c_j: closeness 1 − min(c_dist, D)/D (§2.1), visibility
// θ/π (§2.2) and the human's reachability (§2.3). The distance and visibility costs
// are perception's functions (perception/distance.hpp, visibility.hpp); reachability
// needs the human's precomputed grid, so it is a hook (`reach`) that returns 0 until
// the caller sets it.
//
// The planner only sees a ConfigurationCostFn, so any other cost can be plugged in.
#pragma once

#include <functional>
#include <vector>

#include "heed/core/kinematics.hpp"
#include "heed/planner/scene.hpp"

namespace heed::planner {

using ConfigurationCostFn = std::function<double(const model::JointVector&)>;

struct HumanCostWeights {
  double distance = 1.0;         // planner.cost.w_distance
  double visibility = 1.0;       // planner.cost.w_visibility
  double reach = 0.5;            // planner.cost.w_reach
  double closeness_range = 1.0;  // costmap.distance.closeness_range_m (D)
  double head_radius = 0.3;      // costmap.distance.head_radius_m (R)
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
  // The cost of one world point against one human (the inner sum of Eq. 19).
  double point_cost(const HumanModel& human, const Eigen::Vector3d& point) const;
  // World positions of the interest points at q: elbow, wrist, tcp.
  std::array<Eigen::Vector3d, 3> interest_points(const model::JointVector& q) const;

  ConfigurationCostFn as_function() const;

 private:
  const model::ArmKinematics* kinematics_;
  HumanCostWeights weights_;
  std::array<int, 3> links_{};
  std::vector<HumanModel> humans_;
  ReachFn reach_;
};

}  // namespace heed::planner

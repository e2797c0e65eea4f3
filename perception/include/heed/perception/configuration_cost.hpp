// The configuration cost of SPEC §2.4 (the paper's Eq. 19) for the planner:
//
//   cost(h, q) = Σᵢ Σⱼ wⱼ cⱼ(h, FK(q, gᵢ))
//
// over the robot's interest points gᵢ (upper arm at A3, elbow at A4, forearm at A5,
// wrist at A6, and the tcp) and the three costmaps cⱼ: closeness (1 − min(c_dist,
// D)/D of §2.1), visibility (θ/π from the human's eyes, §2.2) and the human's
// reachability (the lower of the two arms' grids, §2.3), with the weights
// planner.cost.w_distance, w_visibility, w_reach. With several humans their costs add.
//
// cost() is allocation-free and real-time safe (FK + table lookups); the Costmaps
// and the HumanViews must outlive the call.
#pragma once

#include <array>
#include <span>

#include "heed/perception/costmaps.hpp"
#include "heed/perception/human_view.hpp"

namespace heed::config { class Config; }

namespace heed::perception {

struct ConfigurationCostWeights {
  double distance = 1.0;    // planner.cost.w_distance
  double visibility = 1.0;  // planner.cost.w_visibility
  double reach = 0.5;       // planner.cost.w_reach
  static ConfigurationCostWeights from_config(const config::Config& config);
};

inline constexpr int kInterestPoints = 5;

// The per-point breakdown, for tests and the dashboard.
struct PointCosts {
  double distance = 0.0;
  double visibility = 0.0;
  double reach = 0.0;
};

class ConfigurationCost {
 public:
  ConfigurationCost(const Costmaps& costmaps, const ConfigurationCostWeights& weights);

  // World positions of the interest points at q.
  std::array<Eigen::Vector3d, kInterestPoints> interest_points(const model::JointVector& q) const;
  // The three costs of one point for one human.
  PointCosts point_costs(const HumanView& human, const Eigen::Vector3d& p) const;
  // Eq. 19.
  double cost(const model::JointVector& q, std::span<const HumanView> humans) const;

  const ConfigurationCostWeights& weights() const { return weights_; }

 private:
  const Costmaps* costmaps_;
  ConfigurationCostWeights weights_;
};

}  // namespace heed::perception

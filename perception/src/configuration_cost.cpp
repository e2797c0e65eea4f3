#include "heed/perception/configuration_cost.hpp"

#include <algorithm>

#include "heed/core/config.hpp"

namespace heed::perception {

ConfigurationCostWeights ConfigurationCostWeights::from_config(const config::Config& c) {
  ConfigurationCostWeights w;
  w.distance = c.number("planner.cost.w_distance");
  w.visibility = c.number("planner.cost.w_visibility");
  w.reach = c.number("planner.cost.w_reach");
  return w;
}

ConfigurationCost::ConfigurationCost(const Costmaps& costmaps, const ConfigurationCostWeights& weights)
    : costmaps_(&costmaps), weights_(weights) {}

std::array<Eigen::Vector3d, kInterestPoints> ConfigurationCost::interest_points(const model::JointVector& q) const {
  model::ArmFrames frames;
  const model::ArmKinematics& kin = costmaps_->kinematics();
  kin.frames(q, frames);
  // Joint origins of A3 (upper arm), A4 (elbow), A5 (forearm), A6 (wrist), and the tcp.
  return {frames.origin[2], frames.origin[3], frames.origin[4], frames.origin[5],
          kin.link_pose(frames, kin.tip_link()).translation()};
}

PointCosts ConfigurationCost::point_costs(const HumanView& human, const Eigen::Vector3d& p) const {
  PointCosts c;
  const CostmapOptions& o = costmaps_->options();
  c.distance = closeness_cost(human_distance(human.segment(o.head_radius), p), o.closeness_range);
  c.visibility = visibility_cost(human.eyes, human.gaze, p);
  c.reach = std::min(costmaps_->human_reach_cost(human.shoulders[0], 0, p),
                     costmaps_->human_reach_cost(human.shoulders[1], 1, p));
  return c;
}

double ConfigurationCost::cost(const model::JointVector& q, std::span<const HumanView> humans) const {
  if (humans.empty()) return 0.0;
  const auto points = interest_points(q);
  double total = 0.0;
  for (const HumanView& h : humans) {
    for (const Eigen::Vector3d& p : points) {
      const PointCosts c = point_costs(h, p);
      total += weights_.distance * c.distance + weights_.visibility * c.visibility + weights_.reach * c.reach;
    }
  }
  return total;
}

}  // namespace heed::perception

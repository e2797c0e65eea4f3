// Eq. 19 (see human_cost.hpp).
#include "heed/planner/human_cost.hpp"

#include "heed/core/config.hpp"
#include "heed/perception/configuration_cost.hpp"
#include "heed/perception/distance.hpp"
#include "heed/perception/human_view.hpp"
#include "heed/perception/visibility.hpp"

namespace heed::planner {

HumanCostWeights HumanCostWeights::from_config(const config::Config& config) {
  HumanCostWeights w;
  w.distance = config.number("planner.cost.w_distance");
  w.visibility = config.number("planner.cost.w_visibility");
  w.reach = config.number("planner.cost.w_reach");
  w.closeness_range = config.number("costmap.distance.closeness_range_m");
  w.head_radius = config.number("costmap.distance.head_radius_m");
  return w;
}

HumanAwareCost::HumanAwareCost(const model::RobotModel& model,
                               const model::ArmKinematics& kinematics, HumanCostWeights weights)
    : kinematics_(&kinematics), weights_(weights) {
  // Elbow: the frame of A4's child link (on the A4 axis); wrist: A6's; and the tcp.
  links_ = {model.arm_joint(3).child_link, model.arm_joint(5).child_link, model.tip_link()};
}

std::array<Eigen::Vector3d, 3> HumanAwareCost::interest_points(const model::JointVector& q) const {
  model::ArmFrames frames;
  kinematics_->frames(q, frames);
  return interest_points(frames);
}

std::array<Eigen::Vector3d, 3> HumanAwareCost::interest_points(const model::ArmFrames& frames) const {
  std::array<Eigen::Vector3d, 3> points;
  for (std::size_t i = 0; i < 3; ++i) points[i] = kinematics_->link_pose(frames, links_[i]).translation();
  return points;
}

double HumanAwareCost::point_cost(const HumanModel& human, const Eigen::Vector3d& point) const {
  const perception::HumanSegment segment{human.head, human.feet, weights_.head_radius};
  double cost = weights_.distance *
                perception::closeness_cost(perception::human_distance(segment, point),
                                           weights_.closeness_range);
  cost += weights_.visibility * perception::visibility_cost(human.head, human.gaze, point);
  if (reach_ && weights_.reach > 0.0) cost += weights_.reach * reach_(human, point);
  return cost;
}

double HumanAwareCost::operator()(const model::JointVector& q) const {
  if (humans_.empty()) return 0.0;
  model::ArmFrames frames;
  kinematics_->frames(q, frames);
  return (*this)(frames);
}

double HumanAwareCost::operator()(const model::ArmFrames& frames) const {
  if (humans_.empty()) return 0.0;
  const auto points = interest_points(frames);
  double cost = 0.0;
  for (const auto& human : humans_)
    for (const auto& p : points) cost += point_cost(human, p);
  return cost;
}

ConfigurationCostFn HumanAwareCost::as_function() const {
  return [this](const model::JointVector& q) { return (*this)(q); };
}

CostmapCost::CostmapCost(std::shared_ptr<const perception::Costmaps> costmaps,
                         const model::ArmKinematics& kinematics, HumanCostWeights weights)
    : costmaps_(std::move(costmaps)), kinematics_(&kinematics) {
  perception::ConfigurationCostWeights w;
  w.distance = weights.distance;
  w.visibility = weights.visibility;
  w.reach = weights.reach;
  cost_ = std::make_unique<perception::ConfigurationCost>(*costmaps_, w);
}
CostmapCost::~CostmapCost() = default;
CostmapCost::CostmapCost(CostmapCost&&) noexcept = default;
CostmapCost& CostmapCost::operator=(CostmapCost&&) noexcept = default;

void CostmapCost::set_humans(const std::vector<HumanModel>& humans) {
  humans_.resize(humans.size());
  for (std::size_t i = 0; i < humans.size(); ++i) perception::view_from_facts(humans[i].facts, humans_[i]);
}

double CostmapCost::operator()(const model::JointVector& q) const {
  if (humans_.empty()) return 0.0;
  model::ArmFrames frames;
  kinematics_->frames(q, frames);
  return (*this)(frames);
}

double CostmapCost::operator()(const model::ArmFrames& frames) const {
  if (humans_.empty()) return 0.0;
  // perception's interest points (ConfigurationCost::interest_points) from these frames.
  const std::array<Eigen::Vector3d, perception::kInterestPoints> points{
      frames.origin[2], frames.origin[3], frames.origin[4], frames.origin[5],
      kinematics_->link_pose(frames, kinematics_->tip_link()).translation()};
  const auto& w = cost_->weights();
  double total = 0.0;
  for (const auto& h : humans_)
    for (const auto& p : points) {
      const perception::PointCosts c = cost_->point_costs(h, p);
      total += w.distance * c.distance + w.visibility * c.visibility + w.reach * c.reach;
    }
  return total;
}

}  // namespace heed::planner

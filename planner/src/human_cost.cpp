// Eq. 19 (see human_cost.hpp).
#include "heed/planner/human_cost.hpp"

#include "heed/perception/distance.hpp"
#include "heed/perception/visibility.hpp"

namespace heed::planner {

HumanAwareCost::HumanAwareCost(const model::RobotModel& model,
                               const model::ArmKinematics& kinematics, HumanCostWeights weights)
    : kinematics_(&kinematics), weights_(weights) {
  // Elbow: the frame of A4's child link (on the A4 axis); wrist: A6's; and the tcp.
  links_ = {model.arm_joint(3).child_link, model.arm_joint(5).child_link, model.tip_link()};
}

std::array<Eigen::Vector3d, 3> HumanAwareCost::interest_points(const model::JointVector& q) const {
  model::ArmFrames frames;
  kinematics_->frames(q, frames);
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
  const auto points = interest_points(q);
  double cost = 0.0;
  for (const auto& human : humans_)
    for (const auto& p : points) cost += point_cost(human, p);
  return cost;
}

ConfigurationCostFn HumanAwareCost::as_function() const {
  return [this](const model::JointVector& q) { return (*this)(q); };
}

}  // namespace heed::planner

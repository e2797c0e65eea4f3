#include "heed/perception/reachability.hpp"

#include <cmath>
#include <limits>

namespace heed::perception {

RobotReach::RobotReach(const model::RobotModel& model, const model::ArmKinematics& kinematics,
                       const ComfortWeights& weights, double unreachable_tolerance)
    : kinematics_(&kinematics),
      weights_(weights),
      tolerance_(unreachable_tolerance),
      rest_(kinematics.rest_posture()) {
  // Links moved by the arm (anything but the root) that carry mass.
  for (int l = 1; l < static_cast<int>(model.links().size()); ++l) {
    if (model.link(l).inertial.mass <= 0.0) continue;
    mass_links_.push_back(l);
    masses_.push_back(model.link(l).inertial.mass);
    coms_.push_back(model.link(l).inertial.com);
  }
  double total_weight = 0.0;
  for (double m : masses_) total_weight += m * kGravity;
  potential_scale_ = total_weight > 0.0 ? 1.0 / (total_weight * total_weight) : 0.0;
  model::ArmFrames frames;
  kinematics.frames(rest_, frames);
  for (std::size_t i = 0; i < mass_links_.size(); ++i)
    rest_com_heights_.push_back((kinematics.link_pose(frames, mass_links_[i]) * coms_[i]).z());
  // Reach bound: the sum of the distances between successive joint origins from the
  // first joint that is off the base axis, plus the tcp; conservative (an upper bound).
  model::ArmFrames zero;
  kinematics.frames(model::JointVector::Zero(), zero);
  double length = 0.0;
  for (int j = 1; j < model::kArmDof; ++j) length += (zero.origin[static_cast<std::size_t>(j)] - zero.origin[static_cast<std::size_t>(j - 1)]).norm();
  length += (kinematics.tcp_pose(model::JointVector::Zero()).translation() - zero.origin[model::kArmDof - 1]).norm();
  reach_bound_ = zero.origin[0].norm() + length + unreachable_tolerance;
}

double RobotReach::raw_cost(const model::JointVector& q) const {
  const auto lower = kinematics_->lower_limits(), upper = kinematics_->upper_limits();
  const double f1 = displacement_cost({q.data(), model::kArmDof}, {rest_.data(), model::kArmDof});
  const double f3 = joint_limit_penalty({q.data(), model::kArmDof}, {lower.data(), model::kArmDof},
                                        {upper.data(), model::kArmDof});
  // f2 is taken relative to (Σ mᵢ g · 1 m)², so that with unit weights the three terms
  // are of comparable size (rad², a fraction, a fraction) instead of f2 in J² swamping
  // the others.
  double f2 = 0.0;
  if (weights_.potential > 0.0 && potential_scale_ > 0.0) {
    model::ArmFrames frames;
    kinematics_->frames(q, frames);
    for (std::size_t i = 0; i < mass_links_.size(); ++i) {
      const double dz = (kinematics_->link_pose(frames, mass_links_[i]) * coms_[i]).z() - rest_com_heights_[i];
      const double e = masses_[i] * kGravity * dz;
      f2 += e * e;
    }
    f2 *= potential_scale_;
  }
  return weights_.displacement * f1 + weights_.potential * f2 + weights_.limits * f3;
}

ReachSample RobotReach::sample(const Eigen::Vector3d& p) const {
  ReachSample s;
  model::IkOptions options;
  options.position_tolerance = std::min(5e-3, 0.25 * tolerance_);
  options.max_iterations = 60;
  const model::IkResult ik = kinematics_->solve_position(p, rest_, options);
  s.error = ik.position_error;
  s.reachable = ik.position_error <= tolerance_;
  s.raw_cost = s.reachable ? raw_cost(ik.q) : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace heed::perception

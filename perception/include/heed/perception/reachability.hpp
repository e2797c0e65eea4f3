// Reachability (SPEC §2.3, the paper's Eq. 4–7): for a point, the posture an agent
// would reach it with and that posture's comfort cost.
//
// A ReachSampler answers "can this agent reach p (in its own frame), and at what raw
// comfort cost": the robot from its own IK (tcp position, orientation free, rest
// posture as the null-space target); the human from the arm's generalised IK with the
// torso in the null space (HumanReach, human_reach.hpp). A point the IK cannot reach
// within costmap.reach.unreachable_tolerance_m is unreachable. The raw costs are
// normalised to [0, 1] over the reachable volume of the grid (reach_grid.hpp): the
// least comfortable reachable point costs 1, like an unreachable one.
//
// Sampling solves an IK (tens of µs): it is what the offline grid build calls, and the
// "direct computation" the grid's lookup is checked against. Thread safe (const).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "heed/core/kinematics.hpp"
#include "heed/perception/comfort.hpp"

namespace heed::perception {

struct ReachSample {
  bool reachable = false;
  double raw_cost = 0.0;  // w1 f1 + w2 f2 + w3 f3 of the posture found
  double error = 0.0;     // m, IK position error
};

class ReachSampler {
 public:
  virtual ~ReachSampler() = default;
  // p in the agent's frame (the grid's frame).
  virtual ReachSample sample(const Eigen::Vector3d& p) const = 0;
  // A radius around the frame origin beyond which nothing is reachable (lets the
  // grid build skip hopeless IK solves); +inf if unknown.
  virtual double reach_bound() const = 0;
};

// The robot: tcp position IK from the rest posture. f2 uses the links' masses and the
// height change of their centres of mass from the rest posture.
class RobotReach final : public ReachSampler {
 public:
  RobotReach(const model::RobotModel& model, const model::ArmKinematics& kinematics,
             const ComfortWeights& weights, double unreachable_tolerance);
  ReachSample sample(const Eigen::Vector3d& p) const override;
  double reach_bound() const override { return reach_bound_; }
  // The raw cost of a given posture (the comfort terms only, no IK).
  double raw_cost(const model::JointVector& q) const;

 private:
  const model::ArmKinematics* kinematics_;
  ComfortWeights weights_;
  double tolerance_;
  double reach_bound_;
  double potential_scale_ = 0.0;
  model::JointVector rest_;
  std::vector<int> mass_links_;          // arm links with mass
  std::vector<double> masses_;
  std::vector<Eigen::Vector3d> coms_;    // in the link frame
  std::vector<double> rest_com_heights_;
};

}  // namespace heed::perception

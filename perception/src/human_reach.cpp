#include "heed/perception/human_reach.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "heed/core/human_model.hpp"
#include "heed/perception/grid_file.hpp"

namespace heed::perception {
namespace {

using model::Side;

class HumanReach final : public ReachSampler {
 public:
  HumanReach(const ComfortWeights& weights, double tolerance) : weights_(weights), tolerance_(tolerance) {
    const model::HumanPosture rest = model_.rest_posture();
    const model::HumanFrames frames = model_.compute(rest);
    shoulder_from_pelvis_ = frames[model::HumanJoint::RightShoulder] - frames[model::HumanJoint::Pelvis];
    rest_upper_arm_z_ = frames.upper_arm_com[1].z();
    rest_forearm_z_ = frames.forearm_com[1].z();
    const auto& d = model_.dimensions();
    // The torso can lean the shoulder forward and sideways by roughly its lever
    // (lumbar joint → shoulder) times the flexion range; 0.5 m bounds it.
    reach_bound_ = d.upper_arm + d.forearm + d.grasp + 0.5 + tolerance;
    const double arm_weight = (model_.upper_arm_mass() + model_.forearm_mass()) * kGravity;
    potential_scale_ = 1.0 / (arm_weight * arm_weight);
    // The IK stops at a quarter of the unreachable tolerance: tighter only costs
    // iterations (the posture's comfort hardly changes over a few millimetres).
    options_.tolerance = std::min(5e-3, 0.25 * tolerance);
  }

  ReachSample sample(const Eigen::Vector3d& p) const override {
    ReachSample s;
    const Eigen::Vector3d target = shoulder_from_pelvis_ + p;  // body frame, relative to the pelvis
    const model::HumanReachResult r = model_.reach(Side::Right, target, options_);
    s.error = r.error;
    s.reachable = r.error <= tolerance_;
    if (!s.reachable) {
      s.raw_cost = std::numeric_limits<double>::quiet_NaN();
      return s;
    }
    s.raw_cost = raw_cost(r.torso, r.arm);
    return s;
  }

  double raw_cost(const model::HumanTorsoVector& torso, const model::HumanArmVector& arm) const {
    // f1 (Eq. 4): arm and torso displacement from rest (torso rest = upright, 0).
    const model::HumanArmVector& rest = model_.arm_rest();
    double f1 = displacement_cost({arm.data(), 7}, {rest.data(), 7});
    const double zero[3] = {0, 0, 0};
    f1 += displacement_cost({torso.data(), 3}, zero);
    // f3 (SPEC's Eq. 6): limits of the arm and the torso joints.
    double f3 = joint_limit_penalty({arm.data(), 7}, {model_.arm_lower().data(), 7}, {model_.arm_upper().data(), 7});
    f3 += joint_limit_penalty({torso.data(), 3}, {model_.torso_lower().data(), 3}, {model_.torso_upper().data(), 3});
    // f2 (Eq. 5): upper arm and forearm centres of mass raised from rest, relative
    // to ((m_ua + m_fa) g · 1 m)² so the terms are of comparable size.
    double f2 = 0.0;
    if (weights_.potential > 0.0) {
      model::HumanPosture posture = model_.rest_posture();
      posture.torso = torso;
      posture.arms[1] = arm;
      model::HumanFrames frames;
      model_.compute(posture, frames);
      const double masses[2] = {model_.upper_arm_mass(), model_.forearm_mass()};
      const double dz[2] = {frames.upper_arm_com[1].z() - rest_upper_arm_z_, frames.forearm_com[1].z() - rest_forearm_z_};
      f2 = potential_cost(masses, dz) * potential_scale_;
    }
    return weights_.displacement * f1 + weights_.potential * f2 + weights_.limits * f3;
  }

  double reach_bound() const override { return reach_bound_; }

  std::string fingerprint() const {
    // Everything the costs depend on: dimensions, limits, rest posture, GIK options.
    std::vector<double> v;
    const auto& d = model_.dimensions();
    for (double x : {d.height, d.mass, d.upper_arm, d.forearm, d.hand, d.grasp, d.shoulder_half_width,
                     d.shoulder_above_chest, d.chest_offset, d.spine_offset, d.upper_arm_mass_fraction,
                     d.forearm_mass_fraction, d.upper_arm_com_fraction, d.forearm_com_fraction,
                     options_.torso_weight, static_cast<double>(options_.max_iterations),
                     static_cast<double>(options_.restarts), options_.damping, options_.nullspace_gain})
      v.push_back(x);
    for (int i = 0; i < 7; ++i) {
      v.push_back(model_.arm_lower()[i]);
      v.push_back(model_.arm_upper()[i]);
      v.push_back(model_.arm_rest()[i]);
    }
    for (int i = 0; i < 3; ++i) {
      v.push_back(model_.torso_lower()[i]);
      v.push_back(model_.torso_upper()[i]);
    }
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(fnv1a(v.data(), v.size() * sizeof(double))));
    return b;
  }

 private:
  model::HumanModel model_;
  ComfortWeights weights_;
  double tolerance_;
  model::HumanReachOptions options_;
  Eigen::Vector3d shoulder_from_pelvis_ = Eigen::Vector3d::Zero();
  double rest_upper_arm_z_ = 0.0, rest_forearm_z_ = 0.0;
  double reach_bound_ = 1.5;
  double potential_scale_ = 1.0;
};

}  // namespace

std::unique_ptr<ReachSampler> make_human_reach(const ComfortWeights& weights, double unreachable_tolerance,
                                               std::string& fingerprint) {
  auto sampler = std::make_unique<HumanReach>(weights, unreachable_tolerance);
  fingerprint = sampler->fingerprint();
  return sampler;
}

}  // namespace heed::perception

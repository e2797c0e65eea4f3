#include "heed/perception/skeleton_gate.hpp"

#include <algorithm>

#include "heed/core/geometry.hpp"

namespace heed::perception {

int SkeletonGate::apply(msg::HumanSkeleton& skeleton) {
  auto it = std::find_if(humans_.begin(), humans_.end(), [&](const Human& h) { return h.id == skeleton.id; });
  if (!skeleton.tracked) {
    if (it != humans_.end()) humans_.erase(it);
    return 0;
  }
  if (it == humans_.end()) {
    it = humans_.emplace(humans_.end());
    it->id = skeleton.id;
  }
  const double t = static_cast<double>(skeleton.stamp_ns) * 1e-9;
  int replaced = 0;
  for (msg::HumanJoint& j : skeleton.joints) {
    auto joint = std::find_if(it->joints.begin(), it->joints.end(), [&](const Joint& k) { return k.name == j.name; });
    const Eigen::Vector3d z = geometry::to_eigen(j.position);
    if (joint == it->joints.end()) {
      it->joints.push_back({j.name, z, t, 0});
      continue;
    }
    const double dt = t - joint->time_s;
    // Time going back (a reset of the clock) restarts the joint with this report.
    const bool jumped = dt >= 0.0 && (z - joint->position).norm() > options_.gate_m + options_.max_speed * dt;
    if (jumped && ++joint->rejections <= options_.max_rejections) {
      j.position = {joint->position.x(), joint->position.y(), joint->position.z()};
      ++replaced;
      continue;
    }
    joint->position = z;
    joint->time_s = t;
    joint->rejections = 0;
  }
  rejected_ += replaced;
  return replaced;
}

}  // namespace heed::perception

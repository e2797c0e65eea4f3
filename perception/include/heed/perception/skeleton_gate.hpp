// The outlier gate on every joint of a tracked skeleton.
//
// A skeleton tracker now and then reports one joint far from where it is (an
// outlier, sensors.skeleton.outlier_*). A body built from such a frame has a capsule
// displaced by that much, and a separation read from it can be too large: unsafe for
// the separation monitor and for the motion-away rule. A joint is a physical point:
// between two frames it moves at most human.v_max · dt, plus the tracker's noise. A
// report further than perception.outlier_gate_m + v_max · dt from the joint's last
// accepted position is replaced by that position; after max_rejections in a row the
// report is accepted (the joint really is there, or the track was wrong), as
// TrackFilter does for the pelvis and the hands. Used by perception (the facts'
// bodies) and by the controller (the bodies the motion-away rule checks), on the same
// stream.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heed/core/messages.hpp"
#include "heed/perception/velocity_filter.hpp"

namespace heed::perception {

class SkeletonGate {
 public:
  explicit SkeletonGate(const TrackFilterOptions& options) : options_(options) {}

  // Gates `skeleton` in place (its joints; the gaze is left as reported). An untracked
  // report forgets the human: the next tracked one is taken as it comes. Returns the
  // number of joints replaced. A report older than the joint's last restarts it.
  int apply(msg::HumanSkeleton& skeleton);
  void reset() { humans_.clear(); }

  std::int64_t rejected() const { return rejected_; }

 private:
  struct Joint {
    std::string name;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double time_s = 0.0;
    int rejections = 0;
  };
  struct Human {
    std::string id;
    std::vector<Joint> joints;
  };
  TrackFilterOptions options_;
  std::vector<Human> humans_;
  std::int64_t rejected_ = 0;
};

}  // namespace heed::perception

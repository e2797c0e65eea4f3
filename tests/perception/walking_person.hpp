// A person walking past a seeded skeleton tracker, frame by frame: the set-up shared by
// the perception tests that give a filter only what the tracker reports, never the truth.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "heed/perception/sensors.hpp"

namespace heed::perception::testing {

// A 30 Hz tracker with 1 cm noise, 2 % dropouts and outliers of 0.3 m with probability
// `outlier_probability`, looking along x from 0.5 m behind the robot.
inline SkeletonTrackerOptions noisy_tracker(double outlier_probability) {
  SkeletonTrackerOptions o;
  o.noise_m = 0.01;
  o.dropout_probability = 0.02;
  o.outlier_probability = outlier_probability;
  o.outlier_m = 0.3;
  o.pose.position = {-0.5, 0, 1.6};
  return o;
}

// Steps `tracker` every millisecond over [0, end_ns] with the one person `at(t_s)`
// gives, and hands each skeleton it reports to `frame`.
inline void walk_past(SkeletonTracker& tracker, std::int64_t end_ns, const std::function<msg::HumanTruth(double)>& at,
                      const std::function<void(msg::HumanSkeleton&)>& frame) {
  std::vector<msg::HumanSkeleton> out;
  for (std::int64_t t = 0; t <= end_ns; t += 1'000'000) {
    msg::WorldTruth w;
    w.stamp_ns = t;
    w.humans.push_back(at(static_cast<double>(t) * 1e-9));
    out.clear();
    tracker.step(&w, t, out);
    for (auto& k : out) frame(k);
  }
}

}  // namespace heed::perception::testing

#include "heed/perception/velocity_filter.hpp"

namespace heed::perception {

bool TrackFilter::update(const Eigen::Vector3d& z, double t) {
  if (!initialised_) {
    position_ = z;
    velocity_.setZero();
    time_ = t;
    initialised_ = true;
    rejections_ = 0;
    samples_ = 1;
    return true;
  }
  const double dt = t - time_;
  if (!(dt > 0.0)) return false;
  const Eigen::Vector3d predicted = position_ + dt * velocity_;
  const Eigen::Vector3d innovation = z - predicted;
  if (innovation.norm() > options_.gate_m + options_.max_speed * dt) {
    if (++rejections_ <= options_.max_rejections) return false;
    // Several in a row: the point has really moved (or the track was wrong). Restart.
    position_ = z;
    velocity_.setZero();
    time_ = t;
    rejections_ = 0;
    samples_ = 1;
    return true;
  }
  rejections_ = 0;
  if (samples_ == 1) {
    // Second sample: a finite difference seeds the velocity, then the filter smooths.
    velocity_ = (z - position_) / dt;
    position_ = z;
  } else {
    position_ = predicted + options_.alpha * innovation;
    velocity_ += (options_.beta / dt) * innovation;
  }
  time_ = t;
  ++samples_;
  return true;
}

}  // namespace heed::perception

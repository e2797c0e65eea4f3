#include "heed/perception/velocity_filter.hpp"

#include "heed/core/config.hpp"

namespace heed::perception {

TrackFilterOptions TrackFilterOptions::from_config(const config::Config& c) {
  TrackFilterOptions o;
  o.alpha = c.number("perception.velocity.alpha");
  o.beta = c.number("perception.velocity.beta");
  o.gate_m = c.number("perception.outlier_gate_m");
  o.max_speed = c.number("human.v_max");
  return o;
}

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

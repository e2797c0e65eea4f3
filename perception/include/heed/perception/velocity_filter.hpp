// Position and velocity of a tracked point from a noisy, irregular, latent stream.
//
// Perception must not read velocities from the ground truth (SPEC §2.5): it estimates
// them from the sensor stream with an alpha–beta filter (a steady-state Kalman filter
// for constant velocity), which handles the irregular sample spacing that dropouts
// cause and has no lag for a point moving at constant speed. An innovation larger than
// the gate (plus the distance the point could have moved at v_max) is taken as a
// tracker outlier and skipped; after `max_rejections` in a row the filter accepts the
// new position and restarts (the point really moved). Allocation-free.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace heed::config {
class Config;
}

namespace heed::perception {

struct TrackFilterOptions {
  double alpha = 0.5;        // perception.velocity.alpha: position gain
  double beta = 0.1;         // perception.velocity.beta: velocity gain
  double gate_m = 0.2;       // perception.outlier_gate_m
  double max_speed = 3.0;    // human.v_max: widens the gate by max_speed·dt
  int max_rejections = 3;

  // perception.velocity.*, perception.outlier_gate_m and human.v_max.
  static TrackFilterOptions from_config(const config::Config& c);
};

class TrackFilter {
 public:
  TrackFilter() = default;
  explicit TrackFilter(const TrackFilterOptions& options) : options_(options) {}

  // A measurement z taken at time t (s). Returns false if rejected as an outlier.
  // Measurements older than the last accepted one are ignored (false).
  bool update(const Eigen::Vector3d& z, double t);
  void reset() { initialised_ = false; rejections_ = 0; samples_ = 0; }

  bool initialised() const { return initialised_; }
  double last_time() const { return time_; }
  int samples() const { return samples_; }
  const Eigen::Vector3d& position() const { return position_; }
  // Zero until two measurements have been accepted.
  const Eigen::Vector3d& velocity() const { return velocity_; }
  // Constant-velocity prediction to time t (compensates the sensor latency).
  Eigen::Vector3d predict(double t) const { return position_ + (t - time_) * velocity_; }

 private:
  TrackFilterOptions options_;
  bool initialised_ = false;
  int rejections_ = 0;
  int samples_ = 0;
  double time_ = 0.0;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
};

}  // namespace heed::perception

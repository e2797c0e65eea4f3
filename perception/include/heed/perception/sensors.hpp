// Sensor models: what a Kinect-like skeleton tracker, a marker-based object localiser
// and a 360° safety laser scanner would report of the twin's ground truth
// (msg::WorldTruth).
//
// Both sample the truth at their own rate (frames at k / rate_hz), and a frame taken
// at time t is released at t + latency with stamp_ns = t (the time of the
// measurement, not of publication). The skeleton tracker adds Gaussian noise to every
// joint, occasionally replaces a joint by an outlier, drops whole frames, and reports
// a human outside its field of view or range as not tracked (no joints). The
// localiser adds noise to positions and drops markers. All randomness comes from one
// seeded generator per sensor (sensors.seed), so a run is reproducible: the same
// seed and the same truth stream give the same measurements. The safety scanner casts
// its beams in one horizontal plane (shin height) against the people's legs and the
// fixtures that cross that plane, and adds Gaussian noise to each range.
//
//   SkeletonTracker tracker(SkeletonTrackerOptions::from_config(cfg), seed);
//   std::vector<msg::HumanSkeleton> out;
//   tracker.step(truth, now_ns, out);   // call once per clock step
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "heed/core/messages.hpp"
#include "heed/core/status.hpp"

namespace heed::config { class Config; }

namespace heed::perception {

// Names of the key points every tracked skeleton carries first, whatever the full
// skeleton model's joint names are (they come from the dedicated WorldTruth fields).
inline constexpr std::string_view kPelvisJoint = "pelvis";
inline constexpr std::string_view kHeadJoint = "head";
inline constexpr std::string_view kHandJoints[2] = {"left_hand", "right_hand"};  // by model::Side

// Horizontal field of view and range of a sensor placed at `position` looking along
// `yaw` (about z); also the robot's camera of SPEC §2.2.
struct SensorPose {
  Eigen::Vector3d position{-0.5, 0.0, 1.6};
  double yaw_rad = 0.0;
  Eigen::Vector3d direction() const;  // unit view direction in the horizontal plane
  // c_visib of SPEC §2.2 from this camera (the robot's view): θ/π off its axis.
  double visibility(const Eigen::Vector3d& p) const;
};

struct SkeletonTrackerOptions {
  double rate_hz = 30.0;
  double latency_s = 0.05;
  double noise_m = 0.01;
  double gaze_noise_rad = 0.05;
  double dropout_probability = 0.02;
  double outlier_probability = 0.001;
  double outlier_m = 0.3;
  double fov_deg = 120.0;
  double range_m = 6.0;
  SensorPose pose;

  static SkeletonTrackerOptions from_config(const config::Config& config);
  // The error names the key, its value and the range ("sensors.skeleton.rate_hz = 0: must be in [...]").
  Status validate() const;
};

// Whether a point is inside a sensor's horizontal field of view (fov_deg about the
// pose's direction) and range, judged in the horizontal plane.
bool in_field_of_view(const SensorPose& pose, double fov_deg, double range_m, const Eigen::Vector3d& p);

struct ObjectLocaliserOptions {
  double rate_hz = 15.0;
  double latency_s = 0.03;
  double noise_m = 0.003;
  double dropout_probability = 0.02;

  static ObjectLocaliserOptions from_config(const config::Config& config);
  Status validate() const;
};

// The 360° safety laser scanner (sensors.scanner.*): at (x_m, y_m), its scan plane at
// world z = z_m, height_m above the floor (shin height).
struct SafetyScannerOptions {
  bool enabled = true;
  double rate_hz = 25.0;
  double latency_s = 0.04;
  double range_m = 8.0;
  double resolution_deg = 0.5;
  double noise_m = 0.01;
  double leg_radius_m = 0.06;  // a shin's cross-section in the scan plane, as a circle
  Eigen::Vector3d position{0.0, 0.0, -0.42};
  double height_m = 0.3;

  static SafetyScannerOptions from_config(const config::Config& config);
  Status validate() const;
  int beams() const;  // 360° / resolution_deg, rounded
};

struct SensorStatistics {
  std::int64_t frames = 0;     // frames sampled
  std::int64_t reports = 0;    // samples emitted (per human / per object)
  std::int64_t dropped = 0;    // per human / per object samples lost
  std::int64_t outliers = 0;   // joints replaced by an outlier
  std::int64_t not_tracked = 0;  // humans reported lost (out of view or range)
};

class SkeletonTracker {
 public:
  SkeletonTracker(const SkeletonTrackerOptions& options, std::uint64_t seed);

  // Samples `truth` (the latest ground truth; may be null before the first) for every
  // frame due up to now_ns, and appends to `out` every measurement whose latency has
  // elapsed by now_ns, oldest first.
  void step(const msg::WorldTruth* truth, std::int64_t now_ns, std::vector<msg::HumanSkeleton>& out);
  // Whether a point is inside the field of view and range (horizontally).
  bool in_view(const Eigen::Vector3d& p) const;

  const SkeletonTrackerOptions& options() const { return options_; }
  const SensorStatistics& statistics() const { return stats_; }

 private:
  void sample(const msg::WorldTruth& truth, std::int64_t stamp_ns);

  SkeletonTrackerOptions options_;
  std::mt19937_64 random_;
  std::int64_t period_ns_;
  std::int64_t latency_ns_;
  std::int64_t next_frame_ns_ = 0;
  std::deque<msg::HumanSkeleton> pending_;
  SensorStatistics stats_;
};

// One marker report plus what the localiser's tracking also knows: the object's
// shape and who holds it (markers moving with a hand or the gripper).
struct ObjectMeasurement {
  msg::ObjectPose pose;
  msg::ObjectShape shape = msg::ObjectShape::Box;
  msg::Vec3 size{0, 0, 0};
  std::string holder;
};

class ObjectLocaliser {
 public:
  ObjectLocaliser(const ObjectLocaliserOptions& options, std::uint64_t seed);

  void step(const msg::WorldTruth* truth, std::int64_t now_ns, std::vector<ObjectMeasurement>& out);

  const ObjectLocaliserOptions& options() const { return options_; }
  const SensorStatistics& statistics() const { return stats_; }

 private:
  void sample(const msg::WorldTruth& truth, std::int64_t stamp_ns);

  ObjectLocaliserOptions options_;
  std::mt19937_64 random_;
  std::int64_t period_ns_;
  std::int64_t latency_ns_;
  std::int64_t next_frame_ns_ = 0;
  std::deque<ObjectMeasurement> pending_;
  SensorStatistics stats_;
};

// Casts the scanner's beams against `truth`: each person's shins (the leg segment,
// hip-knee-ankle, that crosses the scan plane; a circle of leg_radius_m) and every
// fixture whose box crosses the plane. Objects are above the plane. Pure: `noise`
// (may be null) draws each beam's error.
msg::SafetyScan cast_scan(const SafetyScannerOptions& options, const msg::WorldTruth& truth, std::int64_t stamp_ns,
                          std::mt19937_64* noise);

class SafetyScanner {
 public:
  SafetyScanner(const SafetyScannerOptions& options, std::uint64_t seed);

  // Like SkeletonTracker::step: one scan per frame due, released after the latency.
  void step(const msg::WorldTruth* truth, std::int64_t now_ns, std::vector<msg::SafetyScan>& out);
  const SafetyScannerOptions& options() const { return options_; }
  std::int64_t scans() const { return scans_; }

 private:
  SafetyScannerOptions options_;
  std::mt19937_64 random_;
  std::int64_t period_ns_;
  std::int64_t latency_ns_;
  std::int64_t next_frame_ns_ = 0;
  std::deque<msg::SafetyScan> pending_;
  std::int64_t scans_ = 0;
};

}  // namespace heed::perception

#include "heed/perception/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <numbers>

#include <Eigen/Geometry>

#include "heed/core/config.hpp"
#include "heed/perception/visibility.hpp"

namespace heed::perception {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d vec(const msg::Vec3& v) { return {v[0], v[1], v[2]}; }
msg::Vec3 arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::int64_t period_of(double rate_hz) {
  return static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
}

std::optional<std::string> check(std::string_view key, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    return std::string(key) + " = " + std::to_string(value) + ": must be in [" + std::to_string(lo) +
           ", " + std::to_string(hi) + "]";
  return std::nullopt;
}

// A random unit vector (for the direction of an outlier's error).
Eigen::Vector3d random_direction(std::mt19937_64& random) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d d(n(random), n(random), n(random));
  const double norm = d.norm();
  return norm > 1e-9 ? Eigen::Vector3d(d / norm) : Eigen::Vector3d::UnitX();
}

}  // namespace

Eigen::Vector3d SensorPose::direction() const { return {std::cos(yaw_rad), std::sin(yaw_rad), 0.0}; }

double SensorPose::visibility(const Eigen::Vector3d& p) const { return visibility_cost(position, direction(), p); }

SkeletonTrackerOptions SkeletonTrackerOptions::from_config(const config::Config& c) {
  SkeletonTrackerOptions o;
  o.rate_hz = c.number("sensors.skeleton.rate_hz");
  o.latency_s = c.number("sensors.skeleton.latency_s");
  o.noise_m = c.number("sensors.skeleton.noise_m");
  o.gaze_noise_rad = c.number("sensors.skeleton.gaze_noise_rad");
  o.dropout_probability = c.number("sensors.skeleton.dropout_probability");
  o.outlier_probability = c.number("sensors.skeleton.outlier_probability");
  o.outlier_m = c.number("sensors.skeleton.outlier_m");
  o.fov_deg = c.number("sensors.skeleton.fov_deg");
  o.range_m = c.number("sensors.skeleton.range_m");
  o.pose.position = {c.number("sensors.skeleton.x_m"), c.number("sensors.skeleton.y_m"),
                     c.number("sensors.skeleton.z_m")};
  o.pose.yaw_rad = c.number("sensors.skeleton.yaw_deg") * kDeg;
  return o;
}

std::optional<std::string> SkeletonTrackerOptions::validate() const {
  if (auto e = check("sensors.skeleton.rate_hz", rate_hz, 1e-3, 1e6)) return e;
  if (auto e = check("sensors.skeleton.latency_s", latency_s, 0, 10)) return e;
  if (auto e = check("sensors.skeleton.noise_m", noise_m, 0, 10)) return e;
  if (auto e = check("sensors.skeleton.gaze_noise_rad", gaze_noise_rad, 0, 10)) return e;
  if (auto e = check("sensors.skeleton.dropout_probability", dropout_probability, 0, 1)) return e;
  if (auto e = check("sensors.skeleton.outlier_probability", outlier_probability, 0, 1)) return e;
  if (auto e = check("sensors.skeleton.fov_deg", fov_deg, 0, 360)) return e;
  if (auto e = check("sensors.skeleton.range_m", range_m, 0, 1e3)) return e;
  return std::nullopt;
}

ObjectLocaliserOptions ObjectLocaliserOptions::from_config(const config::Config& c) {
  ObjectLocaliserOptions o;
  o.rate_hz = c.number("sensors.objects.rate_hz");
  o.latency_s = c.number("sensors.objects.latency_s");
  o.noise_m = c.number("sensors.objects.noise_m");
  o.dropout_probability = c.number("sensors.objects.dropout_probability");
  return o;
}

std::optional<std::string> ObjectLocaliserOptions::validate() const {
  if (auto e = check("sensors.objects.rate_hz", rate_hz, 1e-3, 1e6)) return e;
  if (auto e = check("sensors.objects.latency_s", latency_s, 0, 10)) return e;
  if (auto e = check("sensors.objects.noise_m", noise_m, 0, 10)) return e;
  if (auto e = check("sensors.objects.dropout_probability", dropout_probability, 0, 1)) return e;
  return std::nullopt;
}

// --- skeleton tracker ----------------------------------------------------------------

SkeletonTracker::SkeletonTracker(const SkeletonTrackerOptions& options, std::uint64_t seed)
    : options_(options),
      random_(seed ^ 0x5eedc0de5ce1e70bULL),
      period_ns_(period_of(options.rate_hz)),
      latency_ns_(static_cast<std::int64_t>(std::llround(options.latency_s * 1e9))) {
  if (auto e = options.validate()) throw std::invalid_argument("SkeletonTracker: " + *e);
}

bool SkeletonTracker::in_view(const Eigen::Vector3d& p) const {
  Eigen::Vector3d d = p - options_.pose.position;
  d.z() = 0.0;
  const double range = d.norm();
  if (range > options_.range_m) return false;
  if (range < 1e-9) return true;
  const double angle = std::acos(std::clamp(d.dot(options_.pose.direction()) / range, -1.0, 1.0));
  return angle <= 0.5 * options_.fov_deg * kDeg;
}

void SkeletonTracker::sample(const msg::WorldTruth& truth, std::int64_t stamp_ns) {
  ++stats_.frames;
  std::normal_distribution<double> noise(0.0, options_.noise_m);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const msg::HumanTruth& human : truth.humans) {
    msg::HumanSkeleton s;
    s.stamp_ns = stamp_ns;
    s.id = human.id;
    if (!in_view(vec(human.pelvis.position))) {
      ++stats_.not_tracked;
      ++stats_.reports;
      s.tracked = false;
      pending_.push_back(std::move(s));
      continue;
    }
    if (uniform(random_) < options_.dropout_probability) {
      ++stats_.dropped;
      continue;
    }
    s.tracked = true;
    auto add = [&](std::string_view name, const msg::Vec3& p) {
      Eigen::Vector3d q = vec(p) + Eigen::Vector3d(noise(random_), noise(random_), noise(random_));
      if (options_.outlier_probability > 0.0 && uniform(random_) < options_.outlier_probability) {
        ++stats_.outliers;
        q += options_.outlier_m * random_direction(random_);
      }
      s.joints.push_back({std::string(name), arr(q)});
    };
    s.joints.reserve(4 + human.joints.size());
    add(kPelvisJoint, human.pelvis.position);
    add(kHeadJoint, human.head);
    add(kHandJoints[0], human.hands[0]);
    add(kHandJoints[1], human.hands[1]);
    for (const msg::HumanJoint& j : human.joints) {
      if (j.name == kPelvisJoint || j.name == kHeadJoint || j.name == kHandJoints[0] ||
          j.name == kHandJoints[1])
        continue;
      add(j.name, j.position);
    }
    // Gaze (head orientation) noise: a small random rotation of the direction.
    std::normal_distribution<double> gaze_noise(0.0, options_.gaze_noise_rad);
    Eigen::Vector3d g = vec(human.gaze);
    if (g.norm() < 1e-9) g = Eigen::Vector3d::UnitX();
    g.normalize();
    g += Eigen::Vector3d(gaze_noise(random_), gaze_noise(random_), gaze_noise(random_));
    s.gaze = arr(g.normalized());
    ++stats_.reports;
    pending_.push_back(std::move(s));
  }
}

void SkeletonTracker::step(const msg::WorldTruth* truth, std::int64_t now_ns,
                           std::vector<msg::HumanSkeleton>& out) {
  // After a long gap (start-up, pause) do not replay a burst of frames of one truth.
  if (now_ns - next_frame_ns_ > 4 * period_ns_) next_frame_ns_ = now_ns - now_ns % period_ns_;
  while (next_frame_ns_ <= now_ns) {
    // The measurement is of the world as the truth sample shows it, stamped with its time.
    if (truth) sample(*truth, std::min(truth->stamp_ns, next_frame_ns_));
    next_frame_ns_ += period_ns_;
  }
  // Frames are released in the order they were taken; each `latency_ns_` after its
  // frame time (the stamp is the truth's time, at most one truth period older).
  while (!pending_.empty() && pending_.front().stamp_ns + latency_ns_ <= now_ns) {
    out.push_back(std::move(pending_.front()));
    pending_.pop_front();
  }
}

// --- object localiser -----------------------------------------------------------------

ObjectLocaliser::ObjectLocaliser(const ObjectLocaliserOptions& options, std::uint64_t seed)
    : options_(options),
      random_(seed ^ 0x0b1ec7ba5e11a5e5ULL),
      period_ns_(period_of(options.rate_hz)),
      latency_ns_(static_cast<std::int64_t>(std::llround(options.latency_s * 1e9))) {
  if (auto e = options.validate()) throw std::invalid_argument("ObjectLocaliser: " + *e);
}

void ObjectLocaliser::sample(const msg::WorldTruth& truth, std::int64_t stamp_ns) {
  ++stats_.frames;
  std::normal_distribution<double> noise(0.0, options_.noise_m);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const msg::ObjectTruth& object : truth.objects) {
    if (uniform(random_) < options_.dropout_probability) {
      ++stats_.dropped;
      continue;
    }
    ObjectMeasurement m;
    m.pose.stamp_ns = stamp_ns;
    m.pose.id = object.id;
    m.pose.visible = true;
    m.pose.pose = object.pose;
    for (std::size_t a = 0; a < 3; ++a) m.pose.pose.position[a] += noise(random_);
    m.shape = object.shape;
    m.size = object.size;
    m.pose.shape = object.shape;
    m.pose.size = object.size;
    m.holder = object.holder;
    ++stats_.reports;
    pending_.push_back(std::move(m));
  }
}

void ObjectLocaliser::step(const msg::WorldTruth* truth, std::int64_t now_ns,
                           std::vector<ObjectMeasurement>& out) {
  if (now_ns - next_frame_ns_ > 4 * period_ns_) next_frame_ns_ = now_ns - now_ns % period_ns_;
  while (next_frame_ns_ <= now_ns) {
    if (truth) sample(*truth, std::min(truth->stamp_ns, next_frame_ns_));
    next_frame_ns_ += period_ns_;
  }
  while (!pending_.empty() && pending_.front().pose.stamp_ns + latency_ns_ <= now_ns) {
    out.push_back(std::move(pending_.front()));
    pending_.pop_front();
  }
}

}  // namespace heed::perception

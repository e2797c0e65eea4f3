#include "heed/perception/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <numbers>

#include <Eigen/Geometry>

#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/perception/visibility.hpp"

namespace heed::perception {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d vec(const msg::Vec3& v) { return {v[0], v[1], v[2]}; }
msg::Vec3 arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::int64_t period_of(double rate_hz) {
  return static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
}

Status check(std::string_view key, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    return Error{std::string(key) + " = " + std::to_string(value) + ": must be in [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "]"};
  return {};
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

Status SkeletonTrackerOptions::validate() const {
  if (auto s = check("sensors.skeleton.rate_hz", rate_hz, 1e-3, 1e6); !s) return s;
  if (auto s = check("sensors.skeleton.latency_s", latency_s, 0, 10); !s) return s;
  if (auto s = check("sensors.skeleton.noise_m", noise_m, 0, 10); !s) return s;
  if (auto s = check("sensors.skeleton.gaze_noise_rad", gaze_noise_rad, 0, 10); !s) return s;
  if (auto s = check("sensors.skeleton.dropout_probability", dropout_probability, 0, 1); !s) return s;
  if (auto s = check("sensors.skeleton.outlier_probability", outlier_probability, 0, 1); !s) return s;
  if (auto s = check("sensors.skeleton.fov_deg", fov_deg, 0, 360); !s) return s;
  if (auto s = check("sensors.skeleton.range_m", range_m, 0, 1e3); !s) return s;
  return {};
}

ObjectLocaliserOptions ObjectLocaliserOptions::from_config(const config::Config& c) {
  ObjectLocaliserOptions o;
  o.rate_hz = c.number("sensors.objects.rate_hz");
  o.latency_s = c.number("sensors.objects.latency_s");
  o.noise_m = c.number("sensors.objects.noise_m");
  o.dropout_probability = c.number("sensors.objects.dropout_probability");
  return o;
}

Status ObjectLocaliserOptions::validate() const {
  if (auto s = check("sensors.objects.rate_hz", rate_hz, 1e-3, 1e6); !s) return s;
  if (auto s = check("sensors.objects.latency_s", latency_s, 0, 10); !s) return s;
  if (auto s = check("sensors.objects.noise_m", noise_m, 0, 10); !s) return s;
  if (auto s = check("sensors.objects.dropout_probability", dropout_probability, 0, 1); !s) return s;
  return {};
}

SafetyScannerOptions SafetyScannerOptions::from_config(const config::Config& c) {
  SafetyScannerOptions o;
  o.enabled = c.boolean("sensors.scanner.enabled");
  o.rate_hz = c.number("sensors.scanner.rate_hz");
  o.latency_s = c.number("sensors.scanner.latency_s");
  o.range_m = c.number("sensors.scanner.range_m");
  o.resolution_deg = c.number("sensors.scanner.resolution_deg");
  o.noise_m = c.number("sensors.scanner.noise_m");
  o.leg_radius_m = c.number("sensors.scanner.leg_radius_m");
  o.position = {c.number("sensors.scanner.x_m"), c.number("sensors.scanner.y_m"), c.number("sensors.scanner.z_m")};
  o.height_m = c.number("sensors.scanner.height_m");
  return o;
}

Status SafetyScannerOptions::validate() const {
  if (auto e = check("sensors.scanner.rate_hz", rate_hz, 1e-3, 1e6); !e) return e;
  if (auto e = check("sensors.scanner.latency_s", latency_s, 0, 10); !e) return e;
  if (auto e = check("sensors.scanner.range_m", range_m, 1e-3, 1e3); !e) return e;
  if (auto e = check("sensors.scanner.resolution_deg", resolution_deg, 0.01, 90); !e) return e;
  if (auto e = check("sensors.scanner.noise_m", noise_m, 0, 10); !e) return e;
  if (auto e = check("sensors.scanner.leg_radius_m", leg_radius_m, 0, 1); !e) return e;
  if (auto e = check("sensors.scanner.height_m", height_m, 0, 10); !e) return e;
  return {};
}

int SafetyScannerOptions::beams() const { return std::max(1, static_cast<int>(std::lround(360.0 / resolution_deg))); }

// --- skeleton tracker ----------------------------------------------------------------

SkeletonTracker::SkeletonTracker(const SkeletonTrackerOptions& options, std::uint64_t seed)
    : options_(options),
      random_(seed ^ 0x5eedc0de5ce1e70bULL),
      period_ns_(period_of(options.rate_hz)),
      latency_ns_(static_cast<std::int64_t>(std::llround(options.latency_s * 1e9))) {
  if (auto s = options.validate(); !s) throw std::invalid_argument("SkeletonTracker: " + s.message());
}

bool in_field_of_view(const SensorPose& pose, double fov_deg, double range_m, const Eigen::Vector3d& p) {
  Eigen::Vector3d d = p - pose.position;
  d.z() = 0.0;
  const double range = d.norm();
  if (range > range_m) return false;
  if (range < 1e-9) return true;
  const double angle = std::acos(std::clamp(d.dot(pose.direction()) / range, -1.0, 1.0));
  return angle <= 0.5 * fov_deg * kDeg;
}

bool SkeletonTracker::in_view(const Eigen::Vector3d& p) const {
  return in_field_of_view(options_.pose, options_.fov_deg, options_.range_m, p);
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

// --- safety scanner -------------------------------------------------------------------

namespace {

// Distance along the unit ray (o, d) in the plane to a circle, or +inf.
double ray_circle(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& c, double r) {
  const Eigen::Vector2d oc = c - o;
  const double along = oc.dot(d);
  const double off2 = oc.squaredNorm() - along * along;
  if (off2 > r * r) return std::numeric_limits<double>::infinity();
  const double half = std::sqrt(r * r - off2);
  if (along + half < 0) return std::numeric_limits<double>::infinity();
  return std::max(0.0, along - half);
}

// Distance along a horizontal ray to an oriented box (slabs in the box frame), or +inf.
double ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const msg::Pose& pose, const msg::Vec3& size) {
  const Eigen::Isometry3d box = geometry::to_eigen(pose);
  const Eigen::Vector3d lo = box.inverse() * o;
  const Eigen::Vector3d ld = box.linear().transpose() * d;
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double half = 0.5 * size[static_cast<std::size_t>(a)];
    if (std::abs(ld[a]) < 1e-12) {
      if (std::abs(lo[a]) > half) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (-half - lo[a]) / ld[a], tb = (half - lo[a]) / ld[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

const msg::HumanJoint* joint_named(const msg::HumanTruth& h, std::string_view name) {
  for (const auto& j : h.joints)
    if (j.name == name) return &j;
  return nullptr;
}

// Where a leg (hip, knee, ankle) crosses the plane z, in the plane; nullopt when the
// leg is above it or the skeleton lacks the joints. Below the ankle: the ankle.
std::optional<Eigen::Vector2d> leg_in_plane(const msg::HumanTruth& h, std::string_view side, double z) {
  const std::string prefix(side);
  const msg::HumanJoint* chain[3] = {joint_named(h, prefix + "_hip"), joint_named(h, prefix + "_knee"),
                                     joint_named(h, prefix + "_ankle")};
  for (const auto* j : chain)
    if (!j) return std::nullopt;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d a = vec(chain[i]->position), b = vec(chain[i + 1]->position);
    if ((a.z() - z) * (b.z() - z) > 0) continue;
    const double dz = b.z() - a.z();
    const double s = std::abs(dz) < 1e-12 ? 0.0 : (z - a.z()) / dz;
    const Eigen::Vector3d p = a + std::clamp(s, 0.0, 1.0) * (b - a);
    return Eigen::Vector2d(p.x(), p.y());
  }
  const Eigen::Vector3d ankle = vec(chain[2]->position);
  if (z < ankle.z()) return Eigen::Vector2d(ankle.x(), ankle.y());
  return std::nullopt;
}

}  // namespace

msg::SafetyScan cast_scan(const SafetyScannerOptions& options, const msg::WorldTruth& truth, std::int64_t stamp_ns,
                          std::mt19937_64* noise) {
  msg::SafetyScan scan;
  scan.stamp_ns = stamp_ns;
  scan.origin = arr(options.position);
  const int n = options.beams();
  scan.angle_min = -std::numbers::pi;
  scan.angle_increment = 2.0 * std::numbers::pi / n;
  scan.range_max = options.range_m;
  const double z = options.position.z();
  std::vector<Eigen::Vector2d> legs;
  for (const auto& h : truth.humans)
    for (std::string_view side : {"left", "right"})
      if (auto p = leg_in_plane(h, side, z)) legs.push_back(*p);
  std::vector<const msg::FixtureTruth*> fixtures;
  for (const auto& f : truth.fixtures) {
    const double zc = f.pose.position[2];
    if (std::abs(z - zc) <= 0.5 * f.size[2]) fixtures.push_back(&f);
  }
  std::normal_distribution<double> gauss(0.0, options.noise_m);
  const Eigen::Vector2d o(options.position.x(), options.position.y());
  scan.ranges.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double angle = scan.angle_min + scan.angle_increment * i;
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    double range = std::numeric_limits<double>::infinity();
    for (const auto& c : legs) range = std::min(range, ray_circle(o, d, c, options.leg_radius_m));
    for (const auto* f : fixtures)
      range = std::min(range, ray_box(options.position, Eigen::Vector3d(d.x(), d.y(), 0.0), f->pose, f->size));
    if (range <= options.range_m && noise && options.noise_m > 0) range = std::max(0.0, range + gauss(*noise));
    scan.ranges[static_cast<std::size_t>(i)] = std::min(range, options.range_m);
  }
  return scan;
}

SafetyScanner::SafetyScanner(const SafetyScannerOptions& options, std::uint64_t seed)
    : options_(options),
      random_(seed ^ 0x5afe5ca7e2d00b1eULL),
      period_ns_(period_of(options.rate_hz)),
      latency_ns_(static_cast<std::int64_t>(std::llround(options.latency_s * 1e9))) {
  if (auto s = options.validate(); !s) throw std::invalid_argument("SafetyScanner: " + s.message());
}

void SafetyScanner::step(const msg::WorldTruth* truth, std::int64_t now_ns, std::vector<msg::SafetyScan>& out) {
  if (!options_.enabled) return;
  if (now_ns - next_frame_ns_ > 4 * period_ns_) next_frame_ns_ = now_ns - now_ns % period_ns_;
  while (next_frame_ns_ <= now_ns) {
    if (truth) {
      pending_.push_back(cast_scan(options_, *truth, std::min(truth->stamp_ns, next_frame_ns_), &random_));
      ++scans_;
    }
    next_frame_ns_ += period_ns_;
  }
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
  if (auto s = options.validate(); !s) throw std::invalid_argument("ObjectLocaliser: " + s.message());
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

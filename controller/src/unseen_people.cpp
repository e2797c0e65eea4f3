#include "heed/controller/unseen_people.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <utility>

#include <Eigen/Geometry>

#include "heed/core/config.hpp"

namespace heed::controller {

UnseenParameters UnseenParameters::from_config(const config::Config& c) {
  UnseenParameters p;
  p.enabled = c.boolean("safety.unseen.enabled");
  p.speed_mps = c.number("safety.unseen.speed_mps");
  p.reach_m = c.number("safety.unseen.reach_m");
  p.body_height_m = c.number("safety.unseen.body_height_m");
  p.sample_step_m = c.number("safety.unseen.sample_step_m");
  p.max_rings = static_cast<int>(c.integer("safety.unseen.max_rings"));
  p.association_m = c.number("safety.scanner.association_m");
  p.body_radius_m = c.number("safety.scanner.body_radius_m");
  p.fixture_margin_m = c.number("safety.scanner.fixture_margin_m");
  p.cluster_gap_m = c.number("safety.scanner.cluster_gap_m");
  p.scan_timeout_s = c.number("safety.scanner.timeout_s");
  p.floor_z = c.number("sensors.scanner.z_m") - c.number("sensors.scanner.height_m");
  const auto camera = perception::SkeletonTrackerOptions::from_config(c);
  p.camera = camera.pose;
  p.camera_fov_deg = camera.fov_deg;
  p.camera_range_m = camera.range_m;
  return p;
}

UnseenPeople::UnseenPeople(const model::RobotModel& robot, const model::ArmKinematics& kinematics,
                           UnseenParameters parameters)
    : p_(parameters), body_(robot, kinematics) {}

UnseenPeople::~UnseenPeople() = default;
UnseenPeople::UnseenPeople(UnseenPeople&&) noexcept = default;
UnseenPeople& UnseenPeople::operator=(UnseenPeople&&) noexcept = default;

void UnseenPeople::on_scan(const msg::SafetyScan& scan) {
  scan_ = scan;
  have_scan_ = !scan.ranges.empty() && scan.angle_increment > 0;
  if (!have_scan_) return;
  // A sparse table of range minima: the least range over any window of beams in O(1).
  const std::size_t n = scan_.ranges.size();
  std::size_t levels = 1;
  while ((std::size_t{1} << levels) <= n) ++levels;
  minima_.resize(levels);
  minima_[0] = scan_.ranges;
  for (std::size_t l = 1; l < levels; ++l) {
    const std::size_t half = std::size_t{1} << (l - 1);
    minima_[l].resize(n - (std::size_t{1} << l) + 1);
    for (std::size_t i = 0; i < minima_[l].size(); ++i)
      minima_[l][i] = std::min(minima_[l - 1][i], minima_[l - 1][i + half]);
  }
}

double UnseenPeople::least_range(long first, long last) const {
  const long n = static_cast<long>(scan_.ranges.size());
  const long span = last - first;
  if (span + 1 >= n) return *std::min_element(scan_.ranges.begin(), scan_.ranges.end());
  first = ((first % n) + n) % n;
  last = first + span;
  if (last >= n) return std::min(least_range(first, n - 1), least_range(0, last - n));
  const auto length = static_cast<std::size_t>(last - first + 1);
  std::size_t l = 0;
  while ((std::size_t{2} << l) <= length) ++l;
  const auto a = static_cast<std::size_t>(first);
  return std::min(minima_[l][a], minima_[l][static_cast<std::size_t>(last) + 1 - (std::size_t{1} << l)]);
}

void UnseenPeople::reset() { have_scan_ = false; }

bool UnseenPeople::scan_fresh(double now_s) const {
  return have_scan_ && now_s - static_cast<double>(scan_.stamp_ns) * 1e-9 <= p_.scan_timeout_s;
}

bool UnseenPeople::seen_free(const Eigen::Vector3d& p, double now_s) const {
  if (perception::in_field_of_view(p_.camera, p_.camera_fov_deg, p_.camera_range_m, p)) return true;
  if (!scan_fresh(now_s)) return false;
  const Eigen::Vector2d d(p.x() - scan_.origin[0], p.y() - scan_.origin[1]);
  const double range = d.norm();
  if (range + p_.body_radius_m >= scan_.range_max) return false;
  // The legs of a person whose pelvis is at p are within body_radius_m of it: every
  // beam across that disc must pass beyond it.
  const double angle = std::atan2(d.y(), d.x());
  const long beam = std::lround((angle - scan_.angle_min) / scan_.angle_increment);
  const double half_width = range > p_.body_radius_m ? std::asin(p_.body_radius_m / range) : std::numbers::pi;
  const long k = static_cast<long>(std::ceil(half_width / scan_.angle_increment));
  return least_range(beam - k, beam + k) > range + p_.body_radius_m;
}

geometry::Capsule UnseenPeople::column(const Eigen::Vector2d& at, double radius) const {
  return {Eigen::Vector3d(at.x(), at.y(), p_.floor_z), Eigen::Vector3d(at.x(), at.y(), p_.floor_z + p_.body_height_m),
          radius};
}

namespace {

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 < 1e-12 ? 0.0 : std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return (a + s * ab - p).norm();
}

// Whether a point of the scan plane lies on a fixture's box (grown by `margin` in x, y).
bool on_fixture(const msg::FixtureFacts& f, const Eigen::Vector3d& p, double margin) {
  const Eigen::Vector3d local = geometry::to_eigen(f.pose).inverse() * p;
  return std::abs(local.x()) <= 0.5 * f.size[0] + margin && std::abs(local.y()) <= 0.5 * f.size[1] + margin &&
         std::abs(local.z()) <= 0.5 * f.size[2];
}

}  // namespace

void UnseenPeople::update(double now_s, const msg::SpatialFacts& facts, const model::JointVector& q,
                          const perception::HeldObject* held, const Eigen::Vector3d& robot_base,
                          const Eigen::Vector3d& tcp, std::vector<UnseenSource>& out) {
  out.clear();
  if (!p_.enabled) return;
  const Eigen::Vector2d base2(robot_base.x(), robot_base.y()), tcp2(tcp.x(), tcp.y());

  // Lost people: where they may have walked since, through what no sensor sees.
  for (const msg::HumanFacts& h : facts.humans) {
    if (h.tracked || h.last_seen_ns <= 0) continue;
    const double radius = p_.speed_mps * std::max(0.0, now_s - static_cast<double>(h.last_seen_ns) * 1e-9);
    const double step = std::max(p_.sample_step_m, radius / std::max(p_.max_rings, 1));
    const int half = static_cast<int>(std::ceil(radius / step));
    const int side = 2 * half + 1;
    const Eigen::Vector2d centre(h.pelvis[0], h.pelvis[1]);
    const auto at = [&](int i, int j) { return Eigen::Vector2d(centre + step * Eigen::Vector2d(i - half, j - half)); };
    // Shortest 8-connected paths (octile steps) from the last pelvis through cells no
    // sensor sees free; an octile length is at most kOctile times the straight one.
    constexpr double kOctile = 1.0824;  // sqrt(4 - 2 sqrt 2)
    const double reach = radius * kOctile + 1e-9;
    std::vector<double> dist(static_cast<std::size_t>(side * side), std::numeric_limits<double>::infinity());
    std::vector<std::int8_t> unseen_cell(static_cast<std::size_t>(side * side), -1);  // -1: not yet judged
    const auto cell = [&](int i, int j) { return static_cast<std::size_t>(i * side + j); };
    const auto unseen_at = [&](int i, int j) {
      auto& u = unseen_cell[cell(i, j)];
      if (u < 0) {
        const Eigen::Vector2d x = at(i, j);
        u = seen_free(Eigen::Vector3d(x.x(), x.y(), h.pelvis[2]), now_s) ? 0 : 1;
      }
      return u == 1;
    };
    using Entry = std::pair<double, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
    dist[cell(half, half)] = 0.0;
    open.push({0.0, half * side + half});
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector2d best_at = centre;
    while (!open.empty()) {
      const auto [d, index] = open.top();
      open.pop();
      const int i = index / side, j = index % side;
      if (d > dist[cell(i, j)]) continue;
      if (unseen_at(i, j)) {
        const Eigen::Vector2d x = at(i, j);
        const double to_robot = segment_distance(x, base2, tcp2);
        if (to_robot < best) {
          best = to_robot;
          best_at = x;
        }
      } else if (i != half || j != half) {
        continue;  // seen free: nobody walks through it unseen
      }
      for (int di = -1; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj) {
          const int ni = i + di, nj = j + dj;
          if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= side || nj >= side) continue;
          const double nd = d + step * ((di != 0 && dj != 0) ? std::numbers::sqrt2 : 1.0);
          if (nd > reach || nd >= dist[cell(ni, nj)] || !unseen_at(ni, nj)) continue;
          // The step itself, sampled at sample_step_m, must stay unseen: no slipping
          // through a strip the sensors see that is narrower than the grid.
          const Eigen::Vector2d from = at(i, j), to = at(ni, nj);
          const int samples = static_cast<int>(std::ceil((to - from).norm() / p_.sample_step_m));
          bool hidden = true;
          for (int k = 1; k < samples && hidden; ++k) {
            const Eigen::Vector2d x = from + (to - from) * (static_cast<double>(k) / samples);
            hidden = !seen_free(Eigen::Vector3d(x.x(), x.y(), h.pelvis[2]), now_s);
          }
          if (!hidden) continue;
          dist[cell(ni, nj)] = nd;
          open.push({nd, ni * side + nj});
        }
    }
    if (!std::isfinite(best)) continue;  // every place they could have gone is seen free
    UnseenSource s;
    s.kind = UnseenSource::Kind::Lost;
    s.id = h.id;
    s.body = column(best_at, p_.reach_m + step);
    s.separation_m = body_.distance(q, std::span(&s.body, 1), held).distance;
    out.push_back(std::move(s));
  }

  // Scanner returns nobody tracked accounts for.
  if (!scan_fresh(now_s)) return;
  const Eigen::Vector3d origin = geometry::to_eigen(scan_.origin);
  std::vector<Eigen::Vector2d> cluster;
  auto flush = [&] {
    if (cluster.empty()) return;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : cluster) c += p;
    c /= static_cast<double>(cluster.size());
    double extent = 0.0;
    for (const auto& p : cluster) extent = std::max(extent, (p - c).norm());
    UnseenSource s;
    s.kind = UnseenSource::Kind::Scan;
    s.body = column(c, extent + p_.reach_m);
    s.separation_m = body_.distance(q, std::span(&s.body, 1), held).distance;
    out.push_back(std::move(s));
    cluster.clear();
  };
  // From a beam without a return, so that a body across the first and last beams is
  // one cluster.
  const std::size_t n = scan_.ranges.size();
  std::size_t first = 0;
  while (first < n && scan_.ranges[first] < scan_.range_max) ++first;
  if (first == n) first = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (first + k) % n;
    const double r = scan_.ranges[i];
    if (!(r < scan_.range_max)) {
      flush();
      continue;
    }
    const double angle = scan_.angle_min + scan_.angle_increment * static_cast<double>(i);
    const Eigen::Vector3d p = origin + r * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
    bool known = false;
    for (const auto& f : facts.fixtures) known = known || on_fixture(f, p, p_.fixture_margin_m);
    for (const auto& h : facts.humans)
      known = known || (h.tracked && std::hypot(p.x() - h.pelvis[0], p.y() - h.pelvis[1]) <= p_.association_m);
    if (known) {
      flush();
      continue;
    }
    const Eigen::Vector2d p2(p.x(), p.y());
    if (!cluster.empty() && (p2 - cluster.back()).norm() > p_.cluster_gap_m) flush();
    cluster.push_back(p2);
  }
  flush();
}

}  // namespace heed::controller

// Generated cells and `heed eval cells` (cells.hpp says what a cell is and how its
// expectation is derived).
//
// Decisions written down here:
//  - the table, the floor, the robot's start and the skeleton sensor are the starter
//    cell's (scenarios/pick-and-place.json, config/heed.json); what varies is what a
//    user puts into it: the objects, the basket and the people;
//  - an object is within reach when a top grasp about one of its horizontal face axes
//    (yaw, yaw + π/2, ...) has a converged IK for the grasp, the pre-grasp above it
//    and the lift, with every arm joint above the table, and the open fingers' sweep
//    clear of the other objects and the basket; out of reach when its centre is
//    farther than any IK-reachable tcp position at its height, by a margin, so that no
//    grasp of any kind could reach it; objects between the two are not generated;
//  - the basket is within reach when a top-down pose above its middle, high enough
//    for the tallest object, has a converged IK;
//  - a handover partner acts where they can be seen (the skeleton sensor's pose,
//    field of view and range, with a margin), where a top-down tcp pose in front of
//    them, within their arm's reach and 0.62 m of the pelvis (where the twin's people
//    take and offer, scenarios/README.md), has a converged IK;
//  - people walk around the cell outside the interaction space (along their arrival
//    ring) and come in radially, so that no path crosses the table or the robot;
//  - every person's actions that follow a walk wait for it (after_s), since the
//    format's timeline starts an action as soon as its time has come.
#include "heed/eval/cells.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include <md4c-html.h>
#include <nlohmann/json.hpp>

#include "files.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/eval/campaign.hpp"
#include "heed/eval/junit.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/twin/scenario.hpp"

namespace heed::eval {
namespace {

using json = nlohmann::json;
using Rng = std::mt19937_64;
using V2 = Eigen::Vector2d;
namespace fs = std::filesystem;

constexpr double kPi = std::numbers::pi;

double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
bool chance(Rng& rng, double p) { return uniform(rng, 0.0, 1.0) < p; }
std::size_t pick_weighted(Rng& rng, const std::vector<double>& weights) {
  return std::discrete_distribution<std::size_t>(weights.begin(), weights.end())(rng);
}
double round3(double v) { return std::round(v * 1000.0) / 1000.0; }
json xy(const V2& p) { return json::array({round3(p.x()), round3(p.y())}); }
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
V2 at_bearing(double r, double bearing) { return {r * std::cos(bearing), r * std::sin(bearing)}; }
double bearing_of(const V2& p) { return std::atan2(p.y(), p.x()); }

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  h *= 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 31);
}

// --- footprints (convex polygons, counter-clockwise) ---------------------------------

using Polygon = std::vector<V2>;

Polygon rectangle(const V2& centre, double yaw, double half_x, double half_y) {
  const V2 u(std::cos(yaw), std::sin(yaw)), v(-std::sin(yaw), std::cos(yaw));
  return {centre - half_x * u - half_y * v, centre + half_x * u - half_y * v, centre + half_x * u + half_y * v,
          centre - half_x * u + half_y * v};
}

// A circle as a circumscribed 24-gon (never smaller than the circle).
Polygon circle(const V2& centre, double radius) {
  constexpr int kSides = 24;
  const double r = radius / std::cos(kPi / kSides);
  Polygon p;
  for (int k = 0; k < kSides; ++k) p.push_back(centre + at_bearing(r, 2 * kPi * k / kSides));
  return p;
}

double segment_distance(const V2& p, const V2& a, const V2& b) {
  const V2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// Separating-axis test of two convex polygons.
bool overlap(const Polygon& a, const Polygon& b) {
  for (const Polygon* poly : {&a, &b})
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const V2 e = (*poly)[(i + 1) % poly->size()] - (*poly)[i];
      const V2 n(-e.y(), e.x());
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& p : a) {
        amin = std::min(amin, n.dot(p));
        amax = std::max(amax, n.dot(p));
      }
      for (const auto& p : b) {
        bmin = std::min(bmin, n.dot(p));
        bmax = std::max(bmax, n.dot(p));
      }
      if (amax < bmin || bmax < amin) return false;
    }
  return true;
}

// The gap between two convex footprints (0 when they touch or overlap).
double gap(const Polygon& a, const Polygon& b) {
  if (overlap(a, b)) return 0.0;
  double d = 1e18;
  for (const Polygon* from : {&a, &b}) {
    const Polygon& to = from == &a ? b : a;
    for (const auto& p : *from)
      for (std::size_t i = 0; i < to.size(); ++i) d = std::min(d, segment_distance(p, to[i], to[(i + 1) % to.size()]));
  }
  return d;
}

// --- what the generator builds ---------------------------------------------------------

struct Object {
  std::string id;
  bool cylinder = false;
  Eigen::Vector3d size{0.05, 0.05, 0.1};  // box extents; cylinder: diameter, diameter, height
  double yaw = 0;
  Eigen::Vector3d position{0, 0, 0};      // centre
  double mass = 0.2;
  Polygon footprint() const {
    const V2 c = position.head<2>();
    return cylinder ? circle(c, 0.5 * size.x()) : rectangle(c, yaw, 0.5 * size.x(), 0.5 * size.y());
  }
  json to_json() const {
    const double sx = cylinder ? 0.5 * size.x() : size.x(), sy = cylinder ? 0.5 * size.x() : size.y();
    return {{"id", id},
            {"shape", cylinder ? "cylinder" : "box"},
            {"size", {round3(sx), round3(sy), round3(size.z())}},
            {"pose", {{"position", {round3(position.x()), round3(position.y()), round3(position.z())}}, {"yaw", round3(yaw)}}},
            {"mass", round3(mass)}};
  }
};

struct Basket {
  V2 centre{0.35, 0.35};
  double yaw = 0;
  Eigen::Vector3d size{0.24, 0.24, 0.1};
  double wall = 0.01;
  Polygon footprint() const { return rectangle(centre, yaw, 0.5 * size.x(), 0.5 * size.y()); }
};

// One person's timeline, with the times of the format (t, after_s).
// The format wants the actions' t non-decreasing: an action written with an earlier t
// than the one before (t 0: "as soon as the queue reaches it") takes the one before's.
class Timeline {
 public:
  void add(json action) {
    const double t = std::max(last_t_, action.value("t", 0.0));
    action["t"] = t;
    last_t_ = t;
    actions_.push_back(std::move(action));
  }
  json to_json() const { return actions_; }

 private:
  json actions_ = json::array();
  double last_t_ = 0;
};

}  // namespace

std::string_view to_string(Intent intent) {
  switch (intent) {
    case Intent::Take: return "take";
    case Intent::Offer: return "offer";
    case Intent::Watch: return "watch";
    case Intent::WalkPast: return "walk_past";
    case Intent::BesideBasket: return "beside_basket";
    case Intent::Hesitate: return "hesitate";
    case Intent::Leave: return "leave";
  }
  return "?";
}

Status CellOptions::validate() const {
  const auto weights = [](const std::vector<double>& w, std::size_t n, const char* what) -> Status {
    if (w.size() != n) return Error{std::string("cell options: ") + what + " has " + std::to_string(w.size()) +
                                    " weights, must have " + std::to_string(n)};
    double sum = 0;
    for (double v : w) {
      if (!(v >= 0)) return Error{std::string("cell options: ") + what + " has a negative weight"};
      sum += v;
    }
    if (sum <= 0) return Error{std::string("cell options: ") + what + " weights sum to 0"};
    return {};
  };
  if (auto s = weights(object_count_weights, 4, "object_count_weights"); !s) return s;
  if (auto s = weights(people_count_weights, 4, "people_count_weights"); !s) return s;
  if (auto s = weights(intent_weights, kIntentCount, "intent_weights"); !s) return s;
  for (const auto& [name, p] : {std::pair{"cylinder_probability", cylinder_probability},
                                {"close_pair_probability", close_pair_probability},
                                {"out_of_reach_probability", out_of_reach_probability},
                                {"blocked_basket_probability", blocked_basket_probability},
                                {"side_handover_probability", side_handover_probability}})
    if (!(p >= 0 && p <= 1)) return Error{std::string("cell options: ") + name + " = " + std::to_string(p) + ", must be in [0, 1]"};
  const auto range = [](double lo, double hi, const char* what) -> Status {
    if (!(lo > 0 && lo <= hi)) return Error{std::string("cell options: ") + what + " range [" + std::to_string(lo) + ", " +
                                            std::to_string(hi) + "] is empty or not positive"};
    return {};
  };
  if (auto s = range(object_size_min_m, object_size_max_m, "object_size"); !s) return s;
  if (auto s = range(mass_min_kg, mass_max_kg, "mass"); !s) return s;
  if (auto s = range(close_gap_min_m, close_gap_max_m, "close_gap"); !s) return s;
  if (auto s = range(handover_distance_min_m, handover_distance_max_m, "handover_distance"); !s) return s;
  if (auto s = range(wait_radius_min_m, wait_radius_max_m, "wait_radius"); !s) return s;
  if (auto s = range(arrival_ring_min_m, arrival_ring_max_m, "arrival_ring"); !s) return s;
  if (auto s = range(walk_speed_min_mps, walk_speed_max_mps, "walk_speed"); !s) return s;
  if (wait_radius_max_m >= arrival_ring_min_m)
    return Error{"cell options: the wait radius must stay inside the arrival ring"};
  if (close_gap_min_m < min_gap_m) return Error{"cell options: close_gap_min_m must be at least min_gap_m"};
  return {};
}

MixShares mix_of(const std::vector<GeneratedCell>& cells) {
  MixShares m;
  m.cells = cells.size();
  if (cells.empty()) return m;
  for (const auto& c : cells) {
    m.three_objects += c.mix.three_objects;
    m.two_people += c.mix.two_people;
    m.close_objects += c.mix.close_objects;
    m.side_handover += c.mix.side_handover;
    m.no_task += c.mix.no_task;
    m.blocked_basket += c.mix.blocked_basket;
    m.out_of_reach += c.mix.out_of_reach;
  }
  const double n = static_cast<double>(cells.size());
  for (double* v : {&m.three_objects, &m.two_people, &m.close_objects, &m.side_handover, &m.no_task, &m.blocked_basket,
                    &m.out_of_reach})
    *v /= n;
  return m;
}

// --- the generator -------------------------------------------------------------------

struct CellGenerator::Impl {
  CellOptions o;
  model::ArmKinematics kin;
  model::JointVector rest;
  // The starter cell.
  V2 table_centre{0.55, 0.0};
  V2 table_half{0.35, 0.6};
  double table_z = 0.0;
  double floor_z = -0.72;
  // The gripper, from the robot model.
  double opening = 0.1;           // fingers fully open, between the pads
  double finger_thickness = 0.01; // along the closing axis
  double finger_width = 0.02;     // across it
  double finger_below_tcp = 0.0;  // how far the fingertips reach below the tcp
  Eigen::Vector3d closing_axis_tcp = Eigen::Vector3d::UnitY();  // in the tcp frame
  // The farthest IK-reachable tcp position (horizontal distance from the base) at a
  // few heights: beyond it plus a margin nothing can be grasped.
  std::vector<std::pair<double, double>> max_reach;  // (z, distance)
  // ... and of a top-down tcp (a cheap first test before the IK of a top grasp).
  std::vector<std::pair<double, double>> top_reach;  // (z, distance)
  // The skeleton sensor.
  V2 sensor{-0.5, 0.0};
  double sensor_yaw = 0, sensor_half_fov = kPi / 3, sensor_range = 6.0;
  // The people.
  model::HumanDimensions body;
  double arm_reach = 0.6;  // shoulder to the grasp point in the palm

  Impl(const model::RobotModel& robot, const config::Config& config, CellOptions options)
      : o(std::move(options)), kin(robot), rest(robot.rest_posture()) {
    if (auto s = o.validate(); !s) throw std::invalid_argument(s.message());
    // The gripper: its joints' strokes, the first finger's collision box, and the
    // closing axis of that finger in the tcp frame.
    const auto& gripper = robot.gripper_joints();
    if (!gripper.empty()) {
      opening = 0;
      for (const int j : gripper) opening += robot.joint(j).limits.upper;
      const auto& joint = robot.joint(gripper.front());
      const auto& finger = robot.link(joint.child_link);
      const Eigen::Isometry3d tcp = kin.tcp_pose(rest);
      const Eigen::Isometry3d link = kin.link_pose(rest, joint.child_link);
      closing_axis_tcp = (tcp.rotation().transpose() * link.rotation() * joint.axis).normalized();
      if (!finger.collisions.empty()) {
        const auto& box = finger.collisions.front();
        const Eigen::Vector3d s = box.pose.rotation() * box.size;  // extents in the link frame (axis-aligned boxes)
        const Eigen::Vector3d a = joint.axis.cwiseAbs();
        finger_thickness = std::abs(s.cwiseAbs().dot(a));
        // Of the two other extents, the one along the tcp's z is the finger's length.
        const Eigen::Vector3d tcp_z_in_link = link.rotation().transpose() * tcp.rotation().col(2);
        const Eigen::Vector3d along_z = tcp_z_in_link.cwiseAbs();
        finger_width = std::abs(s.cwiseAbs().dot((Eigen::Vector3d::Ones() - a - along_z).cwiseMax(0.0)));
        // The fingertip: the box's corner farthest along the tcp's z (the approach).
        double reach = -1e9;
        for (int k = 0; k < 8; ++k) {
          const Eigen::Vector3d corner(((k & 1) ? 0.5 : -0.5) * box.size.x(), ((k & 2) ? 0.5 : -0.5) * box.size.y(),
                                       ((k & 4) ? 0.5 : -0.5) * box.size.z());
          const Eigen::Vector3d in_tcp = tcp.inverse() * (link * (box.pose * corner));
          reach = std::max(reach, in_tcp.z());
        }
        finger_below_tcp = std::max(0.0, reach);
      }
    }
    // The farthest reachable point along +x at a few heights (position only: any
    // orientation), by bisection on the IK.
    for (const double z : {0.0, 0.1, 0.2, 0.3, 0.45}) {
      double lo = 0.2, hi = 1.6;
      for (int k = 0; k < 18; ++k) {
        const double mid = 0.5 * (lo + hi);
        const auto ik = kin.solve_position(Eigen::Vector3d(mid, 0, z), rest);
        (ik.converged ? lo : hi) = mid;
      }
      max_reach.emplace_back(z, lo);
      lo = 0.2;
      hi = 1.6;
      for (int k = 0; k < 18; ++k) {
        const double mid = 0.5 * (lo + hi);
        const auto ik = kin.solve_pose(top_down(Eigen::Vector3d(mid, 0, z), 0.0), rest);
        (ik.converged ? lo : hi) = mid;
      }
      top_reach.emplace_back(z, lo);
    }
    sensor = V2(config.number("sensors.skeleton.x_m"), config.number("sensors.skeleton.y_m"));
    sensor_yaw = config.number("sensors.skeleton.yaw_deg") * kPi / 180;
    sensor_half_fov = 0.5 * config.number("sensors.skeleton.fov_deg") * kPi / 180;
    sensor_range = config.number("sensors.skeleton.range_m");
    arm_reach = body.upper_arm + body.forearm + body.grasp;
  }

  // The farthest of `table` over the heights within 0.11 m of z (the highest's above them).
  static double farthest(const std::vector<std::pair<double, double>>& table, double z) {
    double best = 0;
    for (const auto& [height, d] : table)
      if (std::abs(height - z) <= 0.11) best = std::max(best, d);
    return best > 0 ? best : table.back().second;
  }
  double reach_at(double z) const { return farthest(max_reach, z); }
  // Beyond this a top-down tcp at height z has no IK (with a margin for the bisection's steps).
  double top_reach_at(double z) const { return farthest(top_reach, z) + 0.03; }

  static Eigen::Isometry3d top_down(const Eigen::Vector3d& p, double yaw) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.translation() = p;
    return t;
  }

  bool on_table(const V2& p) const {
    return std::abs(p.x() - table_centre.x()) <= table_half.x() && std::abs(p.y() - table_centre.y()) <= table_half.y();
  }

  // A converged pose IK whose arm joints all stay above the table where they are over it.
  bool reachable(const Eigen::Isometry3d& pose) const {
    const auto ik = kin.solve_pose(pose, rest);
    if (!ik.converged) return false;
    model::ArmFrames frames;
    kin.frames(ik.q, frames);
    for (int j = 2; j < model::kArmDof; ++j) {
      const Eigen::Vector3d& p = frames.origin[static_cast<std::size_t>(j)];
      if (on_table(p.head<2>()) && p.z() < table_z + 0.04) return false;
    }
    return true;
  }

  // The tcp height of a top grasp of `obj` (the fingertips above the table).
  double grasp_height(const Object& obj) const {
    const double top = obj.position.z() + 0.5 * obj.size.z();
    return std::max(top - std::min(0.03, 0.5 * obj.size.z()), table_z + finger_below_tcp + 0.003);
  }

  // Some top grasp of `obj` fits the gripper, sweeps clear of `others` and the basket,
  // and has IK for the pre-grasp, the grasp and the lift.
  bool pickable(const Object& obj, const std::vector<Object>& others, const Basket* basket) const {
    const double z = grasp_height(obj);
    if (z > obj.position.z() + 0.5 * obj.size.z()) return false;
    if (obj.position.head<2>().norm() > top_reach_at(z)) return false;  // no IK could converge
    for (int k = 0; k < 4; ++k) {
      const double yaw = obj.yaw + k * kPi / 2;
      const Eigen::Isometry3d grasp = top_down(Eigen::Vector3d(obj.position.x(), obj.position.y(), z), yaw);
      const Eigen::Vector3d axis3 = grasp.rotation() * closing_axis_tcp;
      const V2 axis = axis3.head<2>().normalized();
      // The object's width across the fingers.
      double width = obj.size.x();
      if (!obj.cylinder) {
        const V2 ox(std::cos(obj.yaw), std::sin(obj.yaw)), oy(-std::sin(obj.yaw), std::cos(obj.yaw));
        width = std::abs(axis.dot(ox)) * obj.size.x() + std::abs(axis.dot(oy)) * obj.size.y();
      }
      if (width > opening - 0.01) continue;
      const Polygon sweep = rectangle(obj.position.head<2>(), std::atan2(axis.y(), axis.x()),
                                      0.5 * opening + finger_thickness + 0.005, 0.5 * finger_width + 0.005);
      bool clear = true;
      for (const auto& other : others)
        if (other.id != obj.id && overlap(sweep, other.footprint())) clear = false;
      if (basket != nullptr && overlap(sweep, basket->footprint())) clear = false;
      if (!clear) continue;
      Eigen::Isometry3d pre = grasp;  // also the lift
      pre.translation() += Eigen::Vector3d(0, 0, 0.1);
      if (reachable(grasp) && reachable(pre)) return true;
    }
    return false;
  }

  // Nothing could grasp it: its centre beyond every reachable tcp position, by a margin.
  bool out_of_reach(const Object& obj) const {
    return obj.position.head<2>().norm() > reach_at(obj.position.z()) + o.out_of_reach_margin_m;
  }

  bool basket_reachable(const Basket& b, double tallest) const {
    const double z = table_z + b.wall + tallest + 0.08;
    for (int k = 0; k < 4; ++k)
      if (reachable(top_down(Eigen::Vector3d(b.centre.x(), b.centre.y(), z), b.yaw + k * kPi / 2))) return true;
    return false;
  }

  bool in_view(const V2& p) const {
    const V2 d = p - sensor;
    if (d.norm() > sensor_range - 0.3) return false;
    return std::abs(wrap(bearing_of(d) - sensor_yaw)) <= sensor_half_fov - o.view_margin_deg * kPi / 180;
  }

  // Outside the table by `margin` (a body beside it).
  bool clear_of_table(const V2& p, double margin) const {
    return std::abs(p.x() - table_centre.x()) > table_half.x() + margin ||
           std::abs(p.y() - table_centre.y()) > table_half.y() + margin;
  }

  // A walked segment keeps off the table and the robot.
  bool path_clear(const V2& a, const V2& b) const {
    const double len = (b - a).norm();
    const int n = std::max(2, static_cast<int>(len / 0.05));
    for (int k = 0; k <= n; ++k) {
      const V2 p = a + (b - a) * (static_cast<double>(k) / n);
      if (!clear_of_table(p, o.body_clearance_m - 0.05) || p.norm() < 0.85) return false;
    }
    return true;
  }

  // A handover point a top-down tcp can reach in front of a person standing at `pelvis`
  // facing the base: within their arm's reach and 0.62 m of the pelvis (scenarios/README.md).
  bool handover_reachable(const V2& pelvis) const {
    const V2 toward = -pelvis.normalized();
    const double shoulder_z = floor_z + 0.818 * body.height;
    for (const double ahead : {0.45, 0.52, 0.58, 0.38})
      for (const double height : {1.05, 1.15, 0.95}) {
        const V2 p = pelvis + ahead * toward;
        const Eigen::Vector3d point(p.x(), p.y(), floor_z + height);
        const Eigen::Vector3d shoulder(pelvis.x(), pelvis.y(), shoulder_z);
        if ((point - shoulder).norm() > 0.9 * arm_reach + body.shoulder_half_width) continue;
        if (on_table(p) && point.z() < table_z + 0.15) continue;
        if (p.norm() > top_reach_at(point.z())) continue;
        if (reachable(top_down(point, bearing_of(toward)))) return true;
      }
    return false;
  }

  // --- objects ---

  Object draw_object(Rng& rng, const std::string& id, double max_width) const {
    Object obj;
    obj.id = id;
    obj.cylinder = chance(rng, o.cylinder_probability);
    const double grip_max = std::min(max_width, opening - 0.015);
    const double lo = o.object_size_min_m, hi = o.object_size_max_m;
    if (obj.cylinder) {
      const double d = uniform(rng, lo, std::max(lo, std::min(hi, grip_max)));
      obj.size = {d, d, uniform(rng, lo, hi)};
    } else {
      // One horizontal extent the gripper closes on, the other anything in the range.
      const double a = uniform(rng, lo, std::max(lo, std::min(hi, grip_max)));
      const double b = uniform(rng, lo, std::min(hi, max_width));
      obj.size = chance(rng, 0.5) ? Eigen::Vector3d(a, b, uniform(rng, lo, hi)) : Eigen::Vector3d(b, a, uniform(rng, lo, hi));
    }
    obj.yaw = uniform(rng, -kPi, kPi);
    obj.mass = uniform(rng, o.mass_min_kg, o.mass_max_kg);
    return obj;
  }

  bool fits_on_table(const Object& obj) const {
    for (const auto& c : obj.footprint())
      if (std::abs(c.x() - table_centre.x()) > table_half.x() - o.table_margin_m ||
          std::abs(c.y() - table_centre.y()) > table_half.y() - o.table_margin_m)
        return false;
    return true;
  }

  bool free_of(const Object& obj, const std::vector<Object>& placed, const Basket& basket) const {
    const Polygon f = obj.footprint();
    for (const auto& other : placed)
      if (gap(f, other.footprint()) < o.min_gap_m) return false;
    return gap(f, basket.footprint()) >= o.basket_clearance_m;
  }

  GeneratedCell generate(std::uint64_t seed, int index) const;
  GeneratedCell build(Rng& rng, std::uint64_t s, std::uint64_t seed, int index, bool far_cell) const;
};

CellGenerator::CellGenerator(const model::RobotModel& robot, const config::Config& config, CellOptions options)
    : impl_(std::make_unique<Impl>(robot, config, std::move(options))) {}
CellGenerator::~CellGenerator() = default;

GeneratedCell CellGenerator::generate(std::uint64_t seed, int index) const { return impl_->generate(seed, index); }

GeneratedCell CellGenerator::Impl::generate(std::uint64_t seed, int index) const {
  const std::uint64_t s = mix(mix(0x63656C6Cull, seed), static_cast<std::uint64_t>(index) + 1);
  Rng rng(s);
  if (!chance(rng, o.out_of_reach_probability)) return build(rng, s, seed, index, false);
  // The same generator on a table that reaches beyond the arm (the starter table's
  // far edge is within reach but for its corners).
  Impl wide = *this;
  wide.table_half.x() += 0.5 * o.far_table_extension_m;
  wide.table_centre.x() += 0.5 * o.far_table_extension_m;
  return wide.build(rng, s, seed, index, true);
}

GeneratedCell CellGenerator::Impl::build(Rng& rng, std::uint64_t s, std::uint64_t seed, int index, bool far_cell) const {
  GeneratedCell cell;
  cell.seed = static_cast<std::int64_t>(s & 0x7FFFFFFFull);
  cell.name = "cell-" + std::to_string(seed) + "-" + std::to_string(index);
  const int n_objects = static_cast<int>(pick_weighted(rng, o.object_count_weights)) + 1;

  // The basket: anywhere on the table where a place above it can be reached.
  Basket basket;
  for (int tries = 0; tries < 400; ++tries) {
    basket.size = {uniform(rng, 0.2, 0.3), uniform(rng, 0.2, 0.3), uniform(rng, 0.08, 0.12)};
    basket.yaw = uniform(rng, -kPi / 4, kPi / 4);
    basket.centre = {uniform(rng, table_centre.x() - table_half.x(), table_centre.x() + table_half.x()),
                     uniform(rng, -table_half.y(), table_half.y())};
    bool inside = true;
    for (const auto& c : basket.footprint())
      if (std::abs(c.x() - table_centre.x()) > table_half.x() - o.table_margin_m ||
          std::abs(c.y() - table_centre.y()) > table_half.y() - o.table_margin_m)
        inside = false;
    if (inside && basket_reachable(basket, o.object_size_max_m)) break;
  }

  // The objects on the table.
  std::vector<Object> objects;
  const bool want_close = n_objects >= 2 && chance(rng, o.close_pair_probability);
  bool close_done = false;
  for (int k = 0; k < n_objects; ++k) {
    for (int tries = 0; tries < 600; ++tries) {
      Object obj = draw_object(rng, "obj" + std::to_string(k + 1), o.object_size_max_m);
      const bool close = want_close && !close_done && !objects.empty() && !far_cell;
      if (close) {
        // Beside an object placed already, at a drawn gap in a drawn direction.
        const Object& next_to = objects[static_cast<std::size_t>(rng() % objects.size())];
        const double target = uniform(rng, o.close_gap_min_m, o.close_gap_max_m);
        const V2 dir = at_bearing(1.0, uniform(rng, -kPi, kPi));
        double d = 0.5 * (next_to.size.head<2>().norm() + obj.size.head<2>().norm()) + target;
        for (int it = 0; it < 12; ++it) {
          obj.position.head<2>() = next_to.position.head<2>() + d * dir;
          const double g = gap(obj.footprint(), next_to.footprint());
          if (std::abs(g - target) < 0.001) break;
          d += target - g;
        }
      } else {
        obj.position.head<2>() = V2(uniform(rng, table_centre.x() - table_half.x(), table_centre.x() + table_half.x()),
                                    uniform(rng, -table_half.y(), table_half.y()));
      }
      obj.position.z() = table_z + 0.5 * obj.size.z();
      if (!fits_on_table(obj) || !free_of(obj, objects, basket)) continue;
      if (far_cell ? !out_of_reach(obj) : !pickable(obj, objects, &basket)) continue;
      // A new object must not take an earlier one's last free grasp.
      std::vector<Object> with = objects;
      with.push_back(obj);
      bool keeps = true;
      for (const auto& earlier : objects)
        if (!far_cell && !pickable(earlier, with, &basket)) keeps = false;
      if (!keeps) continue;
      if (close) close_done = true;
      objects.push_back(obj);
      break;
    }
  }
  cell.table_objects = static_cast<int>(objects.size());
  cell.reachable_objects = far_cell ? 0 : cell.table_objects;
  for (std::size_t i = 0; i < objects.size(); ++i)
    for (std::size_t j = i + 1; j < objects.size(); ++j) {
      const double g = gap(objects[i].footprint(), objects[j].footprint());
      if (cell.min_object_gap_m < 0 || g < cell.min_object_gap_m) cell.min_object_gap_m = g;
    }

  // A basket already filled: a box wider than the gripper opens, inside its walls.
  std::vector<Object> extra;
  const bool blocked = chance(rng, o.blocked_basket_probability);
  if (blocked) {
    Object fill;
    fill.id = "basket_fill";
    fill.size = {basket.size.x() - 2 * basket.wall - 0.02, basket.size.y() - 2 * basket.wall - 0.02,
                 basket.size.z() * uniform(rng, 0.5, 0.9)};
    fill.yaw = basket.yaw;
    fill.position = {basket.centre.x(), basket.centre.y(), table_z + basket.wall + 0.5 * fill.size.z() + 0.002};
    fill.mass = uniform(rng, 0.3, 1.0);
    extra.push_back(fill);
  }

  // The people.
  int n_people = static_cast<int>(pick_weighted(rng, o.people_count_weights));
  int holds = cell.reachable_objects;  // objects the robot will hold: picked, then received
  std::vector<V2> stands;  // where people act, kept apart
  std::vector<json> humans;
  std::vector<int> free_hold_indices;
  int offers = 0;
  double latest = 0;
  // Draw intents first (takers need to know how many objects the robot will hold).
  std::vector<Intent> intents;
  for (int p = 0; p < n_people; ++p) {
    auto intent = static_cast<Intent>(pick_weighted(rng, o.intent_weights));
    if (far_cell && (intent == Intent::Take || intent == Intent::Offer)) intent = Intent::Watch;
    if (intent == Intent::Offer) ++offers;
    intents.push_back(intent);
  }
  holds += offers;
  for (int k = 1; k <= holds; ++k) free_hold_indices.push_back(k);
  int takers = 0;
  for (auto& intent : intents)
    if (intent == Intent::Take && ++takers > holds) intent = Intent::Watch;  // nothing left to give them

  const auto walk_speed = [&] { return round3(uniform(rng, o.walk_speed_min_mps, o.walk_speed_max_mps)); };
  const auto apart = [&](const V2& p) {
    for (const auto& q : stands)
      if ((p - q).norm() < 0.7) return false;
    return true;
  };
  const auto away_yaw = [&](const V2& p) { return round3(wrap(bearing_of(p) + uniform(rng, -0.9, 0.9))); };
  // Walks from `from` along a circle of radius |from| to the bearing of `to`, then
  // straight to `to`; each leg waits for the one before. Returns the time it takes.
  const auto route = [&](Timeline& tl, const V2& from, const V2& to, double speed, json first_keys,
                         bool& ok) -> double {
    std::vector<V2> legs;
    const double r = from.norm();
    const double a0 = bearing_of(from), a1 = bearing_of(to);
    const double delta = wrap(a1 - a0);
    const int steps = static_cast<int>(std::ceil(std::abs(delta) / (kPi / 6)));
    for (int k = 1; k <= steps; ++k) legs.push_back(at_bearing(r, a0 + delta * k / steps));
    legs.push_back(to);
    V2 at = from;
    double total = 0, previous = 0;
    for (std::size_t i = 0; i < legs.size(); ++i) {
      if (!path_clear(at, legs[i]) && (legs[i] - at).norm() > 1e-6) ok = false;
      json a{{"t", 0.0}, {"action", "walk_to"}, {"target", xy(legs[i])}, {"speed", speed}};
      if (i == 0)
        for (auto& [key, value] : first_keys.items()) a[key] = value;
      else
        a["after_s"] = round3(previous + 0.05);
      tl.add(a);
      previous = (legs[i] - at).norm() / speed;
      total += previous;
      at = legs[i];
    }
    return total;
  };

  int person_number = 0;
  for (const Intent intent : intents) {
    bool placed = false;
    // Drawn once, so that a side harder to place is not traded for the front.
    const bool side_wanted = chance(rng, o.side_handover_probability);
    for (int tries = 0; tries < 300 && !placed; ++tries) {
      CellPerson person;
      person.id = "h" + std::to_string(person_number + 1);
      const bool side = side_wanted;
      person.intent = intent;
      Timeline tl;
      bool ok = true;
      const double speed = walk_speed();
      const V2 start = at_bearing(uniform(rng, o.arrival_ring_min_m, o.arrival_ring_max_m), uniform(rng, -kPi, kPi));
      json human{{"id", person.id}, {"start", {{"position", xy(start)}, {"yaw", round3(wrap(bearing_of(start) + kPi))}}}};
      std::vector<Object> carried;
      V2 where = start;
      const auto handover_stand = [&](double extra_back) -> std::optional<V2> {
        const double side_min = o.side_bearing_min_deg * kPi / 180;
        const double bearing = side ? (chance(rng, 0.5) ? 1 : -1) * uniform(rng, side_min, kPi / 2)
                                    : uniform(rng, -side_min, side_min);
        const V2 p = at_bearing(uniform(rng, o.handover_distance_min_m, o.handover_distance_max_m) + extra_back, bearing);
        if (!clear_of_table(p, o.body_clearance_m) || !in_view(p) || !apart(p) || !handover_reachable(p)) return std::nullopt;
        return p;
      };
      switch (intent) {
        case Intent::Take:
        case Intent::Offer: {
          const bool take = intent == Intent::Take;
          const auto stand = handover_stand(take ? 0.0 : o.offer_stand_back_m);
          if (!stand) continue;
          where = *stand;
          const std::string hand = chance(rng, 0.5) ? "left" : "right";
          const V2 wait = at_bearing(uniform(rng, o.wait_radius_min_m, o.wait_radius_max_m), bearing_of(where));
          const double face = round3(bearing_of(-where));
          if (take) {
            // From their own bearing, so that the walk in never crosses the cell
            // whenever their hold comes.
            person.hold_index = free_hold_indices[static_cast<std::size_t>(rng() % free_hold_indices.size())];
            person.arrive_s = round3(uniform(rng, 0.0, 2.5));
            const V2 from = at_bearing(uniform(rng, o.arrival_ring_min_m, o.arrival_ring_max_m), bearing_of(where));
            human["start"] = {{"position", xy(from)}, {"yaw", round3(bearing_of(-where))}};
            human["gaze"] = json::array({round3(from.x() * 2), round3(from.y() * 2), 1.0});
            tl.add({{"t", person.arrive_s}, {"action", "walk_to"}, {"target", xy(wait)}, {"speed", speed}});
            if (!path_clear(from, wait) || !path_clear(wait, where)) ok = false;
            const double away = away_yaw(wait);
            tl.add({{"t", 0.0}, {"action", "look_away"}, {"yaw", away}});
            // Wait through the holds before theirs (the format counts nothing).
            for (int k = 1; k < person.hold_index; ++k) {
              tl.add({{"t", 0.0}, {"action", "look_away"}, {"yaw", away}, {"when", "robot_holding"}});
              tl.add({{"t", 0.0}, {"action", "look_away"}, {"yaw", away}, {"when", "robot_empty"}});
            }
            const double react = round3(uniform(rng, 0.0, 1.5));
            tl.add({{"t", 0.0}, {"action", "look_at"}, {"target", "robot"}, {"when", "robot_holding"}, {"after_s", react}});
            const double in = (where - wait).norm() / speed;
            tl.add({{"t", 0.0}, {"action", "walk_to"}, {"target", xy(where)}, {"speed", speed}});
            tl.add({{"t", 0.0}, {"action", "turn"}, {"yaw", face}, {"after_s", round3(in + 0.1)}});
            tl.add({{"t", 0.0}, {"action", "take"}, {"hand", hand}, {"presented", true}, {"after_s", 0.3}});
          } else {
            Object obj = draw_object(rng, "offered" + std::to_string(person_number + 1), opening - 0.015);
            obj.size.z() = std::min(obj.size.z(), 0.15);
            obj.mass = std::min(obj.mass, 0.3);
            obj.position = {start.x(), start.y(), 0.4};
            carried.push_back(obj);
            person.arrive_s = round3(uniform(rng, 0.0, 40.0));
            human["gaze"] = "robot";
            tl.add({{"t", 0.0}, {"action", "hold"}, {"hand", hand}, {"object", obj.id}});
            const double walk = route(tl, start, where, speed, json{{"t", person.arrive_s}}, ok);
            tl.add({{"t", 0.0}, {"action", "turn"}, {"yaw", face}, {"after_s", round3(walk + 0.1)}});
            tl.add({{"t", 0.0}, {"action", "offer"}, {"hand", hand}, {"object", obj.id},
                    {"let_go_after_s", round3(uniform(rng, 0.2, 1.2))}, {"presented", true}, {"after_s", 0.3}});
          }
          // Done: look away, then leave the way they came (out, then along the ring).
          const V2 out = at_bearing(o.arrival_ring_min_m, bearing_of(where));
          tl.add({{"t", 0.0}, {"action", "look_away"}, {"when", take ? "holding" : "empty"}, {"after_s", 1.0}});
          tl.add({{"t", 0.0}, {"action", "walk_to"}, {"target", xy(out)}, {"speed", speed}, {"after_s", 0.5}});
          tl.add({{"t", 0.0}, {"action", "leave"}, {"target", xy(at_bearing(o.arrival_ring_max_m + 1.0, bearing_of(where)))},
                  {"speed", speed}, {"after_s", round3((out - where).norm() / speed + 0.1)}});
          if (!path_clear(where, out)) ok = false;
          person.handover = true;
          break;
        }
        case Intent::Watch: {
          where = at_bearing(uniform(rng, 3.3, 4.5), uniform(rng, -kPi, kPi));
          if (!apart(where)) continue;
          person.arrive_s = round3(uniform(rng, 0.0, 30.0));
          human["gaze"] = "robot";
          const double walk = route(tl, start, where, speed, json{{"t", person.arrive_s}}, ok);
          tl.add({{"t", 0.0}, {"action", "turn"}, {"yaw", round3(bearing_of(-where))}, {"after_s", round3(walk + 0.1)}});
          if (chance(rng, 0.5))
            tl.add({{"t", 0.0}, {"action", "leave"}, {"target", xy(at_bearing(6.5, bearing_of(where)))}, {"speed", speed},
                    {"after_s", round3(uniform(rng, 5.0, 30.0))}});
          break;
        }
        case Intent::WalkPast: {
          // A chord across the cell at 1.6–3.2 m from the base, from ring to ring.
          const double d = uniform(rng, 1.6, 3.2), dir = uniform(rng, -kPi, kPi);
          const V2 normal = at_bearing(d, dir), along = at_bearing(1.0, dir + kPi / 2);
          const double half = std::sqrt(std::max(0.0, 5.5 * 5.5 - d * d));
          const V2 from = normal - half * along, to = normal + half * along;
          if (!path_clear(from, to)) continue;
          human["start"] = {{"position", xy(from)}, {"yaw", round3(bearing_of(along))}};
          person.arrive_s = round3(uniform(rng, 0.0, 40.0));
          tl.add({{"t", person.arrive_s}, {"action", "leave"}, {"target", xy(to)}, {"speed", speed}});
          where = normal;
          break;
        }
        case Intent::BesideBasket: {
          // At the table's edge nearest the basket, outside the table.
          const V2 b = basket.centre;
          std::vector<V2> edges{{table_centre.x() + table_half.x() + o.body_clearance_m, b.y()},
                                {b.x(), table_half.y() + o.body_clearance_m},
                                {b.x(), -table_half.y() - o.body_clearance_m}};
          std::sort(edges.begin(), edges.end(), [&](const V2& p, const V2& q) { return (p - b).norm() < (q - b).norm(); });
          where = edges.front() + V2(uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1));
          if (!clear_of_table(where, o.body_clearance_m - 0.02) || where.norm() < 0.9 || !apart(where)) continue;
          person.arrive_s = round3(uniform(rng, 0.0, 20.0));
          const double walk = route(tl, start, where, speed, json{{"t", person.arrive_s}}, ok);
          tl.add({{"t", 0.0}, {"action", "look_away"}, {"yaw", away_yaw(where)}, {"after_s", round3(walk + 0.1)}});
          const V2 out = at_bearing(o.arrival_ring_min_m, bearing_of(where));
          tl.add({{"t", 0.0}, {"action", "walk_to"}, {"target", xy(out)}, {"speed", speed},
                  {"after_s", round3(uniform(rng, 4.0, 15.0))}});
          tl.add({{"t", 0.0}, {"action", "leave"}, {"target", xy(at_bearing(6.5, bearing_of(where)))}, {"speed", speed},
                  {"after_s", round3((out - where).norm() / speed + 0.1)}});
          if (!path_clear(where, out)) ok = false;
          break;
        }
        case Intent::Hesitate: {
          // Stops at the edge of the interaction space, looks at the robot, leaves.
          where = at_bearing(uniform(rng, 2.6, 3.4), uniform(rng, -kPi, kPi));
          if (!apart(where)) continue;
          person.arrive_s = round3(uniform(rng, 0.0, 30.0));
          const double walk = route(tl, start, where, speed, json{{"t", person.arrive_s}}, ok);
          tl.add({{"t", 0.0}, {"action", "turn"}, {"yaw", round3(bearing_of(-where))}, {"after_s", round3(walk + 0.1)}});
          tl.add({{"t", 0.0}, {"action", "look_at"}, {"target", "robot"}});
          tl.add({{"t", 0.0}, {"action", "look_away"}, {"after_s", round3(uniform(rng, 2.0, 6.0))}});
          tl.add({{"t", 0.0}, {"action", "leave"}, {"target", xy(at_bearing(6.5, bearing_of(where)))}, {"speed", speed},
                  {"after_s", 0.5}});
          break;
        }
        case Intent::Leave: {
          // Near the table at the start, looking elsewhere; leaves at a drawn time.
          where = at_bearing(uniform(rng, 1.3, 2.5), uniform(rng, -kPi, kPi));
          if (!clear_of_table(where, o.body_clearance_m) || !apart(where)) continue;
          human["start"] = {{"position", xy(where)}, {"yaw", away_yaw(where)}};
          human["gaze"] = json::array({round3(where.x() * 3), round3(where.y() * 3), 1.0});
          person.arrive_s = round3(uniform(rng, 1.0, 15.0));
          const V2 out = at_bearing(o.arrival_ring_min_m, bearing_of(where));
          tl.add({{"t", person.arrive_s}, {"action", "walk_to"}, {"target", xy(out)}, {"speed", speed}});
          tl.add({{"t", 0.0}, {"action", "leave"}, {"target", xy(at_bearing(6.5, bearing_of(where)))}, {"speed", speed},
                  {"after_s", round3((out - where).norm() / speed + 0.1)}});
          if (!path_clear(where, out)) ok = false;
          break;
        }
      }
      if (!ok) continue;
      person.bearing_rad = bearing_of(where);
      person.distance_m = where.norm();
      person.at_side = std::abs(person.bearing_rad) >= o.side_bearing_min_deg * kPi / 180;
      person.visible = in_view(where);
      if (intent == Intent::Take) std::erase(free_hold_indices, person.hold_index);
      for (auto& c : carried) extra.push_back(c);
      stands.push_back(where);
      human["timeline"] = tl.to_json();
      humans.push_back(human);
      latest = std::max(latest, person.arrive_s);
      cell.people.push_back(person);
      ++person_number;
      placed = true;
    }
  }
  // Offers that found no place: their object was never added, so fewer holds.
  int offers_placed = 0;
  for (const auto& p : cell.people) offers_placed += p.intent == Intent::Offer;
  const int total_holds = cell.reachable_objects + offers_placed;
  int gives = 0;
  for (const auto& p : cell.people)
    if (p.intent == Intent::Take && p.hold_index <= total_holds) ++gives;
  for (auto& p : cell.people)
    if (p.intent == Intent::Take && p.hold_index > total_holds) p.handover = false;

  // The expectation, from how the cell was built.
  for (int k = 0; k < cell.reachable_objects; ++k) cell.expected_tasks.push_back("pick");
  for (int k = 0; k < offers_placed; ++k) cell.expected_tasks.push_back("receive");
  for (int k = 0; k < gives; ++k) cell.expected_tasks.push_back("give");
  for (int k = 0; k < total_holds - gives; ++k) cell.expected_tasks.push_back("place");

  cell.mix.three_objects = cell.table_objects >= 3;
  cell.mix.two_people = cell.people.size() >= 2;
  cell.mix.close_objects = cell.min_object_gap_m >= 0 && cell.min_object_gap_m < 0.08;
  cell.mix.side_handover = false;
  for (const auto& p : cell.people)
    if (p.handover && p.at_side) cell.mix.side_handover = true;
  cell.mix.no_task = cell.expected_tasks.empty();
  cell.mix.blocked_basket = blocked;
  cell.mix.out_of_reach = far_cell;

  json objects_json = json::array();
  for (const auto& obj : objects) objects_json.push_back(obj.to_json());
  for (const auto& obj : extra) objects_json.push_back(obj.to_json());
  const double basket_top = table_z + basket.wall + 0.5 * basket.size.z();
  std::ostringstream description;
  description << "generated cell " << index << " of campaign seed " << seed << ": " << cell.table_objects
              << " object(s) on the table" << (far_cell ? " beyond the arm's reach" : "") << (blocked ? ", the basket already filled" : "")
              << ", " << cell.people.size() << " person(s):";
  for (const auto& p : cell.people)
    description << " " << p.id << " " << to_string(p.intent) << (p.intent == Intent::Take ? " (object " + std::to_string(p.hold_index) + " held)" : "")
                << (p.at_side ? " at the side" : "") << ";";
  description << " expected tasks in any order.";
  const double duration = std::ceil(o.base_duration_s + latest + o.duration_per_task_s * static_cast<double>(cell.expected_tasks.size()));
  json doc{{"name", cell.name},
           {"description", description.str()},
           {"seed", cell.seed},
           {"duration_limit_s", cell.mix.no_task ? std::max(30.0, std::ceil(latest + 20.0)) : duration},
           {"scene",
            {{"floor_z", floor_z},
             {"table", {{"top", {{"position", {table_centre.x(), table_centre.y(), table_z}}}},
                        {"size", {2 * table_half.x(), 2 * table_half.y(), table_z - floor_z}}}},
             {"objects", objects_json},
             {"basket", {{"id", "basket"},
                         {"pose", {{"position", {round3(basket.centre.x()), round3(basket.centre.y()), table_z}}, {"yaw", round3(basket.yaw)}}},
                         {"size", {round3(basket.size.x()), round3(basket.size.y()), round3(basket.size.z())}},
                         {"wall", basket.wall}}},
             {"place_targets", json::array({{{"id", "basket"},
                                             {"position", {round3(basket.centre.x()), round3(basket.centre.y()), round3(basket_top)}}}})}}},
           {"robot", {{"initial_posture", {0.0, 0.5236, 0.0, 1.5708, 0.0, 1.0472, 0.0}}, {"gripper", "open"}}},
           {"humans", humans},
           {"expect", {{"tasks", cell.expected_tasks}, {"order", "any"}, {"success", true}, {"safety", {{"max_contacts", 0}}}}}};
  cell.json = doc.dump(1);
  cell.problems = twin::check_scenario(cell.json, cell.name + ".json");
  return cell;
}

// --- the campaign ----------------------------------------------------------------------

namespace {

std::string fmt(double v, int digits = 1) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
std::string percent(double share) { return fmt(100.0 * share, 1) + " %"; }

// A failure's class: each reason of the observer's failure text with its numbers and
// quoted names replaced, so that cells failing the same way fall in one row; the
// unmet expectation as the tasks that are missing.
std::vector<std::string> failure_classes(const TrialOutcome& o, const GeneratedCell& cell) {
  std::vector<std::string> classes;
  if (!o.crash.empty() || !o.ran) return {o.crash.empty() ? "no result" : "run did not finish: " + o.crash.substr(0, o.crash.find(" ("))};
  std::string text = o.failure;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find("; ", start);
    if (end == std::string::npos) end = text.size();
    std::string part = text.substr(start, end - start);
    start = end + 2;
    if (part.rfind("tasks completed", 0) == 0) {
      std::map<std::string, int> missing;
      for (const auto& t : cell.expected_tasks) ++missing[t];
      for (const auto& t : o.tasks_completed)
        if (auto it = missing.find(t); it != missing.end() && it->second > 0) --it->second;
      std::string m;
      for (const auto& [t, n] : missing)
        if (n > 0) m += (m.empty() ? "" : ", ") + t;
      classes.push_back("expected tasks not completed (missing " + (m.empty() ? std::string("none") : m) + ")");
      continue;
    }
    std::string out;
    bool digits = false, quoted = false;
    for (char ch : part) {
      if (ch == '\'') {
        if (!quoted) out += "'…'";
        quoted = !quoted;
        continue;
      }
      if (quoted) continue;
      const bool d = (ch >= '0' && ch <= '9') || (digits && (ch == '.' || ch == 'e'));
      if (d && !digits) out += '#';
      if (!d) out += ch;
      digits = d;
    }
    // Signs, then coordinates and vectors ("(#, #, #)", "[#, #]") as one token.
    for (std::size_t p = out.find("-#"); p != std::string::npos; p = out.find("-#")) out.erase(p, 1);
    for (const char* v : {"(#, #, #, #, #, #, #)", "(#, #, #)", "[#, #, #]", "[#, #]"})
      for (std::size_t p = out.find(v); p != std::string::npos; p = out.find(v)) out.replace(p, std::strlen(v), "(…)");
    classes.push_back(out);
  }
  if (classes.empty()) classes.push_back(o.contacts > 0 ? "contact" : "failed");
  return classes;
}

std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  const auto cell = [](std::string s) {
    for (std::size_t p = s.find('|'); p != std::string::npos; p = s.find('|', p + 2)) s.replace(p, 1, "\\|");
    return s;
  };
  std::string t = "|";
  for (const auto& h : header) t += " " + cell(h) + " |";
  t += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) t += "---|";
  t += "\n";
  for (const auto& r : rows) {
    t += "|";
    for (const auto& c : r) t += " " + cell(c) + " |";
    t += "\n";
  }
  return t;
}

void html_chunk(const MD_CHAR* text, MD_SIZE size, void* out) { static_cast<std::string*>(out)->append(text, size); }

struct IntentRow {
  int people = 0, cells = 0, cells_ok = 0, handovers_expected = 0, handovers_done = 0;
};

}  // namespace

int run_cells_campaign(const CellsCampaignOptions& a, const config::Config& config) {
  constexpr const char* who = "heed eval cells";
  {
    auto maps = perception::Costmaps::load(config, {});
    if (!maps.costmaps) {
      std::fprintf(stderr, "%s: costmaps: %s\n", who, maps.message.c_str());
      return 1;
    }
  }
  const fs::path out = a.out;
  fs::create_directories(out / "scenarios");
  const auto robot = model::RobotModel::load_default();
  const CellGenerator generator(robot, config);
  std::vector<int> indices = a.indices;
  if (indices.empty())
    for (int i = 0; i < a.count; ++i) indices.push_back(i);
  // Every shard generates the whole list (the cells do not depend on one another) and
  // runs the indices i with position % shards == shard - 1.
  std::vector<GeneratedCell> cells;
  std::vector<TrialJob> jobs;
  int invalid = 0;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(a.shards)) != a.shard - 1) continue;
    GeneratedCell cell = generator.generate(a.seed, indices[k]);
    TrialJob job;
    job.name = cell.name;
    job.participant = "cells";
    job.trial = indices[k];
    job.seed = cell.seed;
    job.scenario_path = fs::absolute(out / "scenarios" / (cell.name + ".json"));
    if (!write_text(job.scenario_path, cell.json + "\n")) {
      std::fprintf(stderr, "%s: cannot write %s\n", who, job.scenario_path.c_str());
      return 1;
    }
    // The written file through the loader's own check, as `heed scenario check` does.
    for (const auto& problem : twin::check_scenario_file(job.scenario_path)) {
      std::fprintf(stderr, "%s: generated cell invalid: %s\n", who, problem.c_str());
      ++invalid;
    }
    cells.push_back(std::move(cell));
    jobs.push_back(std::move(job));
  }
  if (invalid > 0) return 1;

  RunnerOptions ro;
  ro.out = out;
  ro.config = config;
  ro.jobs = a.jobs;
  ro.progress = !a.quiet;
  ro.trial_timeout_s = a.timeout_s;
  ro.mcap = a.mcap != "none";
  ro.mcap_failed_only = a.mcap == "failed";
  ro.mcap_rate_hz = a.mcap_rate_hz;
  ro.label = who;
  const auto started = std::chrono::steady_clock::now();
  const auto outcomes = run_trials(jobs, ro);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  if (!a.junit.empty())
    if (auto s = write_junit(a.junit, who, junit_cases("cells", outcomes), wall_s); !s) {
      std::fprintf(stderr, "%s: --junit: %s\n", who, s.message().c_str());
      return 1;
    }

  // --- the figures ---
  std::size_t runs = 0, succeeded = 0, not_finished = 0, safety_bad = 0;
  std::int64_t contacts = 0, touches = 0, stop_violations = 0, stop_demands = 0;
  std::map<std::string, int> classes;
  std::map<std::string, std::vector<std::string>> class_cells;
  std::array<IntentRow, kIntentCount> by_intent{};
  std::map<int, std::pair<int, int>> by_objects, by_people;  // count → (cells, successes)
  json failures = json::array();
  json cells_json = json::array();
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& o = outcomes[i];
    const auto& cell = cells[i];
    if (o.crash == "not run (interrupted)") continue;
    ++runs;
    // The run record: its safety figures and the handovers in the twin.
    json record;
    {
      std::ifstream f(o.run_json);
      try {
        f >> record;
      } catch (const json::exception&) {
        record = json::object();
      }
    }
    std::int64_t violations = 0;
    if (record.contains("safety") && record["safety"].is_object())
      violations = record["safety"].value("stop_violations", std::int64_t{0});
    stop_violations += violations;
    stop_demands += o.stop_demands;
    std::set<std::string> handed;  // people who handed over with the robot
    if (record.contains("events") && record["events"].is_array())
      for (const auto& e : record["events"]) {
        if (e.value("kind", "") != "handover" || e.value("source", "") != "twin") continue;
        const std::string d = e.value("detail", "");
        for (const auto& p : cell.people)
          if (d.find(" to " + p.id + "/") != std::string::npos || d.rfind(p.id + "/", 0) == 0) handed.insert(p.id);
      }
    const bool ok = o.success;
    if (ok) ++succeeded;
    if (!o.crash.empty() || !o.ran) ++not_finished;
    if (o.safety_checked && !o.safety_ok) ++safety_bad;
    contacts += o.contacts;
    touches += o.touches_at_rest;
    std::set<Intent> present;
    for (const auto& p : cell.people) {
      auto& row = by_intent[static_cast<std::size_t>(p.intent)];
      ++row.people;
      if (p.handover) {
        ++row.handovers_expected;
        if (handed.contains(p.id)) ++row.handovers_done;
      }
      present.insert(p.intent);
    }
    for (const auto intent : present) {
      auto& row = by_intent[static_cast<std::size_t>(intent)];
      ++row.cells;
      if (ok) ++row.cells_ok;
    }
    auto& bo = by_objects[cell.table_objects];
    ++bo.first;
    bo.second += ok;
    auto& bp = by_people[static_cast<int>(cell.people.size())];
    ++bp.first;
    bp.second += ok;
    std::vector<std::string> why;
    if (!ok) {
      why = failure_classes(o, cell);
      for (const auto& c : why) {
        ++classes[c];
        class_cells[c].push_back(cell.name);
      }
      failures.push_back({{"cell", cell.name},
                          {"index", o.job.trial},
                          {"seed", o.job.seed},
                          {"scenario", o.job.scenario_path.string()},
                          {"replay", replay_command(o) + " --json"},
                          {"failure", o.failure},
                          {"classes", why},
                          {"tasks_expected", cell.expected_tasks},
                          {"tasks_completed", o.tasks_completed},
                          {"contacts", o.contacts},
                          {"stop_violations", violations},
                          {"log", o.log.string()},
                          {"mcap", o.mcap.empty() ? json(nullptr) : json(o.mcap.string())}});
    }
    json people = json::array();
    for (const auto& p : cell.people)
      people.push_back({{"id", p.id},
                        {"intent", std::string(to_string(p.intent))},
                        {"bearing_deg", round3(p.bearing_rad * 180 / kPi)},
                        {"distance_m", round3(p.distance_m)},
                        {"arrive_s", p.arrive_s},
                        {"at_side", p.at_side},
                        {"visible", p.visible},
                        {"hold_index", p.hold_index},
                        {"handover_expected", p.handover},
                        {"handed_over", handed.contains(p.id)}});
    cells_json.push_back({{"cell", cell.name},
                          {"index", o.job.trial},
                          {"seed", o.job.seed},
                          {"success", ok},
                          {"table_objects", cell.table_objects},
                          {"min_object_gap_m", cell.min_object_gap_m < 0 ? json(nullptr) : json(round3(cell.min_object_gap_m))},
                          {"people", people},
                          {"tasks_expected", cell.expected_tasks},
                          {"tasks_completed", o.tasks_completed},
                          {"sim_s", o.sim_s},
                          {"wall_s", o.wall_s},
                          {"mix", {{"three_objects", cell.mix.three_objects},
                                   {"two_people", cell.mix.two_people},
                                   {"close_objects", cell.mix.close_objects},
                                   {"side_handover", cell.mix.side_handover},
                                   {"no_task", cell.mix.no_task},
                                   {"blocked_basket", cell.mix.blocked_basket},
                                   {"out_of_reach", cell.mix.out_of_reach}}}});
  }
  std::vector<GeneratedCell> ran_cells;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (outcomes[i].crash != "not run (interrupted)") ran_cells.push_back(cells[i]);
  const MixShares mix = mix_of(ran_cells);
  const double rate = runs == 0 ? 0.0 : static_cast<double>(succeeded) / static_cast<double>(runs);
  json intents = json::object();
  for (int k = 0; k < kIntentCount; ++k) {
    const auto& r = by_intent[static_cast<std::size_t>(k)];
    intents[std::string(to_string(static_cast<Intent>(k)))] = {
        {"people", r.people},
        {"cells", r.cells},
        {"cells_succeeded", r.cells_ok},
        {"success_rate", r.cells == 0 ? json(nullptr) : json(static_cast<double>(r.cells_ok) / r.cells)},
        {"handovers_expected", r.handovers_expected},
        {"handovers_done", r.handovers_done}};
  }
  json reasons = json::object();
  for (const auto& [c, n] : classes) reasons[c] = n;
  const json mix_json{{"cells", mix.cells},
                      {"three_or_more_objects", mix.three_objects},
                      {"two_or_more_people", mix.two_people},
                      {"objects_closer_than_8cm", mix.close_objects},
                      {"handover_at_robot_side", mix.side_handover},
                      {"no_task_expected", mix.no_task},
                      {"blocked_basket", mix.blocked_basket},
                      {"objects_out_of_reach", mix.out_of_reach}};
  json summary{{"campaign", "cells"},
               {"command", a.command},
               {"seed", a.seed},
               {"count", a.count},
               {"shard", a.shard},
               {"shards", a.shards},
               {"runs", runs},
               {"succeeded", succeeded},
               {"success_rate", rate},
               {"contacts_with_arm_moving", contacts},
               {"touches_at_rest", touches},
               {"stop_violations", stop_violations},
               {"protective_stop_demands", stop_demands},
               {"safety_invariant_failures", safety_bad},
               {"runs_not_finished", not_finished},
               {"wall_s", wall_s},
               {"jobs", a.jobs},
               {"mix", mix_json},
               {"intents", intents},
               {"failures_by_class", reasons},
               {"failures", failures},
               {"cells", cells_json}};
  if (!write_text(out / "summary.json", summary.dump(2) + "\n")) {
    std::fprintf(stderr, "%s: cannot write %s\n", who, (out / "summary.json").c_str());
    return 1;
  }

  // --- the report ---
  std::string md = "# heed: generated cells\n\n";
  md += std::to_string(runs) + " generated cells (campaign seed " + std::to_string(a.seed) +
        "), each run in process, lock-step, against the outcome the generator derived from how it built the cell "
        "(eval/include/heed/eval/cells.hpp). Command: `" + a.command + "`; " + fmt(wall_s, 1) + " s wall, " +
        fmt(60.0 * static_cast<double>(runs) / std::max(1e-9, wall_s), 1) + " runs per minute.\n\n";
  md += "## Result\n\n";
  md += markdown_table(
      {"figure", "value"},
      {{"success rate", percent(rate) + " (" + std::to_string(succeeded) + "/" + std::to_string(runs) + ")"},
       {"contacts with the arm moving (must be 0)", std::to_string(contacts)},
       {"commands moving the arm during a protective stop (must be 0)", std::to_string(stop_violations)},
       {"runs whose safety invariants failed", std::to_string(safety_bad)},
       {"touches of the arm at rest (a person moving into it)", std::to_string(touches)},
       {"protective stop demands", std::to_string(stop_demands)},
       {"runs that did not finish (crash, timeout)", std::to_string(not_finished)}});
  md += "\n## The mix of cells\n\n";
  md += markdown_table({"share of cells", "value", "required"},
                       {{"3 or more objects on the table", percent(mix.three_objects), "≥ 30 %"},
                        {"2 or more people", percent(mix.two_people), "≥ 30 %"},
                        {"objects less than 8 cm apart", percent(mix.close_objects), "≥ 20 %"},
                        {"a handover to or from a person at the robot's side", percent(mix.side_handover), "≥ 20 %"},
                        {"no task expected", percent(mix.no_task), "≤ 10 %"},
                        {"the basket already filled", percent(mix.blocked_basket), ""},
                        {"objects beyond the arm's reach", percent(mix.out_of_reach), ""}});
  md += "\n## By intent\n\nA cell counts once per intent it has; a handover is done when the twin saw the object "
        "change hands between the robot and that person.\n\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (int k = 0; k < kIntentCount; ++k) {
      const auto& r = by_intent[static_cast<std::size_t>(k)];
      rows.push_back({std::string(to_string(static_cast<Intent>(k))), std::to_string(r.people), std::to_string(r.cells),
                      r.cells == 0 ? "–" : percent(static_cast<double>(r.cells_ok) / r.cells),
                      r.handovers_expected == 0 ? "–" : std::to_string(r.handovers_done) + "/" + std::to_string(r.handovers_expected)});
    }
    md += markdown_table({"intent", "people", "cells", "cells succeeded", "handovers done"}, rows);
  }
  md += "\n## By number of objects and people\n\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (const auto& [n, v] : by_objects)
      rows.push_back({std::to_string(n) + " object(s)", std::to_string(v.first), percent(static_cast<double>(v.second) / v.first)});
    for (const auto& [n, v] : by_people)
      rows.push_back({std::to_string(n) + " person(s)", std::to_string(v.first), percent(static_cast<double>(v.second) / v.first)});
    md += markdown_table({"cells with", "cells", "succeeded"}, rows);
  }
  md += "\n## Failures by class\n\n";
  if (classes.empty()) {
    md += "None.\n";
  } else {
    md += "A failing cell counts once per reason it failed for (numbers as #, names as '…').\n\n";
    std::vector<std::pair<std::string, int>> rows(classes.begin(), classes.end());
    std::stable_sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) { return x.second > y.second; });
    std::vector<std::vector<std::string>> table;
    for (const auto& [c, n] : rows) {
      std::string some;
      const auto& names = class_cells[c];
      for (std::size_t k = 0; k < std::min<std::size_t>(3, names.size()); ++k) some += (k ? ", " : "") + names[k];
      table.push_back({c, std::to_string(n), some});
    }
    md += markdown_table({"class", "cells", "e.g."}, table);
  }
  md += "\n## Failing cells\n\n";
  if (failures.empty()) {
    md += "None.\n";
  } else {
    std::vector<std::vector<std::string>> table;
    for (const auto& f : failures)
      table.push_back({f["cell"].get<std::string>(), std::to_string(f["seed"].get<long>()), f["failure"].get<std::string>(),
                       "`" + f["replay"].get<std::string>() + "`"});
    md += markdown_table({"cell", "seed", "why", "replay"}, table);
  }
  if (!write_text(out / "report.md", md)) {
    std::fprintf(stderr, "%s: cannot write report.md\n", who);
    return 1;
  }
  std::string body;
  md_html(md.data(), static_cast<MD_SIZE>(md.size()), html_chunk, &body, MD_FLAG_TABLES, 0);
  if (!write_text(out / "report.html", "<!doctype html><meta charset=\"utf-8\"><title>heed: generated cells</title>\n" + body)) {
    std::fprintf(stderr, "%s: cannot write report.html\n", who);
    return 1;
  }
  std::fprintf(stderr,
               "%s: %zu cells in %.1f s; success rate %.1f %% (%zu/%zu); contacts with the arm moving %lld; commands "
               "moving the arm during a protective stop %lld; mix: 3+ objects %.0f %%, 2+ people %.0f %%, objects < 8 cm "
               "apart %.0f %%, side handover %.0f %%, no task %.0f %%; report %s\n",
               who, runs, wall_s, 100 * rate, succeeded, runs, static_cast<long long>(contacts),
               static_cast<long long>(stop_violations), 100 * mix.three_objects, 100 * mix.two_people,
               100 * mix.close_objects, 100 * mix.side_handover, 100 * mix.no_task, (out / "report.md").c_str());
  for (const auto& o : outcomes)
    if (o.crash == "not run (interrupted)") return 130;
  return contacts == 0 && stop_violations == 0 && safety_bad == 0 ? 0 : 1;
}

}  // namespace heed::eval

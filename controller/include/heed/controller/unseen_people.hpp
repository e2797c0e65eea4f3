// People the cameras do not see, for the separation monitor (SPEC §7).
//
// The skeleton tracker sees a cone in front of the robot; a person beside or behind
// it, or one who has left that cone, is not in the tracked bodies the monitor judges
// c_dist(h, r) on. Two sources make such people known to safety, each judged by the
// monitor as a person approaching at the unseen speed (ISO/TS 15066's 1.6 m/s,
// safety.unseen.speed_mps), whatever they were last measured doing:
//
//  * Lost people. A person perception once tracked and has now lost (SpatialFacts:
//    tracked false, last_seen_ns > 0) may have walked speed·(now − last seen) from
//    their last measured pelvis, but only through places no sensor sees free: outside
//    the skeleton tracker's field of view and range (it would track them there), and
//    where some safety-scanner beam across the disc of body_radius_m about that place
//    stops short of it (their legs would return one). The region is that geodesic
//    disc on a grid about the last pelvis (spacing the larger of sample_step_m and its
//    radius / max_rings; shortest 8-connected paths, their lengths allowed the octile
//    metric's excess over the straight line; each step sampled at sample_step_m, so
//    that nobody slips through a seen strip narrower than the grid). Its cell nearest to the robot stands
//    for the person: a vertical column from the floor to body_height_m, of radius
//    reach_m (how far an unseen body reaches about its pelvis) plus the grid spacing,
//    whose exact distance to the robot (FCL, perception::BodyDistance) is the
//    separation. The sensors' view is taken as it is now. It stays until the person
//    is tracked again.
//  * Scanner returns. Every return of the last safety scan (no older than
//    safety.scanner.timeout_s) that is neither on a fixture of the cell map (its box
//    in the scan plane, grown by fixture_margin_m) nor within association_m of a
//    tracked person's pelvis (the tracker measures that person) is someone unseen.
//    Consecutive returns less than cluster_gap_m apart form one cluster; each cluster
//    is a column of radius (its own radius + reach_m).
//
// safety.unseen.enabled = false drops both (only the tracked bodies, as the paper).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "heed/core/geometry.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/messages.hpp"
#include "heed/perception/body_distance.hpp"
#include "heed/perception/sensors.hpp"

namespace heed::config {
class Config;
}

namespace heed::controller {

struct UnseenParameters {
  bool enabled = true;             // safety.unseen.enabled
  double speed_mps = 1.6;          // safety.unseen.speed_mps
  double reach_m = 0.85;           // safety.unseen.reach_m
  double body_height_m = 2.0;      // safety.unseen.body_height_m
  double sample_step_m = 0.1;      // safety.unseen.sample_step_m
  int max_rings = 20;              // safety.unseen.max_rings
  double association_m = 0.5;      // safety.scanner.association_m
  double body_radius_m = 0.25;     // safety.scanner.body_radius_m
  double fixture_margin_m = 0.05;  // safety.scanner.fixture_margin_m
  double cluster_gap_m = 0.2;      // safety.scanner.cluster_gap_m
  double scan_timeout_s = 0.2;     // safety.scanner.timeout_s
  double floor_z = -0.72;          // sensors.scanner.z_m − sensors.scanner.height_m
  // The skeleton tracker's field of view (sensors.skeleton.*): where it sees.
  perception::SensorPose camera;
  double camera_fov_deg = 120.0;
  double camera_range_m = 6.0;

  static UnseenParameters from_config(const config::Config& config);
};

struct UnseenSource {
  enum class Kind { Lost, Scan };
  Kind kind = Kind::Scan;
  std::string id;             // the lost person's id; "" for a scanner cluster
  geometry::Capsule body;     // the column standing for them
  double separation_m = 1e9;  // its distance to the robot (and the held object)
};

class UnseenPeople {
 public:
  UnseenPeople(const model::RobotModel& robot, const model::ArmKinematics& kinematics, UnseenParameters parameters);
  ~UnseenPeople();
  UnseenPeople(UnseenPeople&&) noexcept;
  UnseenPeople& operator=(UnseenPeople&&) noexcept;

  void on_scan(const msg::SafetyScan& scan);
  void reset();
  // Replaces `out` with the unseen people for the robot at `q` holding `held` (may be
  // null), `robot_base` and `tcp` the points the sample nearest to the robot is
  // chosen by (the horizontal segment between them).
  void update(double now_s, const msg::SpatialFacts& facts, const model::JointVector& q,
              const perception::HeldObject* held, const Eigen::Vector3d& robot_base, const Eigen::Vector3d& tcp,
              std::vector<UnseenSource>& out);
  // Whether a sensor sees that nobody's pelvis is at `p` (horizontally) now.
  bool seen_free(const Eigen::Vector3d& p, double now_s) const;
  bool scan_fresh(double now_s) const;
  const UnseenParameters& parameters() const { return p_; }

 private:
  geometry::Capsule column(const Eigen::Vector2d& at, double radius) const;
  // The least range over beams first..last (indices taken modulo the beam count).
  double least_range(long first, long last) const;

  UnseenParameters p_;
  perception::BodyDistance body_;
  msg::SafetyScan scan_;
  bool have_scan_ = false;
  std::vector<std::vector<double>> minima_;  // sparse table: minima_[l][i] = min ranges[i, i + 2^l)
};

}  // namespace heed::controller

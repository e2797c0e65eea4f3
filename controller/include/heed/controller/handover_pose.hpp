// Where GIVE presents the object (SPEC §3 GIVE, §2.3, §7): the handover pose from the
// human's reach, within the robot's reach, where the separation monitor lets the arm
// stop.
//
// The hand. GIVE targets the hand with the lowest reachability cost (SPEC §3): the
// executive's choice when it names one, else the hand whose c_reach(h, hand) in the
// facts is lower. That hand's arm drives the pose: the points are scored in its
// shoulder frame.
//
// The candidates. A grid of grid_step_m over the half space in front of that shoulder
// toward the robot, out to the arm's length (heed's human model). Each point p (the
// object's centre) is kept when
//   - the chosen arm reaches it comfortably: c_reach(h, p) < K_reachability, from the
//     human reachability costmap of SPEC §2.3 (Eq. 4–7; the grid perception uses);
//     without costmaps (unit tests of the task layer), the hand's displacement from
//     where it is, as a share of the arm's length, stands in for that cost (like the
//     costmap's, least at the hand's rest); and the person sees it there
//     (c_visib(h, p) < K_visibility, SPEC §2.2);
//   - the robot reaches it: p within robot.reach_m of the base and an IK of the tcp
//     that holds the object there as it is held now;
//   - the arm may stop there: c_dist(h, r) of that configuration (robot links and the
//     held object against the person's body capsules, perception::BodyDistance) is at
//     least the protective separation distance of a stopped arm and a still person,
//     computed by the separation monitor's own SeparationMonitor::protective_distance
//     (so a change of the monitor carries over), plus clearance_m. (The
//     object's bounding sphere is tested first, so that no IK is solved for a point
//     that cannot pass.)
// They come ranked by c_reach, lowest first (the most comfortable for that arm), in
// bands of reach_band; within a band, the point the other hand reaches more easily
// first (a person may still take it with either); at most `candidates` of them (each
// a goal for the planner, which drops the ones that collide).
//
// Not real-time safe (IK, FCL). Not thread-safe (the distance query keeps scratch).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "heed/controller/separation_monitor.hpp"
#include "heed/controller/task_parameters.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/messages.hpp"
#include "heed/perception/body_distance.hpp"
#include "heed/perception/costmaps.hpp"

namespace heed::controller {

struct HandoverCandidate {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the object's centre
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  model::JointVector q = model::JointVector::Zero();
  double reach_cost = 1.0;     // c_reach(h, point) of the chosen arm
  double separation_m = 0.0;   // c_dist(h, r) at q
  double protective_m = 0.0;   // S_p of the stopped arm, from the monitor
};

class HandoverPlanner {
 public:
  HandoverPlanner(const model::RobotModel& robot, const model::ArmKinematics& kinematics, SeparationMonitor monitor,
                  HandoverParameters parameters, const model::HumanModel& human = model::HumanModel(),
                  std::shared_ptr<const perception::Costmaps> costmaps = nullptr);
  ~HandoverPlanner();
  HandoverPlanner(const HandoverPlanner&) = delete;
  HandoverPlanner& operator=(const HandoverPlanner&) = delete;

  // The hand GIVE presents to: `preferred` (0 left, 1 right) when it names one, else
  // the one with the lower reach cost in the facts.
  static int chosen_hand(const msg::HumanFacts& human, int preferred);

  // S_p of a stopped arm and a still person (the monitor's function).
  double protective_distance() const;

  // c_reach(h, p) of `hand`'s arm of `human` (the costmap, or the stand-in above).
  double reach_cost(const msg::HumanFacts& human, int hand, const Eigen::Vector3d& p) const;

  // The best point for `hand` of `human` by reach, visibility and the robot's reach
  // alone (no IK: where an object picked for that person goes next).
  std::optional<Eigen::Vector3d> point(const msg::HumanFacts& human, int hand) const;

  // GIVE: poses presenting `object` (held with its centre at `object_in_tcp` in the
  // tcp frame) to `hand` of `human`, best first; empty when there is none (the person
  // is out of the robot's reach, or too near to stop beside).
  std::vector<HandoverCandidate> give(const msg::HumanFacts& human, int hand, const msg::ObjectFacts& object,
                                      const Eigen::Isometry3d& object_in_tcp, const model::JointVector& seed);

  const HandoverParameters& parameters() const { return p_; }
  void set_parameters(const HandoverParameters& p) { p_ = p; }
  const SeparationMonitor& monitor() const { return monitor_; }
  void set_monitor(const SeparationMonitor& monitor) { monitor_ = monitor; }

 private:
  struct Scored {
    Eigen::Vector3d point;
    double reach;        // c_reach of the chosen arm
    double band;         // its band of reach_band
    double other_reach;  // c_reach of the other arm
  };
  // The grid's points that pass the reach, visibility and robot-reach tests, best first.
  std::vector<Scored> scored_points(const msg::HumanFacts& human, int hand) const;
  double reach_cost_at(const perception::ShoulderFrame& shoulder, const Eigen::Vector3d& hand_now, int hand,
                       const Eigen::Vector3d& p) const;

  const model::ArmKinematics& kinematics_;
  SeparationMonitor monitor_;
  HandoverParameters p_;
  model::HumanDimensions body_;
  std::shared_ptr<const perception::Costmaps> costmaps_;
  std::unique_ptr<perception::BodyDistance> distance_;
};

}  // namespace heed::controller

// What perception knows of one human at one instant: the tracked key points, the
// estimated velocities, the frames the costmaps are looked up in, and the body
// capsules for c_dist(h, r). Built from a tracked skeleton (msg::HumanSkeleton, joint
// names of core/human_model.hpp), or from the planner's HumanFacts snapshot (which
// carries fewer points: the rest is filled in from the body model's proportions).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heed/core/geometry.hpp"
#include "heed/core/messages.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/distance.hpp"

namespace heed::perception {

struct HumanView {
  std::string id;
  bool tracked = false;
  std::int64_t last_seen_ns = 0;  // time of the last measurement (0: none)
  Eigen::Vector3d pelvis{0, 0, 1.0};
  Eigen::Vector3d pelvis_velocity{0, 0, 0};
  Eigen::Vector3d head{0, 0, 1.7};   // p1 of Eq. 1
  Eigen::Vector3d feet{0, 0, 0};     // p2 of Eq. 1 (between the ankles, or below the pelvis)
  Eigen::Vector3d eyes{0, 0, 1.65};
  Eigen::Vector3d gaze{1, 0, 0};     // unit
  std::array<Eigen::Vector3d, 2> hands{};          // by model::Side (0 left, 1 right)
  std::array<Eigen::Vector3d, 2> hand_velocity{};
  std::array<ShoulderFrame, 2> shoulders{};        // the reach grids' frames
  std::vector<geometry::Capsule> body;             // for c_dist(h, r)

  HumanSegment segment(double head_radius) const { return {head, feet, head_radius}; }
};

// From a tracked skeleton. Points the skeleton lacks are filled in from the body
// model (e.g. shoulders from the head and the torso heading). Velocities are left 0:
// the caller sets them from its filters. Allocates (the capsule list).
void view_from_skeleton(const msg::HumanSkeleton& skeleton, HumanView& out);

// From the facts the planner receives (pelvis, gaze, hands): head, feet, shoulders
// and body are estimated from a standing body of the model's proportions.
void view_from_facts(const msg::HumanFacts& facts, HumanView& out);

}  // namespace heed::perception

// The human's reachability sampler (SPEC §2.3): generalised IK of the right arm with
// the torso joints in the null space (kept near the rest posture), from the human
// model of core/human_model.hpp, and the comfort cost of the posture found.
//
// Frame: the right shoulder frame at the rest posture (origin at the shoulder joint,
// x forward, y to the human's left, z up); see costmaps.hpp for the lookup.
#pragma once

#include <memory>
#include <string>

#include "heed/perception/reachability.hpp"

namespace heed::perception {

// `fingerprint` receives a hash of everything in the human model the costs depend on
// (segment lengths, joint limits, rest posture, masses), for the grid file's
// parameters.
std::unique_ptr<ReachSampler> make_human_reach(const ComfortWeights& weights, double unreachable_tolerance,
                                               std::string& fingerprint);

}  // namespace heed::perception

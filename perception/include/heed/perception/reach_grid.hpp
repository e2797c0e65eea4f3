// A reachability costmap: the grid of SPEC §2.3 built offline from a ReachSampler,
// its normalisation, and the lookup in the agent's frame.
//
// build_reach_grid() samples every node (IK from the rest posture at each node, so
// the result does not depend on the scan order and the build splits over threads),
// then maps the raw costs of the reachable nodes linearly onto [0, 1] (least raw cost
// → 0, largest → 1); unreachable nodes and everything outside the grid cost 1.
// normalise() applies the same map to a directly computed sample, so a lookup at a
// node equals the direct computation there.
#pragma once

#include <cstdint>
#include <string>

#include "heed/perception/grid.hpp"
#include "heed/perception/reachability.hpp"

namespace heed::perception {

struct ReachGrid {
  Grid3 grid;              // normalised cost per node, 1 where unreachable
  double raw_min = 0.0;    // raw cost mapped to 0
  double raw_max = 1.0;    // raw cost mapped to 1
  std::int64_t reachable_nodes = 0;

  double normalise(const ReachSample& s) const {
    if (!s.reachable) return 1.0;
    const double span = raw_max - raw_min;
    if (!(span > 0.0)) return 0.0;
    return std::clamp((s.raw_cost - raw_min) / span, 0.0, 1.0);
  }
  // Real-time safe: trilinear lookup, 1 outside the grid.
  double lookup(const Eigen::Vector3d& p_agent) const { return grid.lookup(p_agent, 1.0); }

  // "raw_min=...\nraw_max=...\nreachable_nodes=...\n" and back (the file's metadata).
  std::string metadata() const;
  [[nodiscard]] bool parse_metadata(const std::string& text);
};

// threads <= 0: std::thread::hardware_concurrency().
ReachGrid build_reach_grid(const ReachSampler& sampler, const GridSpec& spec, int threads = 0);

}  // namespace heed::perception

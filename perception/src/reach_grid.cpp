#include "heed/perception/reach_grid.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <thread>
#include <vector>

namespace heed::perception {

std::string ReachGrid::metadata() const {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "raw_min=%.17g\nraw_max=%.17g\nreachable_nodes=%lld\n", raw_min, raw_max,
                static_cast<long long>(reachable_nodes));
  return buffer;
}

bool ReachGrid::parse_metadata(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  int found = 0;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    try {
      if (key == "raw_min") { raw_min = std::stod(value); ++found; }
      else if (key == "raw_max") { raw_max = std::stod(value); ++found; }
      else if (key == "reachable_nodes") { reachable_nodes = std::stoll(value); ++found; }
    } catch (const std::exception&) {
      return false;
    }
  }
  return found == 3;
}

ReachGrid build_reach_grid(const ReachSampler& sampler, const GridSpec& spec, int threads) {
  ReachGrid out;
  out.grid = Grid3(spec, 1.0f);
  const std::size_t n = spec.node_count();
  std::vector<double> raw(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<unsigned char> sampled(n, 0);
  const double bound = sampler.reach_bound();
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  // Runs `visit(i, j, k)` over z-slices handed out by an atomic counter (slices
  // differ a lot in cost), on `threads` threads.
  auto parallel = [&](const auto& visit) {
    std::atomic<int> next_slice{0};
    auto work = [&] {
      for (int k = next_slice++; k < spec.size[2]; k = next_slice++)
        for (int j = 0; j < spec.size[1]; ++j)
          for (int i = 0; i < spec.size[0]; ++i) visit(i, j, k);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
  };
  auto sample_node = [&](int i, int j, int k) {
    const std::size_t idx = out.grid.index(i, j, k);
    if (sampled[idx]) return;
    sampled[idx] = 1;
    const Eigen::Vector3d p = spec.node(i, j, k);
    if (p.norm() > bound) return;
    const ReachSample s = sampler.sample(p);
    if (s.reachable) raw[idx] = s.raw_cost;
  };

  // Coarse to fine. An IK that fails costs ten times one that succeeds (it runs to
  // its iteration limit and restarts), and most of the grid is out of reach. So the
  // nodes of a lattice `stride` times coarser (10 cm) are solved first, and a fine
  // node is solved only if a corner of its coarse cell is reachable; the others are
  // unreachable without an IK. A reachable pocket that enters a coarse cell without
  // reaching any of its corners (thinner than 10 cm) would be missed: the reachable
  // volume of an arm is one thick blob. Checked with the default parameters: the
  // human grid at 5 cm has 30 847 reachable nodes this way and when every node in
  // reach_bound() is solved; at 2.5 cm 246 006 both this way and when every node
  // within two coarse cells of a reachable coarse node is solved.
  const int stride = std::max(1, static_cast<int>(std::floor(0.1 / spec.resolution + 1e-9)));
  if (stride == 1) {
    parallel(sample_node);
  } else {
    const std::array<int, 3> coarse{(spec.size[0] - 1) / stride + 1, (spec.size[1] - 1) / stride + 1,
                                    (spec.size[2] - 1) / stride + 1};
    parallel([&](int i, int j, int k) {
      if (i % stride == 0 && j % stride == 0 && k % stride == 0) sample_node(i, j, k);
    });
    auto coarse_reachable = [&](int ci, int cj, int ck) {
      if (ci < 0 || cj < 0 || ck < 0 || ci >= coarse[0] || cj >= coarse[1] || ck >= coarse[2]) return false;
      return !std::isnan(raw[out.grid.index(ci * stride, cj * stride, ck * stride)]);
    };
    parallel([&](int i, int j, int k) {
      // The corners of the coarse cell holding the node.
      const int ci = i / stride, cj = j / stride, ck = k / stride;
      for (int dk = 0; dk <= 1; ++dk)
        for (int dj = 0; dj <= 1; ++dj)
          for (int di = 0; di <= 1; ++di)
            if (coarse_reachable(ci + di, cj + dj, ck + dk)) {
              sample_node(i, j, k);
              return;
            }
    });
  }

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double r : raw)
    if (!std::isnan(r)) {
      lo = std::min(lo, r);
      hi = std::max(hi, r);
      ++out.reachable_nodes;
    }
  if (out.reachable_nodes == 0) { lo = 0.0; hi = 1.0; }
  out.raw_min = lo;
  out.raw_max = hi;
  auto values = out.grid.values();
  for (std::size_t idx = 0; idx < n; ++idx) {
    if (std::isnan(raw[idx])) continue;
    ReachSample s;
    s.reachable = true;
    s.raw_cost = raw[idx];
    values[idx] = static_cast<float>(out.normalise(s));
  }
  return out;
}

}  // namespace heed::perception

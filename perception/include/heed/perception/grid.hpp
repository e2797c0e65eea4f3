// A 3-D grid of costs sampled on a regular lattice, looked up with trilinear
// interpolation: how the costmaps of SPEC §2 are precomputed offline and read at run
// time (the paper's "grids").
//
// Values live at lattice nodes origin + (i, j, k)·resolution, i in [0, size[0]) and so
// on, in the agent's own frame (the caller moves the point into it first). A point
// outside the lattice's box gets the `outside` value given to lookup() (1 for
// reachability: out of the grid is out of reach). lookup() is inline, allocation-free
// and real-time safe. Storage is float: the costs are in [0, 1] and float halves the
// file and the cache footprint.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace heed::perception {

struct GridSpec {
  Eigen::Vector3d origin{0, 0, 0};  // position of node (0, 0, 0)
  double resolution = 0.05;          // m between nodes
  std::array<int, 3> size{1, 1, 1};  // nodes along x, y, z

  // A grid centred on `centre` covering [centre − half_extent, centre + half_extent]
  // on each axis (rounded outwards to whole cells).
  static GridSpec centred(const Eigen::Vector3d& centre, double half_extent, double resolution);
  std::size_t node_count() const {
    return static_cast<std::size_t>(size[0]) * static_cast<std::size_t>(size[1]) *
           static_cast<std::size_t>(size[2]);
  }
  Eigen::Vector3d node(int i, int j, int k) const {
    return origin + resolution * Eigen::Vector3d(i, j, k);
  }
  bool operator==(const GridSpec& o) const {
    return origin == o.origin && resolution == o.resolution && size == o.size;
  }
};

class Grid3 {
 public:
  Grid3() = default;
  explicit Grid3(const GridSpec& spec, float fill = 0.0f);

  const GridSpec& spec() const { return spec_; }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(spec_.size[1]) +
            static_cast<std::size_t>(j)) * static_cast<std::size_t>(spec_.size[0]) +
           static_cast<std::size_t>(i);
  }
  float at(int i, int j, int k) const { return values_[index(i, j, k)]; }
  float& at(int i, int j, int k) { return values_[index(i, j, k)]; }
  std::span<const float> values() const { return values_; }
  std::span<float> values() { return values_; }
  bool empty() const { return values_.empty(); }

  // Trilinear interpolation of the node values at p (grid frame); `outside` when p is
  // not inside the lattice's box.
  double lookup(const Eigen::Vector3d& p, double outside) const {
    const double fx = (p.x() - spec_.origin.x()) * inverse_resolution_;
    const double fy = (p.y() - spec_.origin.y()) * inverse_resolution_;
    const double fz = (p.z() - spec_.origin.z()) * inverse_resolution_;
    // The comparisons are written so that NaN falls outside too.
    if (!(fx >= 0.0 && fy >= 0.0 && fz >= 0.0 && fx <= max_x_ && fy <= max_y_ && fz <= max_z_))
      return outside;
    // The last cell's upper face belongs to it: clamp the cell index to size − 2.
    const int i = std::min(static_cast<int>(fx), spec_.size[0] - 2);
    const int j = std::min(static_cast<int>(fy), spec_.size[1] - 2);
    const int k = std::min(static_cast<int>(fz), spec_.size[2] - 2);
    const double tx = fx - i, ty = fy - j, tz = fz - k;
    const float* c = values_.data() + index(i, j, k);
    const std::size_t dy = static_cast<std::size_t>(spec_.size[0]);
    const std::size_t dz = dy * static_cast<std::size_t>(spec_.size[1]);
    const double c00 = c[0] + tx * (c[1] - c[0]);
    const double c10 = c[dy] + tx * (c[dy + 1] - c[dy]);
    const double c01 = c[dz] + tx * (c[dz + 1] - c[dz]);
    const double c11 = c[dz + dy] + tx * (c[dz + dy + 1] - c[dz + dy]);
    const double c0 = c00 + ty * (c10 - c00);
    const double c1 = c01 + ty * (c11 - c01);
    return c0 + tz * (c1 - c0);
  }

 private:
  GridSpec spec_;
  std::vector<float> values_;
  double inverse_resolution_ = 1.0;
  double max_x_ = -1.0, max_y_ = -1.0, max_z_ = -1.0;  // last node index, as double
};

}  // namespace heed::perception

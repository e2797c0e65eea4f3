#include "heed/perception/grid.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace heed::perception {

GridSpec GridSpec::centred(const Eigen::Vector3d& centre, double half_extent, double resolution) {
  if (!(resolution > 0.0) || !(half_extent > 0.0))
    throw std::invalid_argument("GridSpec::centred: resolution and half_extent must be > 0");
  const int half_cells = static_cast<int>(std::ceil(half_extent / resolution - 1e-9));
  GridSpec spec;
  spec.resolution = resolution;
  spec.size = {2 * half_cells + 1, 2 * half_cells + 1, 2 * half_cells + 1};
  spec.origin = centre - Eigen::Vector3d::Constant(half_cells * resolution);
  return spec;
}

Grid3::Grid3(const GridSpec& spec, float fill) : spec_(spec) {
  if (!(spec.resolution > 0.0))
    throw std::invalid_argument("Grid3: resolution = " + std::to_string(spec.resolution) +
                                ", must be > 0");
  for (int axis = 0; axis < 3; ++axis)
    if (spec.size[static_cast<std::size_t>(axis)] < 2)
      throw std::invalid_argument("Grid3: size[" + std::to_string(axis) + "] = " +
                                  std::to_string(spec.size[static_cast<std::size_t>(axis)]) +
                                  ", must be >= 2 for interpolation");
  values_.assign(spec.node_count(), fill);
  inverse_resolution_ = 1.0 / spec.resolution;
  max_x_ = spec.size[0] - 1;
  max_y_ = spec.size[1] - 1;
  max_z_ = spec.size[2] - 1;
}

}  // namespace heed::perception

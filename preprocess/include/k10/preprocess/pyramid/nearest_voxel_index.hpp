#pragma once
// Exact nearest set voxel of a mask, for single queries: the mask's boundary voxels (set voxels
// with a 6-neighbour in the grid that is not set) bucketed in cubic cells, searched in growing
// rings of cells. The nearest set voxel of an unset voxel is always a boundary voxel: from any
// interior set voxel, a step towards the query stays in the set and gets closer.
#include <array>
#include <cstdint>
#include <vector>

#include "k10/model/grid_geometry.hpp"

namespace k10 {

class NearestVoxelIndex {
  public:
    NearestVoxelIndex(const GridGeometry& grid, const std::vector<uint8_t>& mask);
    bool empty() const { return points_.empty(); }
    // Squared physical distance from voxel (i, j, k) to the nearest set voxel (+inf if none).
    double squaredDistance(int64_t i, int64_t j, int64_t k) const;

  private:
    static constexpr int64_t kCell = 8;
    const GridGeometry& grid_;
    std::array<int64_t, 3> cells_{};
    std::vector<uint32_t> cellStart_; // points of cell c: [cellStart_[c], cellStart_[c + 1])
    std::vector<std::array<int16_t, 3>> points_;
};

} // namespace k10

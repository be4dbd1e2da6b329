#pragma once
// Error figures of one level (paper §4-5, DESIGN.md report): coverage, IoU, the symmetric
// Hausdorff distance between the level's revoxelized surface and the object (exact on the grid:
// nearest-voxel queries, pruned by the distance's Lipschitz bound), and the level's b0, b1.
#include <vector>

#include "k10/model/model.hpp"
#include "k10/preprocess/pyramid/nearest_voxel_index.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

class LevelErrorMeter {
  public:
    // Indexes the object's boundary voxels for distance queries.
    explicit LevelErrorMeter(const BinaryVolume& object);
    // Fills primitives-independent figures of `stats` (coverage, iou, hausdorff*, b0, b1,
    // measured) for the surface `level` on the object's grid.
    LevelStats measure(const std::vector<uint8_t>& level, bool withTopology = true) const;

  private:
    const BinaryVolume& object_;
    NearestVoxelIndex nearestObject_;
    size_t objectVoxels_ = 0;
};

} // namespace k10

#pragma once
// Error figures of one level (paper §4-5, DESIGN.md report): coverage, IoU, the symmetric
// Hausdorff distance between the level's revoxelized surface and the object (exact on the grid,
// from Euclidean distance transforms), and the level's b0, b1.
#include <array>
#include <cstdint>
#include <vector>

#include "k10/binary_volume.hpp"
#include "k10/model.hpp"

namespace k10 {

class LevelErrorMeter {
  public:
    // Precomputes the distance to the object for every background voxel.
    explicit LevelErrorMeter(const BinaryVolume& object);
    // Fills primitives-independent figures of `stats` (coverage, iou, hausdorff*, b0, b1,
    // measured) for the surface `level` on the object's grid.
    LevelStats measure(const std::vector<uint8_t>& level, bool withTopology = true) const;

  private:
    const BinaryVolume& object_;
    std::vector<float> toObject2_; // squared distance to the nearest object voxel (0 inside)
    size_t objectVoxels_ = 0;
    static constexpr int64_t kReachPad = 16;
    double reach2_ = 0; // toObject2_ is exact below this
};

// A box [lo, hi) of grid indices.
struct VoxelBox {
    std::array<int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
    bool empty() const { return hi[0] <= lo[0]; }
};
// Copy of the voxels of `mask` inside `box` (outside the grid reads as 0).
BinaryVolume cropVolume(const GridGeometry& g, const std::vector<uint8_t>& mask,
                        const VoxelBox& box, bool invert = false);

} // namespace k10

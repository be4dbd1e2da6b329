#pragma once
// Centres of maximal balls from the reverse distance transform (paper eq. 2). The reverse EDT is
// computed as a separable power labelling (Coeurjolly & Montanvert 2007): for every voxel q, the
// site p maximising DT(p) - |q - p|^2. The sites that label at least one object voxel form the
// reduced discrete medial axis: their balls {q : |q - p|^2 < DT(p)} cover the object exactly.
#include <cstdint>
#include <vector>

#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

struct MedialBalls {
    std::vector<uint32_t> centre;     // voxel index of each ball centre, increasing
    std::vector<float> squaredRadius; // DT at the centre (physical units squared)
    std::vector<uint32_t> cellVoxels; // object voxels the ball labels (its power cell)
};

// squaredDistance: the output of squaredDistanceTransform for the same grid.
MedialBalls reducedMedialAxis(const GridGeometry& grid, const std::vector<float>& squaredDistance);

} // namespace k10

#pragma once
// The reference the model stores for --colour-by level-error: the input object's signed distance
// field (k10/model/reference_distance.hpp), from two exact EDTs of the voxel object (inside to
// the background, outside to the object), sampled every `stride` voxels so that no side has more
// than maxSide samples, quantised to a quarter of the finest voxel spacing per code.
#include "k10/model/reference_distance.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

ReferenceDistance referenceDistanceOf(const BinaryVolume& object, int maxSide = 128);

} // namespace k10

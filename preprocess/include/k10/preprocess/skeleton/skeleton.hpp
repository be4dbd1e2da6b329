#pragma once
// The exact skeleton stage: EDT -> reduced medial axis (centres of maximal balls) -> minimal set,
// with the reconstruction check of the stored balls against the object.
#include <cstdint>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

struct SkeletonResult {
    BallSet balls;         // the minimal set, physical centres and radii
    uint64_t dtVoxels = 0; // object voxels with a positive distance
    uint64_t cmb = 0;      // centres of maximal balls (reduced discrete medial axis)
    uint64_t minimal = 0;  // after the minimality filter
    uint64_t reconstructionMismatchVoxels = 0; // union of stored balls vs object
    double edtMs = 0, skeletonMs = 0, minimalityMs = 0, checkMs = 0;
};

SkeletonResult computeSkeleton(const BinaryVolume& object, bool showProgress = true);

} // namespace k10

#pragma once
// Voxels covered by balls. A voxel centre q is inside ball (c, r) when |q - c|^2 < r^2 (open
// ball, as in the reverse distance transform). Balls given by float centres and radii (the model)
// use a relative margin of 1e-6 on r^2, so float rounding of the stored radius can neither add a
// background voxel lying exactly on the sphere nor drop one just inside it.
#include <cstdint>
#include <functional>
#include <vector>

#include "k10/ball_set.hpp"
#include "k10/binary_volume.hpp"

namespace k10 {

using SpanFunction = std::function<void(int64_t k, int64_t j, int64_t i0, int64_t i1)>;

// Calls span(k, j, iBegin, iEnd) for each row segment of voxels inside the ball centred at
// (gx, gy, gz) in continuous grid coordinates (voxel units) with physical squared radius r2,
// clipped to the grid and to slices [kLo, kHi). Integer centres give exactly the arithmetic of the
// distance transform, so discrete balls from it are reproduced bit for bit.
void forEachBallSpan(const GridGeometry& grid, double gx, double gy, double gz, double r2,
                     int64_t kLo, int64_t kHi, const SpanFunction& span);

// The union of the balls, revoxelized on `grid`.
BinaryVolume rasterizeBallUnion(const GridGeometry& grid, const BallSet& balls);

// Number of voxels where a and b differ (same grid).
size_t countMismatches(const BinaryVolume& a, const BinaryVolume& b);

// Largest float radius r with r^2 <= squaredRadius (as the skeleton stores it).
float storedRadius(double squaredRadius);
// A grid coordinate, snapped to the integer it lies on within 1e-3 voxel.
double snapToVoxel(double gridCoordinate);

} // namespace k10

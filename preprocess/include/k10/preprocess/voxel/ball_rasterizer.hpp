#pragma once
// Voxels covered by balls. A voxel centre q is inside ball (c, r) when |q - c|^2 < r^2 (open
// ball, as in the reverse distance transform). Balls given by float centres and radii (the model)
// use a relative margin of 1e-6 on r^2, so float rounding of the stored radius can neither add a
// background voxel lying exactly on the sphere nor drop one just inside it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

// Calls span(k, j, iBegin, iEnd) for each row segment of voxels inside the ball centred at
// (gx, gy, gz) in continuous grid coordinates (voxel units) with physical squared radius r2,
// clipped to the grid and to slices [kLo, kHi). Integer centres give exactly the arithmetic of the
// distance transform, so discrete balls from it are reproduced bit for bit. span may return false
// to stop early; forEachBallSpan then returns false.
template <class Span>
bool forEachBallSpan(const GridGeometry& g, double gx, double gy, double gz, double r2, int64_t kLo,
                     int64_t kHi, Span&& span) {
    if (!(r2 > 0))
        return true;
    const double r = std::sqrt(r2);
    const double sx = g.spacing[0], sy = g.spacing[1], sz = g.spacing[2];
    const int64_t k0 = std::max<int64_t>(kLo, int64_t(std::ceil(gz - r / sz)) - 1);
    const int64_t k1 = std::min<int64_t>(kHi - 1, int64_t(std::floor(gz + r / sz)) + 1);
    for (int64_t k = k0; k <= k1; ++k) {
        const double dz = (double(k) - gz) * sz;
        const double remZ = r2 - dz * dz;
        if (remZ <= 0)
            continue;
        const double ry = std::sqrt(remZ) / sy;
        const int64_t j0 = std::max<int64_t>(0, int64_t(std::ceil(gy - ry)) - 1);
        const int64_t j1 = std::min<int64_t>(g.dims[1] - 1, int64_t(std::floor(gy + ry)) + 1);
        for (int64_t j = j0; j <= j1; ++j) {
            const double dy = (double(j) - gy) * sy;
            const double remY = remZ - dy * dy;
            if (remY <= 0)
                continue;
            const double rx = std::sqrt(remY) / sx;
            int64_t i0 = int64_t(std::ceil(gx - rx)) - 1, i1 = int64_t(std::floor(gx + rx)) + 1;
            // Settle the ends with the exact membership test, same expression order as the EDT.
            auto inside = [&](int64_t i) {
                const double dx = (double(i) - gx) * sx;
                return (dx * dx + dy * dy) + dz * dz < r2;
            };
            while (i0 <= i1 && !inside(i0))
                ++i0;
            while (i1 >= i0 && !inside(i1))
                --i1;
            i0 = std::max<int64_t>(i0, 0);
            i1 = std::min<int64_t>(i1, g.dims[0] - 1);
            if (i0 <= i1 && !span(k, j, i0, i1 + 1))
                return false;
        }
    }
    return true;
}

// The union of the balls, revoxelized on `grid`.
BinaryVolume rasterizeBallUnion(const GridGeometry& grid, const BallSet& balls);

// Number of voxels where a and b differ (same grid).
size_t countMismatches(const BinaryVolume& a, const BinaryVolume& b);

// Largest float radius r with r^2 <= squaredRadius (as the skeleton stores it).
float storedRadius(double squaredRadius);
// A grid coordinate, snapped to the integer it lies on within 1e-3 voxel.
double snapToVoxel(double gridCoordinate);

} // namespace k10

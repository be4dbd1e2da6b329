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
// A bound in voxel units, clamped in double before the integer conversion (a radius over a
// spacing of 1e308 is infinite, and converting that to int64 is undefined).
inline int64_t clampedIndex(double v, int64_t lo, int64_t hi) {
    return v <= double(lo) ? lo : v >= double(hi) ? hi : int64_t(v);
}

template <class Span>
bool forEachBallSpan(const GridGeometry& g, double gx, double gy, double gz, double r2, int64_t kLo,
                     int64_t kHi, Span&& span) {
    if (!(r2 > 0))
        return true;
    const double r = std::sqrt(r2);
    const double sx = g.spacing[0], sy = g.spacing[1], sz = g.spacing[2];
    if (!std::isfinite(gx) || !std::isfinite(gy) || !std::isfinite(gz) || !std::isfinite(r2))
        return true;
    const int64_t k0 = clampedIndex(std::ceil(gz - r / sz) - 1, kLo, kHi);
    const int64_t k1 = clampedIndex(std::floor(gz + r / sz) + 1, kLo - 1, kHi - 1);
    for (int64_t k = k0; k <= k1; ++k) {
        const double dz = (double(k) - gz) * sz;
        const double remZ = r2 - dz * dz;
        if (remZ <= 0)
            continue;
        const double ry = std::sqrt(remZ) / sy;
        const int64_t j0 = clampedIndex(std::ceil(gy - ry) - 1, 0, g.dims[1]);
        const int64_t j1 = clampedIndex(std::floor(gy + ry) + 1, -1, g.dims[1] - 1);
        for (int64_t j = j0; j <= j1; ++j) {
            const double dy = (double(j) - gy) * sy;
            const double remY = remZ - dy * dy;
            if (remY <= 0)
                continue;
            const double rx = std::sqrt(remY) / sx;
            // Started at most one voxel outside the row: the ball meets a row in one interval,
            // so the ends settled from there are the same, and a huge ball costs no long walk.
            int64_t i0 = clampedIndex(std::ceil(gx - rx) - 1, -1, g.dims[0]),
                    i1 = clampedIndex(std::floor(gx + rx) + 1, -1, g.dims[0]);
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

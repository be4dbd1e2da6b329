#include "k10/preprocess/pyramid/nearest_voxel_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "k10/util/parallel_for.hpp"

namespace k10 {

NearestVoxelIndex::NearestVoxelIndex(const GridGeometry& grid, const std::vector<uint8_t>& mask)
    : grid_(grid) {
    const auto& d = grid.dims;
    for (int a = 0; a < 3; ++a)
        cells_[a] = (d[a] + kCell - 1) / kCell;
    auto cellOf = [&](int64_t i, int64_t j, int64_t k) {
        return size_t(i / kCell + cells_[0] * (j / kCell + cells_[1] * (k / kCell)));
    };
    auto boundary = [&](int64_t i, int64_t j, int64_t k) {
        const size_t v = grid.index(i, j, k);
        if (!mask[v])
            return false;
        return (i > 0 && !mask[v - 1]) || (i + 1 < d[0] && !mask[v + 1]) ||
               (j > 0 && !mask[v - size_t(d[0])]) || (j + 1 < d[1] && !mask[v + size_t(d[0])]) ||
               (k > 0 && !mask[v - size_t(d[0] * d[1])]) ||
               (k + 1 < d[2] && !mask[v + size_t(d[0] * d[1])]);
    };
    // The boundary voxels are found per z-slice over the worker threads and kept in scan order
    // (slices in turn), then bucketed in two passes (count, then fill) so the points of a cell
    // are contiguous: the same index as a serial scan.
    std::vector<std::vector<std::array<int16_t, 3>>> foundBySlice(static_cast<size_t>(d[2]));
    parallelFor(size_t(d[2]), [&](size_t k0, size_t k1) {
        for (int64_t k = int64_t(k0); k < int64_t(k1); ++k) {
            auto& found = foundBySlice[size_t(k)];
            for (int64_t j = 0; j < d[1]; ++j)
                for (int64_t i = 0; i < d[0]; ++i)
                    if (boundary(i, j, k))
                        found.push_back({int16_t(i), int16_t(j), int16_t(k)});
        }
    });
    cellStart_.assign(size_t(cells_[0] * cells_[1] * cells_[2]) + 1, 0);
    size_t total = 0;
    for (const auto& found : foundBySlice) {
        total += found.size();
        for (const auto& p : found)
            ++cellStart_[cellOf(p[0], p[1], p[2]) + 1];
    }
    for (size_t c = 1; c < cellStart_.size(); ++c)
        cellStart_[c] += cellStart_[c - 1];
    points_.resize(total);
    std::vector<uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (const auto& found : foundBySlice)
        for (const auto& p : found)
            points_[fill[cellOf(p[0], p[1], p[2])]++] = p;
}

double NearestVoxelIndex::squaredDistance(int64_t i, int64_t j, int64_t k) const {
    if (points_.empty())
        return std::numeric_limits<double>::infinity();
    const auto& s = grid_.spacing;
    const int64_t q[3] = {i, j, k};
    const int64_t c[3] = {i / kCell, j / kCell, k / kCell};
    double best = std::numeric_limits<double>::infinity();
    for (int64_t r = 0;; ++r) {
        bool inside = false; // does ring r still meet the grid of cells?
        for (int64_t cz = c[2] - r; cz <= c[2] + r; ++cz) {
            if (cz < 0 || cz >= cells_[2])
                continue;
            for (int64_t cy = c[1] - r; cy <= c[1] + r; ++cy) {
                if (cy < 0 || cy >= cells_[1])
                    continue;
                const bool faceYZ = std::abs(cz - c[2]) == r || std::abs(cy - c[1]) == r;
                for (int64_t cx = c[0] - r; cx <= c[0] + r; cx += (faceYZ || r == 0) ? 1 : 2 * r) {
                    if (cx < 0 || cx >= cells_[0])
                        continue;
                    inside = true;
                    const size_t cell = size_t(cx + cells_[0] * (cy + cells_[1] * cz));
                    for (uint32_t p = cellStart_[cell]; p < cellStart_[cell + 1]; ++p) {
                        const double dx = double(points_[p][0] - i) * s[0],
                                     dy = double(points_[p][1] - j) * s[1],
                                     dz = double(points_[p][2] - k) * s[2];
                        best = std::min(best, dx * dx + dy * dy + dz * dz);
                    }
                }
            }
        }
        if (!inside)
            return best;
        // Any point beyond ring r lies outside the block of cells [c - r, c + r], at least as far
        // as the nearest face of that block.
        double reach = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
            const int64_t below = q[a] - ((c[a] - r) * kCell - 1);
            const int64_t above = (c[a] + r + 1) * kCell - q[a];
            reach = std::min(reach, double(std::min(below, above)) * s[a]);
        }
        if (best <= reach * reach)
            return best;
    }
}

} // namespace k10

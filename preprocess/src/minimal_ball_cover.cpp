#include "k10/preprocess/minimal_ball_cover.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "k10/parallel_for.hpp"
#include "k10/preprocess/ball_rasterizer.hpp"

namespace k10 {

std::vector<uint32_t> minimalBallCover(const GridGeometry& g, const MedialBalls& balls) {
    const size_t n = balls.centre.size();
    const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    auto centreOf = [&](size_t b, double& gx, double& gy, double& gz) {
        const uint32_t c = balls.centre[b];
        gx = double(c % uint32_t(nx));
        gy = double((c / uint32_t(nx)) % uint32_t(ny));
        gz = double(c / uint32_t(nx * ny));
    };

    // Coverage counts, accumulated by z-slab so that threads never share a voxel.
    std::vector<uint32_t> cover(g.voxelCount(), 0);
    const int64_t slab = 8, slabs = (nz + slab - 1) / slab;
    std::vector<std::vector<uint32_t>> bySlab(static_cast<size_t>(slabs));
    for (size_t b = 0; b < n; ++b) {
        double gx, gy, gz;
        centreOf(b, gx, gy, gz);
        const double rz = std::sqrt(double(balls.squaredRadius[b])) / g.spacing[2];
        const int64_t s0 = std::clamp<int64_t>(int64_t(gz - rz) - 1, 0, nz - 1) / slab;
        const int64_t s1 = std::clamp<int64_t>(int64_t(gz + rz) + 1, 0, nz - 1) / slab;
        for (int64_t s = s0; s <= s1; ++s)
            bySlab[size_t(s)].push_back(uint32_t(b));
    }
    parallelFor(size_t(slabs), [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
            const int64_t kLo = int64_t(s) * slab, kHi = std::min(nz, kLo + slab);
            for (uint32_t b : bySlab[s]) {
                double gx, gy, gz;
                centreOf(b, gx, gy, gz);
                forEachBallSpan(g, gx, gy, gz, balls.squaredRadius[b], kLo, kHi,
                                [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                                    uint32_t* row = cover.data() + g.index(0, j, k);
                                    for (int64_t i = i0; i < i1; ++i)
                                        ++row[i];
                                });
            }
        }
    });

    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return balls.squaredRadius[a] < balls.squaredRadius[b];
    });
    std::vector<uint8_t> kept(n, 1);
    struct Abort {};
    for (uint32_t b : order) {
        double gx, gy, gz;
        centreOf(b, gx, gy, gz);
        bool redundant = true;
        try {
            forEachBallSpan(g, gx, gy, gz, balls.squaredRadius[b], 0, nz,
                            [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                                const uint32_t* row = cover.data() + g.index(0, j, k);
                                for (int64_t i = i0; i < i1; ++i)
                                    if (row[i] < 2)
                                        throw Abort{};
                            });
        } catch (const Abort&) {
            redundant = false;
        }
        if (!redundant)
            continue;
        kept[b] = 0;
        forEachBallSpan(g, gx, gy, gz, balls.squaredRadius[b], 0, nz,
                        [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                            uint32_t* row = cover.data() + g.index(0, j, k);
                            for (int64_t i = i0; i < i1; ++i)
                                --row[i];
                        });
    }
    std::vector<uint32_t> result;
    for (size_t b = 0; b < n; ++b)
        if (kept[b])
            result.push_back(uint32_t(b));
    return result;
}

} // namespace k10

#include "k10/preprocess/voxel/ball_rasterizer.hpp"

#include <algorithm>
#include <cmath>

#include "k10/util/parallel_for.hpp"

namespace k10 {

BinaryVolume rasterizeBallUnion(const GridGeometry& g, const BallSet& balls) {
    BinaryVolume out(g);
    const int64_t nz = g.dims[2];
    if (nz == 0)
        return out;
    // Bucket balls by the z-slab they start in, so threads own disjoint slabs of the output.
    const int64_t slab = 8;
    const int64_t slabs = (nz + slab - 1) / slab;
    std::vector<std::vector<uint32_t>> bySlab(static_cast<size_t>(slabs));
    for (size_t b = 0; b < balls.size(); ++b) {
        const double gz = (balls.z[b] - g.origin[2]) / g.spacing[2];
        const double rz = balls.radius[b] / g.spacing[2];
        const int64_t s0 = std::clamp<int64_t>(int64_t(std::floor(gz - rz)) - 1, 0, nz - 1) / slab;
        const int64_t s1 = std::clamp<int64_t>(int64_t(std::ceil(gz + rz)) + 1, 0, nz - 1) / slab;
        for (int64_t s = s0; s <= s1; ++s)
            bySlab[size_t(s)].push_back(uint32_t(b));
    }
    parallelFor(size_t(slabs), [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
            const int64_t kLo = int64_t(s) * slab, kHi = std::min(nz, kLo + slab);
            for (uint32_t b : bySlab[s]) {
                const double r = balls.radius[b];
                forEachBallSpan(g, snapToVoxel((balls.x[b] - g.origin[0]) / g.spacing[0]),
                                snapToVoxel((balls.y[b] - g.origin[1]) / g.spacing[1]),
                                snapToVoxel((balls.z[b] - g.origin[2]) / g.spacing[2]), r * r, kLo,
                                kHi, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                                    uint8_t* row = out.inside.data() + g.index(0, j, k);
                                    std::fill(row + i0, row + i1, uint8_t(1));
                                    return true;
                                });
            }
        }
    });
    return out;
}

float storedRadius(double squaredRadius) {
    float r = float(std::sqrt(squaredRadius));
    while (r > 0 && double(r) * double(r) > squaredRadius)
        r = std::nextafter(r, 0.0f);
    return r;
}

double snapToVoxel(double c) {
    const double n = std::nearbyint(c);
    return std::fabs(c - n) < 1e-3 ? n : c;
}

size_t countMismatches(const BinaryVolume& a, const BinaryVolume& b) {
    size_t n = 0;
    const size_t count = std::min(a.inside.size(), b.inside.size());
    for (size_t i = 0; i < count; ++i)
        n += (a.inside[i] != 0) != (b.inside[i] != 0);
    return n + (std::max(a.inside.size(), b.inside.size()) - count);
}

} // namespace k10

#include "k10/preprocess/voxel/ball_slabs.hpp"

#include <algorithm>
#include <cmath>

namespace k10 {

std::vector<std::vector<uint32_t>> ballsBySlab(const GridGeometry& g, const BallSet& balls,
                                               double radiusFactor, int64_t slab) {
    const int64_t nz = g.dims[2];
    const int64_t slabs = (nz + slab - 1) / slab;
    std::vector<std::vector<uint32_t>> bySlab(size_t(std::max<int64_t>(slabs, 0)));
    for (size_t b = 0; b < balls.size(); ++b) {
        const double gz = (balls.z[b] - g.origin[2]) / g.spacing[2];
        const double rz = radiusFactor * balls.radius[b] / g.spacing[2];
        const int64_t s0 = std::clamp<int64_t>(int64_t(std::floor(gz - rz)), 0, nz - 1) / slab;
        const int64_t s1 = std::clamp<int64_t>(int64_t(std::ceil(gz + rz)), 0, nz - 1) / slab;
        for (int64_t s = s0; s <= s1; ++s)
            bySlab[size_t(s)].push_back(uint32_t(b));
    }
    return bySlab;
}

} // namespace k10

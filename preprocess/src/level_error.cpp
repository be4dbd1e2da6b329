#include "k10/preprocess/level_error.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "k10/parallel_for.hpp"
#include "k10/preprocess/distance_transform.hpp"
#include "k10/preprocess/topology.hpp"

namespace k10 {

VoxelBox boundingBox(const GridGeometry& g, const std::vector<uint8_t>& a,
                     const std::vector<uint8_t>* b, int64_t pad) {
    VoxelBox box;
    box.lo = {g.dims[0], g.dims[1], g.dims[2]};
    box.hi = {0, 0, 0};
    std::mutex m;
    parallelFor(size_t(g.dims[2]), [&](size_t k0, size_t k1) {
        VoxelBox local;
        local.lo = {g.dims[0], g.dims[1], g.dims[2]};
        local.hi = {0, 0, 0};
        for (size_t k = k0; k < k1; ++k)
            for (int64_t j = 0; j < g.dims[1]; ++j) {
                const size_t row = g.index(0, j, int64_t(k));
                for (int64_t i = 0; i < g.dims[0]; ++i) {
                    if (!a[row + size_t(i)] && !(b && (*b)[row + size_t(i)]))
                        continue;
                    const int64_t c[3] = {i, j, int64_t(k)};
                    for (int t = 0; t < 3; ++t) {
                        local.lo[t] = std::min(local.lo[t], c[t]);
                        local.hi[t] = std::max(local.hi[t], c[t] + 1);
                    }
                }
            }
        std::lock_guard lock(m);
        for (int t = 0; t < 3; ++t) {
            box.lo[t] = std::min(box.lo[t], local.lo[t]);
            box.hi[t] = std::max(box.hi[t], local.hi[t]);
        }
    });
    if (box.hi[0] <= box.lo[0])
        return VoxelBox{};
    for (int t = 0; t < 3; ++t) {
        box.lo[t] -= pad;
        box.hi[t] += pad;
    }
    return box;
}

BinaryVolume cropVolume(const GridGeometry& g, const std::vector<uint8_t>& mask,
                        const VoxelBox& box, bool invert) {
    GridGeometry cg = g;
    for (int t = 0; t < 3; ++t) {
        cg.dims[t] = box.hi[t] - box.lo[t];
        cg.origin[t] = g.origin[t] + double(box.lo[t]) * g.spacing[t];
    }
    BinaryVolume out(cg);
    parallelFor(size_t(cg.dims[2]), [&](size_t k0, size_t k1) {
        for (size_t kk = k0; kk < k1; ++kk)
            for (int64_t jj = 0; jj < cg.dims[1]; ++jj)
                for (int64_t ii = 0; ii < cg.dims[0]; ++ii) {
                    const int64_t i = ii + box.lo[0], j = jj + box.lo[1],
                                  k = int64_t(kk) + box.lo[2];
                    const bool in = g.contains(i, j, k) && mask[g.index(i, j, k)];
                    out.inside[cg.index(ii, jj, int64_t(kk))] = uint8_t(in != invert);
                }
    });
    return out;
}

LevelErrorMeter::LevelErrorMeter(const BinaryVolume& object) : object_(object) {
    objectVoxels_ = object.countInside();
    // Distance to the object = EDT of the complement (the object is its "background").
    BinaryVolume complement(object.grid);
    for (size_t v = 0; v < complement.inside.size(); ++v)
        complement.inside[v] = !object.inside[v];
    if (objectVoxels_ > 0)
        toObject2_ = squaredDistanceTransform(complement);
    else
        toObject2_.assign(object.inside.size(), 0.0f);
}

LevelStats LevelErrorMeter::measure(const std::vector<uint8_t>& level, bool withTopology) const {
    LevelStats st;
    const GridGeometry& g = object_.grid;
    std::atomic<int64_t> tpA{0}, fpA{0}, fnA{0};
    std::mutex m;
    double levelToObject2 = 0;
    parallelFor(
        level.size(),
        [&](size_t b, size_t e) {
            int64_t tp = 0, fp = 0, fn = 0;
            double h = 0;
            for (size_t v = b; v < e; ++v) {
                const bool in = level[v], obj = object_.inside[v];
                tp += in && obj;
                fn += !in && obj;
                if (in && !obj) {
                    ++fp;
                    h = std::max(h, double(toObject2_[v]));
                }
            }
            tpA += tp;
            fpA += fp;
            fnA += fn;
            std::lock_guard lock(m);
            levelToObject2 = std::max(levelToObject2, h);
        },
        1 << 20);
    const int64_t tp = tpA, fp = fpA, fn = fnA;
    st.coverage = objectVoxels_ ? double(tp) / double(objectVoxels_) : 1.0;
    st.iou = (tp + fp + fn) ? double(tp) / double(tp + fp + fn) : 1.0;
    // Object to level: for the missed object voxels, the distance to the nearest level voxel,
    // from an EDT of the level's complement on a crop. Outside the crop the EDT sees "level"
    // (its background), so the crop is grown by a margin larger than the answer; retried wider
    // when the answer reaches the margin.
    double objectToLevel2 = 0;
    // Few missed voxels (the usual case for a good level): exact nearest level voxel by a local
    // search in growing cubic shells, cheaper than a distance transform of the whole grid. A
    // voxel outside the cube of Chebyshev radius r lies at least (r + 1) * minSpacing away, so the
    // search stops once its best distance is below that. Far misses fall back to the EDT below.
    constexpr int64_t kLocalRadius = 12;
    bool settled = false;
    if (fn > 0 && fn <= int64_t(level.size() / 64) && tp + fp > 0) {
        const double minSpacing = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
        std::atomic<bool> tooFar{false};
        double worstAll = 0;
        parallelFor(size_t(g.dims[2]), [&](size_t k0, size_t k1) {
            double worst = 0;
            for (int64_t k = int64_t(k0); k < int64_t(k1) && !tooFar; ++k)
                for (int64_t j = 0; j < g.dims[1]; ++j)
                    for (int64_t i = 0; i < g.dims[0]; ++i) {
                        const size_t v = g.index(i, j, k);
                        if (!object_.inside[v] || level[v])
                            continue;
                        double best = 1e300;
                        int64_t r = 1;
                        for (; r <= kLocalRadius; ++r) {
                            for (int64_t dz = -r; dz <= r; ++dz)
                                for (int64_t dy = -r; dy <= r; ++dy) {
                                    const bool faceYZ = std::abs(dz) == r || std::abs(dy) == r;
                                    for (int64_t dx = -r; dx <= r; dx += faceYZ ? 1 : 2 * r) {
                                        const int64_t x = i + dx, y = j + dy, z = k + dz;
                                        if (!g.contains(x, y, z) || !level[g.index(x, y, z)])
                                            continue;
                                        const double ex = double(dx) * g.spacing[0],
                                                     ey = double(dy) * g.spacing[1],
                                                     ez = double(dz) * g.spacing[2];
                                        best = std::min(best, ex * ex + ey * ey + ez * ez);
                                    }
                                }
                            const double reach = double(r + 1) * minSpacing;
                            if (best <= reach * reach)
                                break;
                        }
                        if (r > kLocalRadius) {
                            tooFar = true;
                            break;
                        }
                        worst = std::max(worst, best);
                    }
            std::lock_guard lock(m);
            worstAll = std::max(worstAll, worst);
        });
        if (!tooFar) {
            objectToLevel2 = worstAll;
            settled = true;
        }
    }
    if (fn > 0 && !settled) {
        bool anyLevel = tp + fp > 0;
        if (!anyLevel)
            objectToLevel2 = std::pow(g.diagonal(), 2);
        int64_t pad = 8;
        while (anyLevel) {
            const VoxelBox box = boundingBox(g, level, &object_.inside, pad);
            const BinaryVolume notLevel = cropVolume(g, level, box, true);
            const std::vector<float> d2 = squaredDistanceTransform(notLevel);
            double worst = 0;
            const GridGeometry& cg = notLevel.grid;
            for (int64_t k = 0; k < cg.dims[2]; ++k)
                for (int64_t j = 0; j < cg.dims[1]; ++j)
                    for (int64_t i = 0; i < cg.dims[0]; ++i) {
                        const int64_t I = i + box.lo[0], J = j + box.lo[1], K = k + box.lo[2];
                        if (!g.contains(I, J, K))
                            continue;
                        const size_t v = g.index(I, J, K);
                        if (object_.inside[v] && !level[v])
                            worst = std::max(worst, double(d2[cg.index(i, j, k)]));
                    }
            const double minSpacing = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
            if (std::sqrt(worst) < double(pad) * minSpacing) {
                objectToLevel2 = worst;
                break;
            }
            pad = pad * 2 + int64_t(std::sqrt(worst) / minSpacing);
        }
    }
    const double h = std::sqrt(std::max(levelToObject2, objectToLevel2));
    const double voxel = std::cbrt(g.spacing[0] * g.spacing[1] * g.spacing[2]);
    st.hausdorffVox = h / voxel;
    st.hausdorffRel = h / g.diagonal();
    if (withTopology) {
        const VoxelBox box = boundingBox(g, level, nullptr, 1);
        if (box.empty()) {
            st.b0 = 0;
            st.b1 = 0;
        } else {
            const Topology t = bettiNumbers(cropVolume(g, level, box));
            st.b0 = t.b0;
            st.b1 = t.b1;
        }
    }
    st.measured = true;
    return st;
}

} // namespace k10

#include "k10/preprocess/level_error.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include "k10/logging.hpp"
#include "k10/parallel_for.hpp"
#include "k10/preprocess/distance_transform.hpp"
#include "k10/preprocess/nearest_voxel_index.hpp"
#include "k10/preprocess/topology.hpp"
#include "k10/timer.hpp"

namespace k10 {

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

namespace {

std::array<int64_t, 3> voxelCoords(const GridGeometry& g, uint32_t v) {
    return {int64_t(v % size_t(g.dims[0])), int64_t((v / size_t(g.dims[0])) % size_t(g.dims[1])),
            int64_t(v / size_t(g.dims[0] * g.dims[1]))};
}

// Max over `voxels` of the squared distance to the nearest set voxel of `mask` (which has one),
// exact: an EDT of the mask's complement on a crop around the voxels. The EDT counts everything
// beyond its crop as background (= mask), so the crop reaches `pad` voxels past the voxels' box,
// also past the grid's border (cropVolume reads "not mask" there), and grows until the answer is
// closer than that margin.
double farthestFromMask(const GridGeometry& g, const std::vector<uint8_t>& mask,
                        const std::vector<uint32_t>& voxels, int64_t pad) {
    if (voxels.empty())
        return 0;
    VoxelBox around;
    around.lo = {g.dims[0], g.dims[1], g.dims[2]};
    for (uint32_t v : voxels) {
        const auto c = voxelCoords(g, v);
        for (int t = 0; t < 3; ++t) {
            around.lo[t] = std::min(around.lo[t], c[t]);
            around.hi[t] = std::max(around.hi[t], c[t] + 1);
        }
    }
    const double minSpacing = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
    // Start from a margin that is already large enough: an upper bound of the answer from the
    // nearest mask voxel along the six axis directions of each voxel (one EDT, no retries).
    const int64_t step[3] = {1, g.dims[0], g.dims[0] * g.dims[1]};
    double bound2 = 0;
    for (uint32_t v : voxels) {
        const auto c = voxelCoords(g, v);
        double best = 1e300;
        for (int t = 0; t < 3; ++t)
            for (int sign = -1; sign <= 1; sign += 2)
                for (int64_t q = c[t] + sign, n = 1; q >= 0 && q < g.dims[t]; q += sign, ++n) {
                    if (double(n) * g.spacing[t] >= best)
                        break;
                    if (mask[size_t(int64_t(v) + (q - c[t]) * step[t])]) {
                        best = double(n) * g.spacing[t];
                        break;
                    }
                }
        bound2 = std::max(bound2, best * best);
    }
    if (bound2 < 1e299)
        pad = std::max(pad, int64_t(std::sqrt(bound2) / minSpacing) + 2);
    for (;;) {
        VoxelBox box = around;
        for (int t = 0; t < 3; ++t) {
            box.lo[t] -= pad;
            box.hi[t] += pad;
        }
        const BinaryVolume notMask = cropVolume(g, mask, box, true);
        const std::vector<float> d2 = squaredDistanceTransform(notMask);
        const GridGeometry& cg = notMask.grid;
        double worst = 0;
        for (uint32_t v : voxels) {
            const auto c = voxelCoords(g, v);
            worst = std::max(
                worst, double(d2[cg.index(c[0] - box.lo[0], c[1] - box.lo[1], c[2] - box.lo[2])]));
        }
        if (std::sqrt(worst) < double(pad) * minSpacing)
            return worst;
        pad = pad * 2 + int64_t(std::sqrt(worst) / minSpacing);
    }
}

} // namespace

LevelErrorMeter::LevelErrorMeter(const BinaryVolume& object) : object_(object) {
    objectVoxels_ = object.countInside();
    // Distance to the object for every voxel, from an EDT of the object's complement on the grid
    // grown by kReachPad voxels (the EDT counts everything beyond its grid as background, i.e.
    // object here): exact for distances below the pad, larger ones are recomputed per level.
    toObject2_.assign(object.inside.size(), 0.0f);
    if (objectVoxels_ == 0)
        return;
    const GridGeometry& g = object.grid;
    VoxelBox box;
    for (int t = 0; t < 3; ++t) {
        box.lo[t] = -kReachPad;
        box.hi[t] = g.dims[t] + kReachPad;
    }
    const BinaryVolume notObject = cropVolume(g, object.inside, box, true);
    const std::vector<float> d2 = squaredDistanceTransform(notObject);
    const GridGeometry& cg = notObject.grid;
    parallelFor(size_t(g.dims[2]), [&](size_t k0, size_t k1) {
        for (int64_t k = int64_t(k0); k < int64_t(k1); ++k)
            for (int64_t j = 0; j < g.dims[1]; ++j)
                std::copy_n(d2.data() + cg.index(kReachPad, j + kReachPad, k + kReachPad),
                            g.dims[0], toObject2_.data() + g.index(0, j, k));
    });
    const double minSpacing = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
    reach2_ = std::pow(double(kReachPad) * minSpacing, 2);
}

LevelStats LevelErrorMeter::measure(const std::vector<uint8_t>& level, bool withTopology) const {
    LevelStats st;
    const GridGeometry& g = object_.grid;
    std::atomic<int64_t> tpA{0}, fpA{0}, fnA{0};
    std::mutex m;
    double levelToObject2 = 0;
    std::vector<uint32_t> beyondReach; // extra voxels whose distance to the object is >= the pad
    parallelFor(
        level.size(),
        [&](size_t b, size_t e) {
            int64_t tp = 0, fp = 0, fn = 0;
            double h = 0;
            std::vector<uint32_t> beyond;
            for (size_t v = b; v < e; ++v) {
                const bool in = level[v], obj = object_.inside[v];
                tp += in && obj;
                fn += !in && obj;
                if (in && !obj) {
                    ++fp;
                    if (double(toObject2_[v]) < reach2_)
                        h = std::max(h, double(toObject2_[v]));
                    else
                        beyond.push_back(uint32_t(v));
                }
            }
            tpA += tp;
            fpA += fp;
            fnA += fn;
            std::lock_guard lock(m);
            levelToObject2 = std::max(levelToObject2, h);
            beyondReach.insert(beyondReach.end(), beyond.begin(), beyond.end());
        },
        1 << 20);
    if (!beyondReach.empty() && objectVoxels_ > 0)
        levelToObject2 = std::max(levelToObject2,
                                  farthestFromMask(g, object_.inside, beyondReach, 2 * kReachPad));
    const int64_t tp = tpA, fp = fpA, fn = fnA;
    st.coverage = objectVoxels_ ? double(tp) / double(objectVoxels_) : 1.0;
    st.iou = (tp + fp + fn) ? double(tp) / double(tp + fp + fn) : 1.0;
    // Object to level: the largest distance from a missed object voxel to the level. Exact, with
    // pruning: the distance is 1-Lipschitz, so along a row a voxel is at most one step farther
    // than its predecessor's bound; voxels whose bound cannot beat the largest distance found so
    // far are skipped, the others get the exact distance from a small cubic-shell search, else
    // from the bucketed boundary voxels of the level.
    double objectToLevel2 = 0;
    if (fn > 0 && tp + fp == 0)
        objectToLevel2 = std::pow(g.diagonal(), 2);
    else if (fn > 0) {
        const NearestVoxelIndex nearest(g, level);
        constexpr int64_t kShell = 2;
        const double minSpacing = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
        std::vector<double> worstBySlab(size_t(g.dims[2]), 0.0);
        parallelFor(size_t(g.dims[2]), [&](size_t k0, size_t k1) {
            double worst = 0; // of this thread's chunk: pruning only needs a lower bound
            for (int64_t k = int64_t(k0); k < int64_t(k1); ++k) {
                for (int64_t j = 0; j < g.dims[1]; ++j) {
                    const size_t row = g.index(0, j, k);
                    double bound = std::numeric_limits<double>::infinity(); // of the previous voxel
                    for (int64_t i = 0; i < g.dims[0]; ++i) {
                        const size_t v = row + size_t(i);
                        if (!object_.inside[v] || level[v]) {
                            bound = level[v] ? 0.0 : std::numeric_limits<double>::infinity();
                            continue;
                        }
                        bound += g.spacing[0];
                        if (bound * bound <= worst)
                            continue;
                        double best = std::numeric_limits<double>::infinity();
                        int64_t r = 1;
                        for (; r <= kShell; ++r) {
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
                        if (r > kShell)
                            best = nearest.squaredDistance(i, j, k);
                        bound = std::sqrt(best);
                        worst = std::max(worst, best);
                    }
                }
                worstBySlab[size_t(k)] = worst;
            }
        });
        for (double w : worstBySlab)
            objectToLevel2 = std::max(objectToLevel2, w);
    }
    const double h = std::sqrt(std::max(levelToObject2, objectToLevel2));
    const double voxel = std::cbrt(g.spacing[0] * g.spacing[1] * g.spacing[2]);
    st.hausdorffVox = h / voxel;
    st.hausdorffRel = h / g.diagonal();
    if (withTopology) {
        const Topology t = bettiNumbers(g, level);
        st.b0 = t.b0;
        st.b1 = t.b1;
    }
    st.measured = true;
    return st;
}

} // namespace k10

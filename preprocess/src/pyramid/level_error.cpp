#include "k10/preprocess/pyramid/level_error.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "k10/preprocess/skeleton/topology.hpp"
#include "k10/util/parallel_for.hpp"

namespace k10 {
namespace {

// Largest squared distance from a voxel of `a` outside `b` to the nearest voxel of `b` (which is
// not empty). Exact, with pruning: the distance is 1-Lipschitz, so along a row a voxel is at
// most one step farther than its predecessor's bound; voxels whose bound cannot beat the largest
// distance found so far are skipped. The others get the exact distance from a small cubic-shell
// search (a voxel outside the cube of Chebyshev radius r is at least (r + 1) * minSpacing away,
// so the search stops once its best distance is below that), else from the bucketed boundary
// voxels of `b`.
double directedHausdorff2(const GridGeometry& g, const std::vector<uint8_t>& a,
                          const std::vector<uint8_t>& b, const NearestVoxelIndex& nearestB) {
    constexpr int64_t kShell = 2;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double minSpacing = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
    std::vector<double> worstBySlab(size_t(g.dims[2]), 0.0);
    // The largest distance found so far by any slice: pruning only needs a lower bound of the
    // answer, and the answer is the exact maximum however much is pruned (a voxel is skipped
    // only when its bound cannot beat a distance already found), so sharing it across the
    // threads changes no figure.
    std::atomic<double> sharedWorst{0.0};
    auto publish = [&](double worst) {
        double seen = sharedWorst.load(std::memory_order_relaxed);
        while (worst > seen &&
               !sharedWorst.compare_exchange_weak(seen, worst, std::memory_order_relaxed)) {
        }
    };
    parallelFor(size_t(g.dims[2]), [&](size_t k0, size_t k1) {
        double worst = sharedWorst.load(std::memory_order_relaxed);
        for (int64_t k = int64_t(k0); k < int64_t(k1); ++k) {
            for (int64_t j = 0; j < g.dims[1]; ++j) {
                worst = std::max(worst, sharedWorst.load(std::memory_order_relaxed));
                const size_t row = g.index(0, j, k);
                double bound = kInf; // upper bound of the previous voxel's distance
                for (int64_t i = 0; i < g.dims[0]; ++i) {
                    const size_t v = row + size_t(i);
                    if (!a[v] || b[v]) {
                        bound = b[v] ? 0.0 : kInf;
                        continue;
                    }
                    bound += g.spacing[0];
                    if (bound * bound <= worst)
                        continue;
                    double best = kInf;
                    int64_t r = 1;
                    for (; r <= kShell; ++r) {
                        for (int64_t dz = -r; dz <= r; ++dz)
                            for (int64_t dy = -r; dy <= r; ++dy) {
                                const bool faceYZ = std::abs(dz) == r || std::abs(dy) == r;
                                for (int64_t dx = -r; dx <= r; dx += faceYZ ? 1 : 2 * r) {
                                    const int64_t x = i + dx, y = j + dy, z = k + dz;
                                    if (!g.contains(x, y, z) || !b[g.index(x, y, z)])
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
                        best = nearestB.squaredDistance(i, j, k);
                    bound = std::sqrt(best);
                    worst = std::max(worst, best);
                }
                publish(worst);
            }
            worstBySlab[size_t(k)] = worst;
        }
    });
    return *std::max_element(worstBySlab.begin(), worstBySlab.end());
}

} // namespace

LevelErrorMeter::LevelErrorMeter(const BinaryVolume& object)
    : object_(object), nearestObject_(object.grid, object.inside) {
    objectVoxels_ = object.countInside();
}

LevelStats LevelErrorMeter::measure(const std::vector<uint8_t>& level, bool withTopology) const {
    LevelStats st;
    const GridGeometry& g = object_.grid;
    std::atomic<int64_t> tpA{0}, fpA{0}, fnA{0};
    parallelFor(
        level.size(),
        [&](size_t b, size_t e) {
            int64_t tp = 0, fp = 0, fn = 0;
            for (size_t v = b; v < e; ++v) {
                const bool in = level[v], obj = object_.inside[v];
                tp += in && obj;
                fn += !in && obj;
                fp += in && !obj;
            }
            tpA += tp;
            fpA += fp;
            fnA += fn;
        },
        1 << 20);
    const int64_t tp = tpA, fp = fpA, fn = fnA;
    st.coverage = objectVoxels_ ? double(tp) / double(objectVoxels_) : 1.0;
    st.iou = (tp + fp + fn) ? double(tp) / double(tp + fp + fn) : 1.0;
    // Symmetric Hausdorff distance between the two voxel sets; an empty set against a non-empty
    // one is as far as the grid's diagonal.
    double h2 = 0;
    const bool levelEmpty = tp + fp == 0, objectEmpty = objectVoxels_ == 0;
    if (levelEmpty != objectEmpty)
        h2 = std::pow(g.diagonal(), 2);
    else if (!levelEmpty) {
        if (fp > 0)
            h2 = std::max(h2, directedHausdorff2(g, level, object_.inside, nearestObject_));
        if (fn > 0) {
            const NearestVoxelIndex nearestLevel(g, level);
            h2 = std::max(h2, directedHausdorff2(g, object_.inside, level, nearestLevel));
        }
    }
    const double h = std::sqrt(h2);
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

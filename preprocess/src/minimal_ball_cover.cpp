#include "k10/preprocess/minimal_ball_cover.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "k10/parallel_for.hpp"
#include "k10/preprocess/ball_rasterizer.hpp"
#include "k10/timer.hpp"
#include <spdlog/spdlog.h>

namespace k10 {
namespace {

// The covered voxels of one grid row as sorted, disjoint, non-touching [begin, end) runs, so a
// whole ball span is tested in one lookup instead of voxel by voxel.
struct RowRuns {
    std::vector<std::pair<int32_t, int32_t>> runs;

    bool covers(int32_t i0, int32_t i1) const {
        auto it = std::upper_bound(runs.begin(), runs.end(), i0,
                                   [](int32_t v, const auto& r) { return v < r.second; });
        return it != runs.end() && it->first <= i0 && it->second >= i1;
    }
    void add(int32_t i0, int32_t i1) {
        // Merge every run that overlaps or touches [i0, i1).
        auto first = std::lower_bound(runs.begin(), runs.end(), i0,
                                      [](const auto& r, int32_t v) { return r.second < v; });
        auto last = first;
        while (last != runs.end() && last->first <= i1) {
            i0 = std::min(i0, last->first);
            i1 = std::max(i1, last->second);
            ++last;
        }
        first = runs.erase(first, last);
        runs.insert(first, {i0, i1});
    }
};

} // namespace

std::vector<uint32_t> minimalBallCover(const GridGeometry& g, const MedialBalls& balls) {
    const size_t n = balls.centre.size();
    const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    auto centreOf = [&](size_t b, double& gx, double& gy, double& gz) {
        const uint64_t c = balls.centre[b];
        gx = double(c % uint64_t(nx));
        gy = double((c / uint64_t(nx)) % uint64_t(ny));
        gz = double(c / uint64_t(nx * ny));
    };
    auto eachSpan = [&](uint32_t b, int64_t kLo, int64_t kHi, auto&& span) {
        double gx, gy, gz;
        centreOf(b, gx, gy, gz);
        return forEachBallSpan(g, gx, gy, gz, balls.squaredRadius[b], kLo, kHi, span);
    };

    // Phase 1, a cover: visit balls from the largest down and keep a ball only when it reaches a
    // voxel that no kept ball covers yet. Covered voxels only accumulate, so a batch of balls is
    // first tested in parallel: a ball found covered is rejected for good; the others are
    // re-tested in order, and kept (and painted) when still uncovered.
    Timer timer;
    std::vector<uint32_t> byRadius(n);
    std::iota(byRadius.begin(), byRadius.end(), 0u);
    const bool useCells = balls.cellVoxels.size() == n;
    std::stable_sort(byRadius.begin(), byRadius.end(), [&](uint32_t a, uint32_t b) {
        if (useCells && balls.cellVoxels[a] != balls.cellVoxels[b])
            return balls.cellVoxels[a] > balls.cellVoxels[b];
        return balls.squaredRadius[a] > balls.squaredRadius[b];
    });
    std::vector<RowRuns> covered(size_t(ny) * size_t(nz));
    auto isCovered = [&](uint32_t b) {
        return eachSpan(b, 0, nz, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
            return covered[size_t(j + ny * k)].covers(int32_t(i0), int32_t(i1));
        });
    };
    std::vector<uint32_t> candidates;
    std::vector<uint8_t> rejected;
    const size_t batch = 256;
    for (size_t start = 0; start < n; start += batch) {
        const size_t count = std::min(batch, n - start);
        rejected.assign(count, 0);
        parallelFor(
            count,
            [&](size_t begin, size_t end) {
                for (size_t t = begin; t < end; ++t)
                    rejected[t] = isCovered(byRadius[start + t]);
            },
            8);
        for (size_t t = 0; t < count; ++t) {
            const uint32_t b = byRadius[start + t];
            if (rejected[t] || isCovered(b))
                continue;
            candidates.push_back(b);
            eachSpan(b, 0, nz, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                covered[size_t(j + ny * k)].add(int32_t(i0), int32_t(i1));
                return true;
            });
        }
    }
    covered = {};
    spdlog::debug("minimality: cover phase kept {} of {} balls in {:.0f} ms", candidates.size(), n,
                  timer.elapsedMs());
    timer.reset();

    // Phase 2, minimality. Coverage counts of the candidates, and the wrapping sum of the ids of
    // the balls covering each voxel, which names the owner where the count is 1. Each ball adds at
    // the start of each of its row spans and subtracts just past it; prefix sums along rows give
    // the totals, at the cost of the balls' rows instead of their volume. Threads own z-slabs.
    std::vector<int32_t> cover(g.voxelCount(), 0);
    std::vector<uint32_t> idSum(g.voxelCount(), 0);
    const int64_t slab = 4, slabs = (nz + slab - 1) / slab;
    std::vector<std::vector<uint32_t>> bySlab(static_cast<size_t>(slabs));
    for (uint32_t b : candidates) {
        double gx, gy, gz;
        centreOf(b, gx, gy, gz);
        const double rz = std::sqrt(double(balls.squaredRadius[b])) / g.spacing[2];
        const int64_t s0 = std::clamp<int64_t>(int64_t(gz - rz) - 1, 0, nz - 1) / slab;
        const int64_t s1 = std::clamp<int64_t>(int64_t(gz + rz) + 1, 0, nz - 1) / slab;
        for (int64_t s = s0; s <= s1; ++s)
            bySlab[size_t(s)].push_back(b);
    }
    parallelFor(size_t(slabs), [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
            const int64_t kLo = int64_t(s) * slab, kHi = std::min(nz, kLo + slab);
            for (uint32_t b : bySlab[s])
                eachSpan(b, kLo, kHi, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                    const size_t row = g.index(0, j, k);
                    ++cover[row + size_t(i0)];
                    idSum[row + size_t(i0)] += b;
                    if (i1 < nx) {
                        --cover[row + size_t(i1)];
                        idSum[row + size_t(i1)] -= b;
                    }
                    return true;
                });
            for (int64_t k = kLo; k < kHi; ++k)
                for (int64_t j = 0; j < ny; ++j) {
                    const size_t row = g.index(0, j, k);
                    for (int64_t i = 1; i < nx; ++i) {
                        cover[row + size_t(i)] += cover[row + size_t(i) - 1];
                        idSum[row + size_t(i)] += idSum[row + size_t(i) - 1];
                    }
                }
        }
    });
    // A ball owning a voxel covered once keeps it: counts only fall, and never below 1 while the
    // owner stays. The removals below keep the id sums up to date and mark the owner of every voxel
    // whose count falls to 1, so at its turn a candidate has a voxel covered once exactly when it
    // is marked: the greedy test needs no scan, only a removal pays for its ball's volume.
    std::vector<uint8_t> kept(n, 0), owner(n, 0);
    for (uint32_t b : candidates)
        kept[b] = 1;
    for (size_t q = 0; q < cover.size(); ++q)
        if (cover[q] == 1)
            owner[idSum[q]] = 1;
    spdlog::debug("minimality: counts and owners in {:.0f} ms", timer.elapsedMs());
    timer.reset();
    size_t removed = 0;
    // Smallest first, as the candidates were found largest first.
    for (auto it = candidates.rbegin(); it != candidates.rend(); ++it) {
        const uint32_t b = *it;
        if (owner[b])
            continue;
        kept[b] = 0;
        ++removed;
        eachSpan(b, 0, nz, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
            const size_t row = g.index(0, j, k);
            int32_t* count = cover.data() + row;
            uint32_t* ids = idSum.data() + row;
            for (int64_t i = i0; i < i1; ++i) {
                ids[i] -= b;
                if (--count[i] == 1)
                    owner[ids[i]] = 1;
            }
            return true;
        });
    }
    spdlog::debug("minimality: {} greedy removals in {:.0f} ms", removed, timer.elapsedMs());
    std::vector<uint32_t> result;
    for (size_t b = 0; b < n; ++b)
        if (kept[b])
            result.push_back(uint32_t(b));
    return result;
}

} // namespace k10

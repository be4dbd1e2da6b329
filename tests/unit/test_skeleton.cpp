#include <doctest/doctest.h>

#include <algorithm>
#include <random>

#include "k10/preprocess/skeleton/distance_transform.hpp"
#include "k10/preprocess/skeleton/medial_axis.hpp"
#include "k10/preprocess/skeleton/minimal_ball_cover.hpp"
#include "k10/preprocess/skeleton/skeleton.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/parallel_for.hpp"
#include "test_volumes.hpp"

using namespace k10;

namespace {

// Union of the discrete balls (integer centres, squared radii from the EDT).
BinaryVolume unionOf(const GridGeometry& g, const MedialBalls& m,
                     const std::vector<uint32_t>& ids) {
    BinaryVolume v(g);
    for (uint32_t b : ids) {
        const uint32_t c = m.centre[b];
        const int64_t nx = g.dims[0], ny = g.dims[1];
        forEachBallSpan(g, double(c % nx), double((c / nx) % ny), double(c / (nx * ny)),
                        m.squaredRadius[b], 0, g.dims[2],
                        [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                            for (int64_t i = i0; i < i1; ++i)
                                v.at(i, j, k) = 1;
                            return true;
                        });
    }
    return v;
}

// Every kept ball must own a voxel that no other kept ball covers (paper's minimality).
bool everyBallHasPrivateVoxel(const GridGeometry& g, const MedialBalls& m,
                              const std::vector<uint32_t>& ids) {
    std::vector<int> count(g.voxelCount(), 0);
    auto each = [&](uint32_t b, auto&& f) {
        const uint32_t c = m.centre[b];
        const int64_t nx = g.dims[0], ny = g.dims[1];
        forEachBallSpan(g, double(c % nx), double((c / nx) % ny), double(c / (nx * ny)),
                        m.squaredRadius[b], 0, g.dims[2],
                        [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                            for (int64_t i = i0; i < i1; ++i)
                                f(g.index(i, j, k));
                            return true;
                        });
    };
    for (uint32_t b : ids)
        each(b, [&](size_t q) { ++count[q]; });
    for (uint32_t b : ids) {
        bool owns = false;
        each(b, [&](size_t q) { owns = owns || count[q] == 1; });
        if (!owns)
            return false;
    }
    return true;
}

void checkExactSkeleton(const BinaryVolume& v) {
    const auto dt = squaredDistanceTransform(v);
    const MedialBalls m = reducedMedialAxis(v.grid, dt);
    std::vector<uint32_t> all(m.centre.size());
    for (size_t i = 0; i < all.size(); ++i)
        all[i] = uint32_t(i);
    CHECK(countMismatches(unionOf(v.grid, m, all), v) == 0);
    const auto kept = minimalBallCover(v.grid, m);
    CHECK(kept.size() <= m.centre.size());
    CHECK(countMismatches(unionOf(v.grid, m, kept), v) == 0);
    CHECK(everyBallHasPrivateVoxel(v.grid, m, kept));
    const SkeletonResult r = computeSkeleton(v, false);
    CHECK(r.reconstructionMismatchVoxels == 0);
    CHECK(r.minimal == kept.size());
}

} // namespace

TEST_CASE("medial axis and minimal set reconstruct random volumes exactly") {
    std::mt19937 rng(4242);
    for (int trial = 0; trial < 8; ++trial)
        checkExactSkeleton(testvol::randomVolume(rng, {9, 8, 7}, {1, 1, 1}, 0.5 + 0.05 * trial));
    for (int trial = 0; trial < 6; ++trial)
        checkExactSkeleton(testvol::randomBlobs(rng, {24, 20, 18}, {1, 1, 1}, 3 + trial));
}

TEST_CASE("medial axis and minimal set reconstruct anisotropic volumes exactly") {
    std::mt19937 rng(99);
    for (int trial = 0; trial < 6; ++trial)
        checkExactSkeleton(testvol::randomBlobs(rng, {20, 22, 16}, {0.617, 0.617, 1.333}, 4));
    for (int trial = 0; trial < 6; ++trial)
        checkExactSkeleton(testvol::randomVolume(rng, {8, 9, 7}, {1, 2.5, 0.5}, 0.6));
}

TEST_CASE("a solid ball is mostly represented by few balls") {
    GridGeometry g;
    g.dims = {31, 31, 31};
    BinaryVolume v(g);
    for (int64_t k = 0; k < 31; ++k)
        for (int64_t j = 0; j < 31; ++j)
            for (int64_t i = 0; i < 31; ++i) {
                const double d2 =
                    double((i - 15) * (i - 15) + (j - 15) * (j - 15) + (k - 15) * (k - 15));
                v.at(i, j, k) = d2 < 144.0;
            }
    const SkeletonResult r = computeSkeleton(v, false);
    CHECK(r.reconstructionMismatchVoxels == 0);
    CHECK(r.minimal >= 1);
    CHECK(r.minimal < r.cmb);
}

namespace {

// The greedy filter of minimal_ball_cover.hpp written the plain way, voxel by voxel: phase 1
// keeps a ball (by decreasing power cell, then radius, then index) when it reaches an uncovered
// voxel; phase 2 visits the kept balls from the last one kept to the first and removes one when
// every voxel it covers is covered at least twice.
std::vector<uint32_t> plainGreedy(const GridGeometry& g, const MedialBalls& m) {
    const size_t n = m.centre.size();
    std::vector<uint32_t> order(n);
    for (size_t i = 0; i < n; ++i)
        order[i] = uint32_t(i);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        if (m.cellVoxels[a] != m.cellVoxels[b])
            return m.cellVoxels[a] > m.cellVoxels[b];
        return m.squaredRadius[a] > m.squaredRadius[b];
    });
    auto voxels = [&](uint32_t b) {
        std::vector<size_t> out;
        const uint32_t c = m.centre[b];
        const int64_t nx = g.dims[0], ny = g.dims[1];
        forEachBallSpan(g, double(c % nx), double((c / nx) % ny), double(c / (nx * ny)),
                        m.squaredRadius[b], 0, g.dims[2],
                        [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                            for (int64_t i = i0; i < i1; ++i)
                                out.push_back(g.index(i, j, k));
                            return true;
                        });
        return out;
    };
    std::vector<int> count(g.voxelCount(), 0);
    std::vector<uint32_t> candidates;
    for (uint32_t b : order) {
        const auto vs = voxels(b);
        if (std::all_of(vs.begin(), vs.end(), [&](size_t q) { return count[q] > 0; }))
            continue;
        candidates.push_back(b);
        for (size_t q : vs)
            count[q] = 1;
    }
    std::fill(count.begin(), count.end(), 0);
    for (uint32_t b : candidates)
        for (size_t q : voxels(b))
            ++count[q];
    std::vector<uint32_t> kept;
    for (auto it = candidates.rbegin(); it != candidates.rend(); ++it) {
        const auto vs = voxels(*it);
        if (std::any_of(vs.begin(), vs.end(), [&](size_t q) { return count[q] == 1; })) {
            kept.push_back(*it);
            continue;
        }
        for (size_t q : vs)
            --count[q];
    }
    std::sort(kept.begin(), kept.end());
    return kept;
}

} // namespace

TEST_CASE("minimal set equals the plain greedy filter, on one thread and on three") {
    std::mt19937 rng(2024);
    for (int trial = 0; trial < 4; ++trial) {
        const std::array<double, 3> spacing =
            trial % 2 ? std::array<double, 3>{0.8, 0.8, 1.3} : std::array<double, 3>{1, 1, 1};
        const BinaryVolume v = testvol::randomBlobs(rng, {56, 48, 44}, spacing, 6 + 2 * trial);
        const auto dt = squaredDistanceTransform(v);
        const MedialBalls m = reducedMedialAxis(v.grid, dt);
        const auto expected = plainGreedy(v.grid, m);
        for (int threads : {1, 3}) {
            setThreadCount(threads);
            const auto kept = minimalBallCover(v.grid, m);
            CHECK(kept == expected);
            CHECK(minimalBallCover(v, m) == expected);
            CHECK(countMismatches(unionOf(v.grid, m, kept), v) == 0);
        }
        setThreadCount(0);
        CHECK(everyBallHasPrivateVoxel(v.grid, m, expected));
    }
}

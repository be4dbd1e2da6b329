#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

#include "k10/preprocess/skeleton/distance_transform.hpp"
#include "test_volumes.hpp"

using namespace k10;

namespace {

// Brute force: minimum over every background voxel and the background layer around the grid,
// with the same expression order as the separable passes, rounded towards zero to float.
std::vector<float> bruteForceEdt(const BinaryVolume& v) {
    const auto& g = v.grid;
    const auto d = g.dims;
    std::vector<float> out(g.voxelCount(), 0.0f);
    for (int64_t k = 0; k < d[2]; ++k)
        for (int64_t j = 0; j < d[1]; ++j)
            for (int64_t i = 0; i < d[0]; ++i) {
                if (!v.at(i, j, k))
                    continue;
                double best = std::numeric_limits<double>::infinity();
                for (int64_t z = -1; z <= d[2]; ++z)
                    for (int64_t y = -1; y <= d[1]; ++y)
                        for (int64_t x = -1; x <= d[0]; ++x) {
                            const bool outside = !g.contains(x, y, z);
                            if (!outside && v.at(x, y, z))
                                continue;
                            const double dx = double(i - x) * g.spacing[0];
                            const double dy = double(j - y) * g.spacing[1];
                            const double dz = double(k - z) * g.spacing[2];
                            best = std::min(best, (dx * dx + dy * dy) + dz * dz);
                        }
                float r = float(best);
                if (double(r) > best)
                    r = std::nextafter(r, 0.0f);
                out[g.index(i, j, k)] = r;
            }
    return out;
}

size_t countDifferences(const std::vector<float>& a, const std::vector<float>& b) {
    size_t n = 0;
    for (size_t i = 0; i < a.size(); ++i)
        n += a[i] != b[i];
    return n;
}

} // namespace

TEST_CASE("EDT equals brute force on random isotropic volumes") {
    std::mt19937 rng(12345);
    for (int trial = 0; trial < 12; ++trial) {
        const double density = 0.3 + 0.06 * trial;
        BinaryVolume v = testvol::randomVolume(rng, {7 + trial % 5, 9 - trial % 3, 6 + trial % 4},
                                               {1, 1, 1}, density);
        CHECK(countDifferences(squaredDistanceTransform(v), bruteForceEdt(v)) == 0);
    }
}

TEST_CASE("EDT equals brute force on random anisotropic volumes") {
    std::mt19937 rng(777);
    const std::array<std::array<double, 3>, 4> spacings{
        {{0.617, 0.617, 1.333}, {1, 2.5, 0.5}, {3.94, 3.94, 3.65}, {0.3, 1.7, 1.1}}};
    for (int trial = 0; trial < 12; ++trial) {
        BinaryVolume v = testvol::randomVolume(rng, {8 + trial % 3, 7, 9 - trial % 4},
                                               spacings[size_t(trial % 4)], 0.55 + 0.03 * trial);
        CHECK(countDifferences(squaredDistanceTransform(v), bruteForceEdt(v)) == 0);
    }
}

TEST_CASE("EDT of a single voxel and of a full row") {
    GridGeometry g;
    g.dims = {5, 1, 1};
    BinaryVolume v(g);
    v.at(2, 0, 0) = 1;
    auto dt = squaredDistanceTransform(v);
    CHECK(dt[2] == 1.0f);
    CHECK(dt[0] == 0.0f);
    std::fill(v.inside.begin(), v.inside.end(), 1);
    dt = squaredDistanceTransform(v);
    // One voxel thick in y and z: the background layer outside the grid is one voxel away.
    CHECK(dt[2] == 1.0f);
}

TEST_CASE("EDT of a grid too long for 16-bit offsets equals a windowed brute force") {
    // 140,000 voxels along x: the x and y offsets no longer fit 16 bits, so the transform keeps
    // them in a separate 64-bit buffer. With spacing 4 across a 3 x 3 section, every distance is
    // at most 8^2 (the plane outside the grid), so background beyond |dx| = 8 cannot matter.
    GridGeometry g;
    g.dims = {140000, 3, 3};
    g.spacing = {1, 4, 4};
    std::mt19937 rng(31);
    BinaryVolume v(g);
    std::bernoulli_distribution in(0.97);
    for (auto& x : v.inside)
        x = in(rng);
    const auto dt = squaredDistanceTransform(v);
    size_t differences = 0, positive = 0;
    for (int64_t k = 0; k < 3; ++k)
        for (int64_t j = 0; j < 3; ++j)
            for (int64_t i = 0; i < g.dims[0]; ++i) {
                double best = 0;
                if (v.at(i, j, k)) {
                    best = std::numeric_limits<double>::infinity();
                    for (int64_t z = -1; z <= 3; ++z)
                        for (int64_t y = -1; y <= 3; ++y)
                            for (int64_t x = i - 9; x <= i + 9; ++x) {
                                if (g.contains(x, y, z) && v.at(x, y, z))
                                    continue;
                                const double dx = double(i - x), dy = double(j - y) * 4.0,
                                             dz = double(k - z) * 4.0;
                                best = std::min(best, (dx * dx + dy * dy) + dz * dz);
                            }
                }
                positive += best > 0;
                differences += dt[g.index(i, j, k)] != float(best);
            }
    CHECK(positive > 1000000);
    CHECK(differences == 0);
}

// The overlap graph's spatial index stays proportional to the balls however stretched their box
// is (regression: a 32765x2x2 volume with spacings 1e30 overflowed the cell count and wrote past
// a heap buffer; spacings 1 1 1e7 asked for about 10 GB of cells). Its edges are the brute-force
// overlapping pairs whatever cell size it had to take.
#include <doctest/doctest.h>

#include <random>
#include <set>

#include "k10/preprocess/graph/overlap_graph.hpp"

using namespace k10;

namespace {

std::set<std::pair<uint32_t, uint32_t>> bruteForcePairs(const BallSet& b) {
    std::set<std::pair<uint32_t, uint32_t>> pairs;
    for (uint32_t i = 0; i < b.size(); ++i)
        for (uint32_t j = i + 1; j < b.size(); ++j) {
            const double dx = double(b.x[i]) - b.x[j], dy = double(b.y[i]) - b.y[j],
                         dz = double(b.z[i]) - b.z[j];
            const double rs = double(b.radius[i]) + b.radius[j];
            if (dx * dx + dy * dy + dz * dz < rs * rs)
                pairs.emplace(i, j);
        }
    return pairs;
}

void checkAgainstBruteForce(const BallSet& b) {
    const OverlapGraph g = buildOverlapGraph(b);
    std::set<std::pair<uint32_t, uint32_t>> got;
    for (size_t e = 0; e < g.edgeCount(); ++e)
        got.emplace(g.edgeA[e], g.edgeB[e]);
    CHECK(got.size() == g.edgeCount());
    CHECK(got == bruteForcePairs(b));
}

} // namespace

TEST_CASE("overlap graph of a row of balls with two far outliers across a 1e30 box") {
    BallSet b;
    for (int i = 0; i < 400; ++i)
        b.push(float(1.5 * i), 0.0f, 0.0f, 1.0f);
    b.push(0.0f, 1e30f, 0.0f, 1.0f);
    b.push(0.0f, 0.0f, 1e30f, 1.0f);
    b.push(3.0f, 1e30f, 0.5f, 1.0f); // overlaps nothing: 3 apart from the first outlier
    b.push(1.0f, 1e30f, 0.5f, 1.0f); // overlaps the first outlier
    checkAgainstBruteForce(b);
}

TEST_CASE("overlap graph of very anisotropic ball positions (spacings 1 1 1e7)") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0, 16), w(0, 16e7f);
    BallSet b;
    for (int i = 0; i < 300; ++i)
        b.push(u(rng), u(rng), i < 280 ? u(rng) : w(rng), 1.0f + u(rng) / 8);
    checkAgainstBruteForce(b);
}

TEST_CASE("overlap graph with one ball far larger than the others") {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0, 100);
    BallSet b;
    for (int i = 0; i < 500; ++i)
        b.push(u(rng), u(rng), u(rng), 0.5f);
    b.push(50, 50, 50, 1e6f);
    checkAgainstBruteForce(b);
}

// Spanning graph: overlap graph against brute force, MST + hole loops give cycle rank = b1.
#include <doctest/doctest.h>

#include "k10/preprocess/graph/hole_loops.hpp"
#include "k10/preprocess/graph/overlap_graph.hpp"
#include "k10/preprocess/graph/spanning_graph.hpp"
#include "k10/preprocess/skeleton/topology.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

TEST_CASE("overlap graph matches the brute-force pair list") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> pos(0, 50), rad(0.5f, 6.0f);
    BallSet b;
    for (int i = 0; i < 400; ++i)
        b.push(pos(rng), pos(rng), pos(rng), rad(rng));
    const OverlapGraph g = buildOverlapGraph(b);
    size_t brute = 0;
    for (uint32_t i = 0; i < b.size(); ++i)
        for (uint32_t j = i + 1; j < b.size(); ++j) {
            const double dx = b.x[i] - b.x[j], dy = b.y[i] - b.y[j], dz = b.z[i] - b.z[j];
            const double rs = double(b.radius[i]) + b.radius[j];
            const bool overlap = dx * dx + dy * dy + dz * dz < rs * rs;
            brute += overlap;
            CHECK((g.findEdge(i, j) >= 0) == overlap);
        }
    CHECK(g.edgeCount() == brute);
}

TEST_CASE("triple intersection test") {
    BallSet b;
    b.push(0, 0, 0, 1);
    b.push(1.5f, 0, 0, 1);
    b.push(0.75f, 1.2f, 0, 1); // pairwise overlapping, no common point near the middle? check
    b.push(0.75f, 0.3f, 0, 1);
    b.push(0.75f, 5, 0, 1);
    CHECK(ballsShareAPoint(b, 0, 1, 3));
    CHECK_FALSE(ballsShareAPoint(b, 0, 1, 4));
    // Three unit balls on an equilateral triangle of side 1.9: pairwise overlapping, but the
    // circumradius 1.097 > 1 leaves a gap in the middle.
    BallSet t;
    t.push(0, 0, 0, 1);
    t.push(1.9f, 0, 0, 1);
    t.push(0.95f, 1.6454f, 0, 1);
    CHECK_FALSE(ballsShareAPoint(t, 0, 1, 2));
    t.radius[2] = 1.2f;
    t.radius[0] = 1.2f;
    t.radius[1] = 1.2f;
    CHECK(ballsShareAPoint(t, 0, 1, 2));
}

static void checkCycleRank(const BinaryVolume& v, int expectedB1) {
    const BallSet balls = testshapes::minimalBalls(v);
    const Topology topo = bettiNumbers(v);
    REQUIRE(topo.b1 == expectedB1);
    const SpanningGraph sg = buildSpanningGraph(balls, topo.b1, true);
    CHECK(sg.components == topo.b0);
    CHECK(sg.nerveHoles == topo.b1);
    CHECK(sg.cycleRank() == topo.b1);
    // The fast path (no nerve search when b1 = 0) gives the same graph.
    const SpanningGraph fast = buildSpanningGraph(balls, topo.b1);
    CHECK(fast.cycleRank() == topo.b1);
    if (topo.b1 == 0) {
        CHECK(fast.nerveHoles == -1);
        CHECK(fast.edgeA == sg.edgeA);
        CHECK(fast.edgeB == sg.edgeB);
    }
}

TEST_CASE("spanning graph cycle rank equals b1 on synthetic shapes") {
    SUBCASE("torus") {
        checkCycleRank(testshapes::torus(), 1);
    }
    SUBCASE("genus2") {
        checkCycleRank(testshapes::genus2(), 2);
    }
    SUBCASE("sphere") {
        checkCycleRank(testshapes::sphere(), 0);
    }
    SUBCASE("hollow") {
        checkCycleRank(testshapes::hollow(), 0);
    }
}

TEST_CASE("spanning graph cycle rank equals b1 on random unions of rings") {
    for (unsigned seed = 1; seed <= 4; ++seed) {
        const BinaryVolume v = testshapes::randomRings(seed, 3);
        const Topology topo = bettiNumbers(v);
        const BallSet balls = testshapes::minimalBalls(v);
        const SpanningGraph sg = buildSpanningGraph(balls, topo.b1, true);
        INFO("seed " << seed << " b0 " << topo.b0 << " b1 " << topo.b1);
        CHECK(topo.b0 >= 2);
        CHECK(sg.components == topo.b0);
        CHECK(sg.nerveHoles == topo.b1);
        CHECK(sg.cycleRank() == topo.b1);
    }
}

// Pyramid: every level keeps b0/b1 (and the cavity of `hollow`), parents are adjacent survivors,
// levels shrink down to the floor, the model round-trips and stays small.
#include <doctest/doctest.h>

#include <filesystem>

#include "k10/model/model_reader.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"
#include "k10/preprocess/pyramid/pyramid_builder.hpp"
#include "k10/preprocess/skeleton/topology.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

namespace {

Model buildShape(const BinaryVolume& v, const Topology& topo, bool relax = true) {
    Model m = Model::singleLevel("test", v.grid, testshapes::minimalBalls(v));
    PyramidOptions o;
    o.relax = relax;
    o.quiet = true;
    buildPyramid(m, v, topo, o);
    return m;
}

void checkPyramid(const BinaryVolume& v) {
    const Topology topo = bettiNumbers(v);
    const Model m = buildShape(v, topo);
    const size_t n = m.balls.size();
    INFO("balls " << n << " levels " << m.levelCount());
    REQUIRE(m.levelCount() >= 3);
    CHECK(m.kernel.fitted);
    // Cycle rank of G0.
    CHECK(int64_t(m.levels[0].edgeA.size()) - int64_t(n) + topo.b0 == topo.b1);
    for (int l = 0; l < m.levelCount(); ++l) {
        const LevelStats& s = m.levels[size_t(l)].stats;
        CHECK(s.measured);
        CHECK(s.b0 == topo.b0);
        CHECK(s.b1 == topo.b1);
        CHECK(s.iou >= s.iouBeforeRelax);
        // The stored level really has that many balls, and its revoxelized surface has the
        // object's topology (b2 included: the cavity of `hollow` survives).
        std::vector<uint32_t> idx;
        const BallSet balls = m.levelBalls(l, &idx);
        CHECK(balls.size() == s.primitives);
        PotentialGrid g(v, m.kernel.radiusFactor, m.kernel.threshold);
        g.build(balls);
        const Topology lt = bettiNumbers(g.surfaceVolume());
        CHECK(lt.b0 == topo.b0);
        CHECK(lt.b1 == topo.b1);
        CHECK(lt.b2 == topo.b2);
        CHECK(std::abs(g.iou() - s.iou) < 0.01);
        if (l > 0)
            CHECK(s.primitives < m.levels[size_t(l - 1)].stats.primitives);
        // Graph of the level: cycle rank kept.
        CHECK(int64_t(m.levels[size_t(l)].edgeA.size()) - int64_t(s.primitives) + topo.b0 ==
              topo.b1);
    }
    // Each ball removed at level l maps to a ball alive at level l that was adjacent in G(l-1).
    for (size_t i = 0; i < n; ++i) {
        const int l = m.removedAtLevel[i];
        if (l >= m.levelCount()) {
            CHECK(m.parent[i] == i);
            continue;
        }
        const uint32_t p = m.parent[i];
        CHECK(m.removedAtLevel[p] > l);
        const Level& prev = m.levels[size_t(l - 1)];
        bool adjacent = false;
        for (size_t e = 0; e < prev.edgeA.size() && !adjacent; ++e)
            adjacent = (prev.edgeA[e] == i && prev.edgeB[e] == p) ||
                       (prev.edgeA[e] == p && prev.edgeB[e] == i);
        CHECK(adjacent);
    }
}

} // namespace

TEST_CASE("pyramid keeps the topology at every level: torus") {
    checkPyramid(testshapes::torus());
}
TEST_CASE("pyramid keeps the topology at every level: genus2") {
    checkPyramid(testshapes::genus2());
}
TEST_CASE("pyramid keeps the topology at every level: sphere") {
    checkPyramid(testshapes::sphere());
}
TEST_CASE("pyramid keeps the topology at every level: hollow") {
    checkPyramid(testshapes::hollow());
}
TEST_CASE("pyramid keeps the topology at every level: random rings") {
    checkPyramid(testshapes::randomRings(3, 3));
}

TEST_CASE("pyramid model round-trips and stays under 1.5x level 0") {
    const BinaryVolume v = testshapes::torus(1.5);
    const Topology topo = bettiNumbers(v);
    Model m = buildShape(v, topo);
    const auto dir = std::filesystem::temp_directory_path();
    const std::string full = (dir / "k10_pyr_full.k10").string(),
                      single = (dir / "k10_pyr_l0.k10").string();
    writeModel(m, full);
    Model l0 = Model::singleLevel("test", v.grid, m.balls);
    l0.kernel = m.kernel;
    l0.levels[0] = m.levels[0];
    writeModel(l0, single);
    const double ratio =
        double(std::filesystem::file_size(full)) / double(std::filesystem::file_size(single));
    INFO("size ratio " << ratio << " levels " << m.levelCount());
    CHECK(ratio < 1.5);
    const Model back = readModel(full);
    CHECK(back.levelCount() == m.levelCount());
    CHECK(back.levelBalls(back.levelCount() - 1).size() == m.levels.back().stats.primitives);
    std::filesystem::remove(full);
    std::filesystem::remove(single);
}

TEST_CASE("pyramid honours removals per step and the floor") {
    const BinaryVolume v = testshapes::sphere();
    const Topology topo = bettiNumbers(v);
    Model m = Model::singleLevel("test", v.grid, testshapes::minimalBalls(v));
    PyramidOptions o;
    o.quiet = true;
    o.relax = false;
    o.removalsPerStep = 5;
    o.floorFraction = 0.5;
    buildPyramid(m, v, topo, o);
    const uint32_t n = m.levels[0].stats.primitives;
    for (int l = 1; l < m.levelCount(); ++l)
        CHECK(m.levels[size_t(l - 1)].stats.primitives - m.levels[size_t(l)].stats.primitives <= 5);
    CHECK(m.levels.back().stats.primitives >= n / 2);
    CHECK(m.levels.back().stats.primitives <= n / 2 + 5);
}

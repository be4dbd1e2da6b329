// Relaxation: never lowers IoU, never changes the topology, improves a coarse level; the guarded
// grid updates agree with a fresh evaluation.
#include <doctest/doctest.h>

#include "k10/preprocess/pyramid/blend_fit.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"
#include "k10/preprocess/pyramid/relaxation.hpp"
#include "k10/preprocess/skeleton/topology.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

static void checkRelax(const BinaryVolume& v, unsigned keepEvery) {
    const Topology topo = bettiNumbers(v);
    const BallSet all = testshapes::minimalBalls(v);
    const BlendFit fit = fitBlend(v, all);
    // A coarse level: every keepEvery-th ball, with the kernel fitted to level 0.
    BallSet coarse;
    for (size_t i = 0; i < all.size(); i += keepEvery)
        coarse.push(all.x[i], all.y[i], all.z[i], all.radius[i]);
    PotentialGrid grid(v, fit.kernel.radiusFactor, fit.kernel.threshold);
    grid.build(coarse);
    const Topology before = bettiNumbers(grid.surfaceVolume());
    const double iou0 = grid.iou();
    std::vector<uint8_t> alive(coarse.size(), 1);
    const RelaxResult r = relaxLevel(grid, coarse, alive, RelaxOptions{});
    INFO("balls " << coarse.size() << " iou " << iou0 << " -> " << grid.iou());
    CHECK(r.errorDelta <= 0);
    CHECK(grid.iou() >= iou0);
    CHECK(r.changed.size() > 0);
    const Topology after = bettiNumbers(grid.surfaceVolume());
    CHECK(after.b0 == before.b0);
    CHECK(after.b1 == before.b1);
    CHECK(after.b2 == before.b2);
    // Incremental state equals a rebuild from the relaxed values (up to float rounding at a few
    // voxels on the threshold).
    PotentialGrid fresh(v, fit.kernel.radiusFactor, fit.kernel.threshold);
    fresh.build(coarse);
    CHECK(std::abs(fresh.errors() - grid.errors()) <= 3);
    (void)topo;
}

TEST_CASE("relaxation improves a coarse torus and keeps its topology") {
    checkRelax(testshapes::torus(), 3);
}
TEST_CASE("relaxation keeps the cavity of the hollow ball") {
    checkRelax(testshapes::hollow(), 3);
}
TEST_CASE("relaxation on a genus-2 solid") {
    checkRelax(testshapes::genus2(), 4);
}

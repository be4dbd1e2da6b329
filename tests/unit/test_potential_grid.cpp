// The potential grid's local updates: evaluate() predicts exactly the error change apply() makes,
// and a sequence of incremental changes leaves the same field and surface as a rebuild (the
// block culling must never skip a voxel that flips).
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "k10/preprocess/pyramid/potential_grid.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

TEST_CASE("potential grid: predicted and realised changes agree, incremental equals rebuilt") {
    const BinaryVolume obj = testshapes::torus(1.0);
    const GridGeometry& g = obj.grid;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> ux(2.0f, float(g.dims[0] - 3)),
        uz(2.0f, float(g.dims[2] - 3)), ur(2.0f, 9.0f), us(0.4f, 1.0f);
    BallSet balls;
    for (int b = 0; b < 300; ++b)
        balls.push(ux(rng), ux(rng), uz(rng), ur(rng));
    for (float& s : balls.strength)
        s = us(rng);
    PotentialGrid grid(obj, 1.3, 0.5);
    grid.build(balls);
    std::vector<uint8_t> alive(balls.size(), 1);
    for (int step = 0; step < 500; ++step) {
        const size_t b = rng() % balls.size();
        KernelBall cur = kernelBallOf(balls, b);
        KernelBall moved = cur;
        moved.x += float(int(rng() % 5) - 2);
        moved.radius = std::max(0.5f, moved.radius + float(int(rng() % 3) - 1));
        const int kind = int(rng() % 3); // 0 remove, 1 add back, 2 replace
        const KernelBall* from = nullptr;
        const KernelBall* to = nullptr;
        if (kind == 0 && alive[b])
            from = &cur;
        else if (kind == 1 && !alive[b])
            to = &cur;
        else if (kind == 2 && alive[b]) {
            from = &cur;
            to = &moved;
        } else
            continue;
        const int64_t before = grid.errors();
        const int64_t predicted = grid.evaluate(from, to);
        int64_t reported = 0;
        REQUIRE(grid.apply(from, to, false, &reported));
        CAPTURE(step);
        CHECK(grid.errors() - before == predicted);
        CHECK(reported == predicted);
        if (kind == 0)
            alive[b] = 0;
        else if (kind == 1)
            alive[b] = 1;
        else {
            balls.x[b] = moved.x;
            balls.radius[b] = moved.radius;
        }
    }
    BallSet live;
    for (size_t b = 0; b < balls.size(); ++b)
        if (alive[b]) {
            live.push(balls.x[b], balls.y[b], balls.z[b], balls.radius[b], balls.strength[b]);
        }
    PotentialGrid fresh(obj, 1.3, 0.5);
    fresh.build(live);
    size_t fieldOff = 0, surfaceOff = 0;
    for (size_t v = 0; v < fresh.field().size(); ++v) {
        fieldOff += std::fabs(fresh.field()[v] - grid.field()[v]) > 1e-4f;
        // Voxels whose field sits within rounding of the threshold may legitimately differ.
        if (std::fabs(fresh.field()[v] - 0.5f) > 1e-4f)
            surfaceOff += fresh.surface()[v] != grid.surface()[v];
    }
    size_t stale = 0; // the surface must be the field's threshold set everywhere
    for (size_t v = 0; v < grid.field().size(); ++v)
        stale += grid.surface()[v] != uint8_t(grid.field()[v] >= 0.5f);
    CHECK(stale == 0);
    CHECK(fieldOff == 0);
    CHECK(surfaceOff == 0);
    CHECK(std::llabs(fresh.errors() - grid.errors()) <= 2);
    // The per-block error counts stay in step: a ball covering the grid sees every error.
    const KernelBall everything{float(g.dims[0]) / 2, float(g.dims[1]) / 2, float(g.dims[2]) / 2,
                                float(g.dims[0] + g.dims[1] + g.dims[2]), 1.0f};
    CHECK(grid.errorsNear(everything) == grid.errors());
}

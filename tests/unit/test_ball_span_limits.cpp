// forEachBallSpan with values from a hostile grid (regression: spacing 1e308 made r / spacing
// infinite, and its conversion to int64 undefined): it must visit only voxels of the grid and
// return, whatever the numbers.
#include <doctest/doctest.h>

#include <limits>

#include "k10/preprocess/voxel/ball_rasterizer.hpp"

using namespace k10;

namespace {

// Visits the ball's spans and checks each lies in the grid; returns the voxels covered.
int64_t coveredVoxels(const GridGeometry& g, double gx, double gy, double gz, double r2) {
    int64_t voxels = 0;
    forEachBallSpan(g, gx, gy, gz, r2, 0, g.dims[2],
                    [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                        CHECK(g.contains(i0, j, k));
                        CHECK(g.contains(i1 - 1, j, k));
                        voxels += i1 - i0;
                        return true;
                    });
    return voxels;
}

} // namespace

TEST_CASE("forEachBallSpan stays in the grid with absurd spacings and radii") {
    GridGeometry g;
    g.dims = {8, 8, 8};
    g.spacing = {1e308, 1, 1};
    CHECK(coveredVoxels(g, 3, 3, 3, 4.0) == 9); // x steps are 1e308: one voxel per row
    g.spacing = {1, 1, 1e-308};
    CHECK(coveredVoxels(g, 3, 3, 3, 1.0) == 8); // every z slice: one voxel each
    g.spacing = {1, 1, 1};
    CHECK(coveredVoxels(g, 3, 3, 3, 1e300) == 512); // the whole grid, without a long walk
    CHECK(coveredVoxels(g, 1e300, 3, 3, 4.0) == 0);
    const double inf = std::numeric_limits<double>::infinity();
    CHECK(coveredVoxels(g, 3, 3, 3, inf) == 0);
    CHECK(coveredVoxels(g, std::numeric_limits<double>::quiet_NaN(), 3, 3, 4.0) == 0);
    CHECK(coveredVoxels(g, 3, 3, 3, 1.0) == 1); // open ball: only the centre
}

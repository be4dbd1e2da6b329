// The model's reference distance field (k10/model/reference_distance.hpp): the preprocess's
// signed EDT of a voxel sphere reads back the distance to the sphere's surface, on the voxel grid
// and on a coarse one, and --colour-by level-error colours a render by it.
#include <doctest/doctest.h>

#include <cmath>

#include "k10/model/model.hpp"
#include "k10/preprocess/export/reference_field.hpp"
#include "k10/render/frame_renderer.hpp"
#include "k10/view/error_ramp.hpp"

using namespace k10;

namespace {

// A ball of radius `radius` voxels at the centre of an n^3 grid of unit voxels.
BinaryVolume voxelSphere(int n, double radius) {
    GridGeometry g;
    g.dims = {uint32_t(n), uint32_t(n), uint32_t(n)};
    g.spacing = {1, 1, 1};
    g.origin = {0, 0, 0};
    BinaryVolume v(g);
    const double c = (n - 1) / 2.0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v.at(i, j, k) = std::hypot(i - c, j - c, k - c) <= radius ? 1 : 0;
    return v;
}

} // namespace

TEST_CASE("the reference field of a voxel sphere gives the distance to its surface") {
    const int n = 40;
    const double radius = 11, c = (n - 1) / 2.0;
    const BinaryVolume sphere = voxelSphere(n, radius);
    for (int maxSide : {160, 10}) { // every voxel, then every 4th
        CAPTURE(maxSide);
        const ReferenceDistance r = referenceDistanceOf(sphere, maxSide);
        REQUIRE(std::string(referenceDistanceProblem(r)).empty());
        CHECK(r.dims[0] == (maxSide == 160 ? uint32_t(n) : uint32_t((n - 1) / 4 + 1)));
        const double tolerance = maxSide == 160 ? 0.8 : 1.6;
        for (double at : {3.0, 7.0, 11.0, 14.0, 17.0}) {
            CAPTURE(at);
            // Along a diagonal direction, so no axis is favoured.
            const double d = at / std::sqrt(3.0);
            CHECK(std::fabs(r.absDistance(c + d, c + d, c + d) - std::fabs(at - radius)) <=
                  tolerance);
        }
        // Saturation: far outside reads as at least a few voxels, never beyond the code range.
        CHECK(r.absDistance(0, 0, 0) <= r.saturation() + 1e-9);
        // Beyond the sampled box: the box's nearest point.
        CHECK(r.absDistance(c, c, -50) == r.absDistance(c, c, 0));
    }
}

TEST_CASE("a malformed reference field is named") {
    ReferenceDistance r;
    CHECK(std::string(referenceDistanceProblem(r)).empty()); // absent is fine
    r.dims = {2, 2, 2};
    r.origin = {0, 0, 0};
    r.spacing = {1, 1, 1};
    r.step = 0.25;
    r.codes.assign(8, 0);
    CHECK(std::string(referenceDistanceProblem(r)).empty());
    r.codes.pop_back();
    CHECK_FALSE(std::string(referenceDistanceProblem(r)).empty());
    r.codes.push_back(0);
    r.step = 0;
    CHECK_FALSE(std::string(referenceDistanceProblem(r)).empty());
    r.step = 0.25;
    r.spacing[1] = -1;
    CHECK_FALSE(std::string(referenceDistanceProblem(r)).empty());
}

TEST_CASE("--colour-by level-error colours hits by the reference distance") {
    BallSet b;
    b.push(0, 0, 0, 1.5f);
    GridGeometry g;
    g.dims = {16, 16, 16};
    g.spacing = {0.25, 0.25, 0.25};
    g.origin = {-1.875, -1.875, -1.875};
    const Model model = Model::singleLevel("test:ball", g, b);
    auto level = prepareLevel(model, 0);
    ReferenceDistance near, far;
    for (ReferenceDistance* r : {&near, &far}) {
        r->dims = {16, 16, 16};
        r->origin = {g.origin[0], g.origin[1], g.origin[2]};
        r->spacing = {0.25, 0.25, 0.25};
        r->step = 0.25 / 4;
        r->codes.assign(16 * 16 * 16, r == &near ? int8_t(0) : int8_t(-127));
    }
    FrameSettings fs;
    fs.width = 40;
    fs.height = 40;
    fs.view = ViewSpec{30, 20, 3.0};
    const Pixels plain = renderFrame(*level, fs);
    fs.look.colourBy = ColourBy::LevelError;
    fs.reference = &near;
    const Pixels onSurface = renderFrame(*level, fs);
    fs.reference = &far;
    const Pixels offSurface = renderFrame(*level, fs);
    const size_t centre = (size_t(20) * 40 + 20) * 3;
    // Background untouched, the object blue on the surface and red far from it.
    CHECK(onSurface[0] == plain[0]);
    CHECK(offSurface[0] == plain[0]);
    CHECK(onSurface[centre + 2] > onSurface[centre + 0]);
    CHECK(offSurface[centre + 0] > offSurface[centre + 2]);
    CHECK(onSurface != plain);
    // The same bytes through any tiling (the sample passes' sums too).
    Pixels tile;
    renderTile(*level, fs, TileRect{0, 0, 40, 40}, tile);
    CHECK(tile == offSurface);
    // The ramp's ends.
    CHECK(levelErrorColour(0).b > levelErrorColour(0).r);
    CHECK(levelErrorColour(kLevelErrorFullScaleVoxels * 2).r ==
          levelErrorColour(kLevelErrorFullScaleVoxels).r);
}

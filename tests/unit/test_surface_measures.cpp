// Surface figures: nearest-point queries against brute force; a single ball against an exact
// sphere mesh gives ndev ~ 0 and area ratio ~ 1; bumps (a ring of separate small blobs) raise
// both; the smoothed-volume reference of a voxel sphere has the sphere's area.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "k10/model/blob_kernel.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"
#include "k10/preprocess/pyramid/surface_measures.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

namespace {

// A UV sphere of radius r centred at c (outward, closed).
TriangleMesh sphereMesh(const Vec3& c, double r, int n) {
    TriangleMesh m;
    m.vertices.push_back(c + Vec3{0, 0, r});
    for (int i = 1; i < n; ++i)
        for (int j = 0; j < 2 * n; ++j) {
            const double th = std::numbers::pi * i / n, ph = std::numbers::pi * j / n;
            m.vertices.push_back(
                c +
                Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)} * r);
        }
    m.vertices.push_back(c + Vec3{0, 0, -r});
    auto at = [&](int i, int j) { return uint32_t(1 + (i - 1) * 2 * n + (j % (2 * n))); };
    const uint32_t last = uint32_t(m.vertices.size() - 1);
    for (int j = 0; j < 2 * n; ++j) {
        m.triangles.push_back({0, at(1, j), at(1, j + 1)});
        m.triangles.push_back({last, at(n - 1, j + 1), at(n - 1, j)});
        for (int i = 1; i + 1 < n; ++i) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    }
    return m;
}

GridGeometry unitGrid(int n) {
    GridGeometry g;
    g.dims = {n, n, n};
    return g;
}

} // namespace

TEST_CASE("reference surface: nearest point equals brute force") {
    const TriangleMesh m = sphereMesh({10, 10, 10}, 6, 24);
    const ReferenceSurface ref = ReferenceSurface::fromMesh(m);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-2, 22);
    for (int q = 0; q < 300; ++q) {
        const Vec3 p{u(rng), u(rng), u(rng)};
        // Brute force over the vertices bounds the answer from above; the sphere's exact
        // distance bounds it within the mesh's chordal error.
        double nearestVertex = 1e300;
        for (const Vec3& v : m.vertices)
            nearestVertex = std::min(nearestVertex, length(v - p));
        const ReferenceSurface::Nearest n = ref.nearest(p);
        CHECK(std::sqrt(n.distance2) <= nearestVertex + 1e-12);
        CHECK(std::fabs(std::sqrt(n.distance2) - std::fabs(length(p - Vec3{10, 10, 10}) - 6)) <
              0.06);
        CHECK(std::fabs(length(n.point - p) - std::sqrt(n.distance2)) < 1e-9);
    }
}

TEST_CASE("surface figures: one ball against its sphere, and bumps against a smooth ring") {
    const double k = 1.3, eps = 0.5;
    BallSet one;
    one.push(16, 16, 16, 8);
    const double iso = isolatedBlobRadius(k * 8, 1.0, eps);
    const ReferenceSurface sphere = ReferenceSurface::fromMesh(sphereMesh({16, 16, 16}, iso, 64));
    const SurfaceFigures f = measureSurface(BlendField(one, k, eps), unitGrid(32), sphere);
    CHECK(f.samples > 1000);
    CHECK(f.ndevMean < 1.0);
    CHECK(f.ndevP95 < 2.0);
    CHECK(std::fabs(f.areaRatio - 1) < 0.01);

    // A torus ring of 24 overlapping balls (smooth) vs 12 barely touching ones (beads).
    auto ring = [](int count, double r) {
        BallSet b;
        for (int i = 0; i < count; ++i) {
            const double a = 2 * std::numbers::pi * i / count;
            b.push(float(24 + 14 * std::cos(a)), float(24 + 14 * std::sin(a)), 24.0f, float(r));
        }
        return b;
    };
    const BinaryVolume torus =
        testshapes::fromPredicate(48, 48, 48, [](double x, double y, double z) {
            return testshapes::torusDist(x, y, z, 24, 24, 24, 14) < 3.5;
        });
    const ReferenceSurface ref = ReferenceSurface::fromVolume(torus);
    const SurfaceFigures smooth =
        measureSurface(BlendField(ring(24, 3.6), 1.6, 0.3), torus.grid, ref);
    const SurfaceFigures beads =
        measureSurface(BlendField(ring(12, 4.2), 1.05, 0.05), torus.grid, ref);
    INFO("smooth " << smooth.ndevMean << " " << smooth.areaRatio << ", beads " << beads.ndevMean
                   << " " << beads.areaRatio);
    CHECK(smooth.ndevMean < 8);
    CHECK(beads.ndevMean > 2 * smooth.ndevMean);
    CHECK(beads.ndevP95 > smooth.ndevP95);
}

TEST_CASE("smoothed-volume reference: a voxel sphere's iso-surface has the sphere's area") {
    const BinaryVolume v = testshapes::sphere(); // radius 12 voxels
    const ReferenceSurface ref = ReferenceSurface::fromVolume(v);
    CHECK(ref.triangleCount() > 1000);
    CHECK(std::fabs(ref.area() / (4 * std::numbers::pi * 144) - 1) < 0.03);
}

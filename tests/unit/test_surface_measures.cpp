// Surface figures: nearest-point queries against brute force; a single ball against an exact
// sphere mesh gives ndev ~ 0 and area ratio ~ 1; bumps (a ring of separate small blobs) raise
// both; the smoothed-volume reference of a voxel sphere has the sphere's area.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

#include "k10/model/blob_kernel.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"
#include "k10/preprocess/pyramid/surface_measures.hpp"
#include "k10/preprocess/pyramid/surface_probes.hpp"
#include "k10/util/parallel_for.hpp"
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

TEST_CASE("reference surface: the nearest triangle is the brute-force one, ties to the lowest") {
    const TriangleMesh m = sphereMesh({3, -2, 5}, 4, 12);
    const ReferenceSurface ref = ReferenceSurface::fromMesh(m);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-20, 20);
    for (int q = 0; q < 200; ++q) {
        // Far points too (the coarse levels' blends lie far from the reference).
        const Vec3 p = q % 2 ? Vec3{u(rng), u(rng), u(rng)} : Vec3{3, -2, 5} + Vec3{0, 0, 1} * q;
        const ReferenceSurface::Nearest n = ref.nearest(p);
        double best = 1e300;
        uint32_t bestT = 0;
        for (uint32_t t = 0; t < ref.triangleCount(); ++t) {
            // The same point-triangle distance as the query, through a one-triangle surface.
            TriangleMesh one;
            const auto& tr = ref.mesh().triangles[t];
            one.vertices = {ref.mesh().vertices[tr[0]], ref.mesh().vertices[tr[1]],
                            ref.mesh().vertices[tr[2]]};
            one.triangles = {{0, 1, 2}};
            const double d2 = ReferenceSurface::fromMesh(one).nearest(p).distance2;
            if (d2 < best) {
                best = d2;
                bestT = t;
            }
        }
        CHECK(n.distance2 == best);
        CHECK(n.triangle == bestT);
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

TEST_CASE("probe lines: crossings of one ball lie on its iso-sphere, area from their count") {
    const double k = 1.3, eps = 0.5;
    BallSet one;
    one.push(16, 16, 16, 8);
    const BlendField field(one, k, eps);
    const double iso = isolatedBlobRadius(k * 8, 1.0, eps);
    const double area = 4 * std::numbers::pi * iso * iso;
    const ProbeLines lines = ProbeLines::forArea(area, 20000);
    const std::vector<SurfaceSample> s = probeBlendSurface(field, lines);
    REQUIRE(s.size() > 15000);
    CHECK(s.size() % 2 == 0); // every line that enters leaves
    double worst = 0, worstNormal = 0;
    for (const SurfaceSample& p : s) {
        worst = std::max(worst, std::fabs(field.value(p.point) - eps));
        const Vec3 radial = normalize(p.point - Vec3{16, 16, 16});
        worstNormal = std::max(worstNormal, length(p.normal - radial));
    }
    CHECK(worst < 1e-9);
    CHECK(worstNormal < 1e-9);
    CHECK(std::fabs(lines.areaOf(s.size()) / area - 1) < 0.01);
}

TEST_CASE("probe lines: figures match the meshed ones and the same bytes on any thread count") {
    const double k = 1.3, eps = 0.5;
    BallSet one;
    one.push(16, 16, 16, 8);
    const double iso = isolatedBlobRadius(k * 8, 1.0, eps);
    const ReferenceSurface sphere = ReferenceSurface::fromMesh(sphereMesh({16, 16, 16}, iso, 64));
    const SurfaceFigures f = measureSurfaceByProbes(BlendField(one, k, eps), sphere);
    CHECK(f.samples > 25000);
    CHECK(f.ndevMean < 1.0);
    CHECK(f.ndevP95 < 2.0);
    CHECK(std::fabs(f.areaRatio - 1) < 0.01);

    // Beads against a smooth ring, as the meshed figures see them.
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
    for (const auto& [balls, kk, ee] :
         {std::tuple{ring(24, 3.6), 1.6, 0.3}, std::tuple{ring(12, 4.2), 1.05, 0.05}}) {
        const BlendField field(balls, kk, ee);
        const SurfaceFigures probed = measureSurfaceByProbes(field, ref);
        const SurfaceFigures meshed = measureSurface(field, torus.grid, ref);
        INFO("probed " << probed.ndevMean << " " << probed.ndevP95 << " " << probed.areaRatio
                       << ", meshed " << meshed.ndevMean << " " << meshed.ndevP95 << " "
                       << meshed.areaRatio);
        CHECK(std::fabs(probed.ndevMean - meshed.ndevMean) < 0.05 * meshed.ndevMean + 0.2);
        CHECK(std::fabs(probed.ndevP95 - meshed.ndevP95) < 0.05 * meshed.ndevP95 + 0.5);
        CHECK(std::fabs(probed.areaRatio - meshed.areaRatio) < 0.015);

        const int threads = threadCount();
        setThreadCount(1);
        const std::vector<SurfaceSample> a =
            probeBlendSurface(field, ProbeLines::forArea(ref.area(), 30000));
        setThreadCount(3);
        const std::vector<SurfaceSample> b =
            probeBlendSurface(field, ProbeLines::forArea(ref.area(), 30000));
        setThreadCount(threads);
        REQUIRE(a.size() == b.size());
        bool same = true;
        for (size_t i = 0; i < a.size(); ++i)
            same = same && a[i].point.x == b[i].point.x && a[i].point.y == b[i].point.y &&
                   a[i].point.z == b[i].point.z && a[i].normal.x == b[i].normal.x;
        CHECK(same);
    }
}

TEST_CASE("probe lines: a reference far smaller than the blend asks for a bounded lattice") {
    // The spacing follows the reference's area, but the lines over the blend's box are capped:
    // this returns quickly with few crossings instead of trillions of lines.
    BallSet big;
    big.push(0, 0, 0, 100);
    const ReferenceSurface tiny = ReferenceSurface::fromMesh(sphereMesh({0, 0, 0}, 0.01, 8));
    const SurfaceFigures f = measureSurfaceByProbes(BlendField(big, 1.3, 0.5), tiny);
    CHECK(f.samples > 0);
    CHECK(f.samples < 2000000);
    CHECK(f.areaRatio > 1e6); // the blend is that much larger
}

#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>

#include "k10/preprocess/io/mesh_reader.hpp"
#include "k10/preprocess/voxel/mesh_voxelizer.hpp"
#include "k10/preprocess/voxel/winding_number.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "test_data.hpp"
#include "volume_topology_counts.hpp"

using namespace k10;
using namespace k10::testing;

namespace {

TriangleMesh cubeMesh(double s) {
    TriangleMesh m;
    for (int i = 0; i < 8; ++i)
        m.vertices.push_back({i & 1 ? s : -s, i & 2 ? s : -s, i & 4 ? s : -s});
    // Outward, counter-clockwise seen from outside.
    const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                              {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (auto& f : q) {
        m.triangles.push_back({f[0], f[1], f[2]});
        m.triangles.push_back({f[0], f[2], f[3]});
    }
    return m;
}

TriangleMesh icosphere(int subdivisions, double radius) {
    TriangleMesh m;
    const double t = (1 + std::sqrt(5.0)) / 2;
    const double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                             {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                             {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v)
        m.vertices.push_back(normalize(Vec3(p[0], p[1], p[2])) * radius);
    m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                   {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                   {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                   {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end())
                return it->second;
            m.vertices.push_back(normalize(m.vertices[a] + m.vertices[b]) * radius);
            return mid[key] = uint32_t(m.vertices.size() - 1);
        };
        std::vector<std::array<uint32_t, 3>> next;
        for (auto [a, b, c] : m.triangles) {
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            next.push_back({a, ab, ca});
            next.push_back({b, bc, ab});
            next.push_back({c, ca, bc});
            next.push_back({ab, bc, ca});
        }
        m.triangles = next;
    }
    return m;
}

TriangleMesh torusMesh(double major, double minor, int nu, int nv) {
    TriangleMesh m;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
            m.vertices.push_back({(major + minor * std::cos(v)) * std::cos(u),
                                  (major + minor * std::cos(v)) * std::sin(u),
                                  minor * std::sin(v)});
        }
    auto id = [&](int i, int j) { return uint32_t(((i + nu) % nu) * nv + (j + nv) % nv); };
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return m;
}

double signedVolume(const TriangleMesh& m) {
    double v = 0;
    for (auto [a, b, c] : m.triangles)
        v += dot(m.vertices[a], cross(m.vertices[b], m.vertices[c])) / 6;
    return v;
}

TriangleMesh rotated(TriangleMesh m, double ax, double ay) {
    for (Vec3& p : m.vertices) {
        p = {p.x, p.y * std::cos(ax) - p.z * std::sin(ax), p.y * std::sin(ax) + p.z * std::cos(ax)};
        p = {p.x * std::cos(ay) + p.z * std::sin(ay), p.y,
             -p.x * std::sin(ay) + p.z * std::cos(ay)};
    }
    return m;
}

double voxelVolume(const BinaryVolume& v) {
    return double(v.countInside()) * v.grid.spacing[0] * v.grid.spacing[1] * v.grid.spacing[2];
}

void checkSolid(const BinaryVolume& v, int b1) {
    const Betti b = betti(v);
    CHECK(b.b0 == 1);
    CHECK(b.b1 == b1);
    CHECK(b.b2 == 0);
    CHECK(emptySlabs(v) == 0);
    CHECK(voxelsNearBorder(v, kVoxelizerMargin) == 0);
}

} // namespace

TEST_CASE("winding number: exact triangles sum to 1 inside and 0 outside a closed mesh") {
    const TriangleMesh m = icosphere(1, 1.0);
    auto brute = [&](const Vec3& q) {
        double w = 0;
        for (auto [a, b, c] : m.triangles)
            w += triangleWindingNumber(m.vertices[a], m.vertices[b], m.vertices[c], q);
        return w;
    };
    CHECK(brute({0, 0, 0}) == doctest::Approx(1.0).epsilon(1e-9));
    CHECK(brute({0.3, -0.2, 0.5}) == doctest::Approx(1.0).epsilon(1e-9));
    CHECK(std::fabs(brute({2, 0.1, 0})) < 1e-9);
    CHECK(std::fabs(brute({0, 0, -1.5})) < 1e-9);
}

TEST_CASE("winding number tree matches the exact sum, also on an open mesh") {
    TriangleMesh m = torusMesh(1.0, 0.35, 60, 24);
    m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 40); // open it
    const WindingNumberTree tree(m);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> d(-1.6, 1.6);
    double worst = 0, sum = 0;
    const int samples = 400;
    for (int s = 0; s < samples; ++s) {
        const Vec3 q(d(rng), d(rng), d(rng) * 0.5);
        double w = 0;
        for (auto [a, b, c] : m.triangles)
            w += triangleWindingNumber(m.vertices[a], m.vertices[b], m.vertices[c], q);
        worst = std::max(worst, std::fabs(w - tree.evaluate(q)));
        sum += std::fabs(w - tree.evaluate(q));
    }
    // beta = 2 with second-order expansions (measured: worst 6e-3, mean 1e-3); the voxelizer only
    // trusts values at least 0.1 away from 1/2.
    CHECK(worst < 1e-2);
    CHECK(sum / samples < 2e-3);
    // Accuracy improves with beta as a second-order expansion should (error ~ beta^-4 or faster).
    const WindingNumberTree fine(m, 4.0);
    double worstFine = 0;
    for (int s = 0; s < 100; ++s) {
        const Vec3 q(d(rng), d(rng), d(rng) * 0.5);
        double w = 0;
        for (auto [a, b, c] : m.triangles)
            w += triangleWindingNumber(m.vertices[a], m.vertices[b], m.vertices[c], q);
        worstFine = std::max(worstFine, std::fabs(w - fine.evaluate(q)));
    }
    CHECK(worstFine < 1e-3);
}

TEST_CASE("a cube voxelizes to the exact voxel count, rotated within discretization tolerance") {
    const BinaryVolume v = voxelizeMesh(cubeMesh(1.0), 40, "cube");
    CHECK(v.grid.dims[0] == 40 + 2 * kVoxelizerMargin);
    CHECK(v.grid.spacing[0] == doctest::Approx(2.0 / 40));
    CHECK(v.countInside() == 40 * 40 * 40);
    checkSolid(v, 0);
    // Voxel centres are mesh coordinates: the centre voxel sits at the cube's centre.
    const auto c = v.grid.voxelCentre(v.grid.dims[0] / 2, v.grid.dims[1] / 2, v.grid.dims[2] / 2);
    CHECK(std::fabs(c.x) <= v.grid.spacing[0]);

    const TriangleMesh r = rotated(cubeMesh(1.0), 0.3, 0.5);
    const BinaryVolume rv = voxelizeMesh(r, 48, "rotated cube");
    CHECK(voxelVolume(rv) == doctest::Approx(8.0).epsilon(0.03));
    checkSolid(rv, 0);
}

TEST_CASE("icosphere: right volume, one solid, unchanged when a small patch is missing") {
    const TriangleMesh m = icosphere(3, 1.0);
    const BinaryVolume v = voxelizeMesh(m, 64, "icosphere");
    CHECK(voxelVolume(v) == doctest::Approx(signedVolume(m)).epsilon(0.02));
    checkSolid(v, 0);

    TriangleMesh holed = m;
    holed.triangles.erase(holed.triangles.begin() + 100);
    const BinaryVolume h1 = voxelizeMesh(holed, 64, "icosphere minus one triangle");
    CHECK(h1.inside == v.inside);

    // Remove the star of a vertex (6 triangles, not coplanar): a bigger, curved hole.
    TriangleMesh star = m;
    const uint32_t centre = star.triangles[500][0];
    std::erase_if(star.triangles, [&](const auto& t) {
        return t[0] == centre || t[1] == centre || t[2] == centre;
    });
    REQUIRE(star.triangles.size() + 6 == m.triangles.size());
    const BinaryVolume h2 = voxelizeMesh(star, 64, "icosphere minus a vertex star");
    // The film spanning the hexagonal hole is flatter than the removed cap, so voxel centres
    // between the two may flip; nowhere else may anything change.
    const Vec3 tip = m.vertices[centre];
    double reach = 0;
    for (const auto& t : m.triangles)
        for (uint32_t q : t)
            if (t[0] == centre || t[1] == centre || t[2] == centre)
                reach = std::max(reach, length(m.vertices[q] - tip));
    size_t diff = 0, far = 0;
    const auto& g = v.grid;
    for (int64_t k = 0; k < g.dims[2]; ++k)
        for (int64_t j = 0; j < g.dims[1]; ++j)
            for (int64_t i = 0; i < g.dims[0]; ++i)
                if (v.at(i, j, k) != h2.at(i, j, k)) {
                    ++diff;
                    far += length(g.voxelCentre(i, j, k) - tip) > reach + g.spacing[0];
                }
    CHECK(diff <= 30);
    CHECK(far == 0);
    checkSolid(h2, 0);
}

TEST_CASE("an inverted mesh gives the same solid") {
    TriangleMesh m = icosphere(2, 1.0);
    const BinaryVolume v = voxelizeMesh(m, 32, "sphere");
    for (auto& t : m.triangles)
        std::swap(t[1], t[2]);
    CHECK(voxelizeMesh(m, 32, "inverted sphere").inside == v.inside);
}

TEST_CASE("a torus keeps its hole") {
    const TriangleMesh m = torusMesh(1.0, 0.4, 64, 32);
    const BinaryVolume v = voxelizeMesh(m, 64, "torus");
    CHECK(voxelVolume(v) == doctest::Approx(signedVolume(m)).epsilon(0.03));
    checkSolid(v, 1);
}

TEST_CASE("open mesh: the hierarchical result equals w >= 1/2 evaluated at every voxel") {
    // A bowl: a sphere with a large cap removed, whose inside is bounded by the soap film.
    TriangleMesh bowl = icosphere(3, 1.0);
    std::erase_if(bowl.triangles, [&](const auto& t) {
        return bowl.vertices[t[0]].z + bowl.vertices[t[1]].z + bowl.vertices[t[2]].z > 3 * 0.55;
    });
    const BinaryVolume v = voxelizeMesh(bowl, 40, "bowl");
    const WindingNumberTree tree(bowl);
    size_t mismatches = 0, inside = 0;
    const auto& g = v.grid;
    for (int64_t k = 0; k < g.dims[2]; ++k)
        for (int64_t j = 0; j < g.dims[1]; ++j)
            for (int64_t i = 0; i < g.dims[0]; ++i) {
                const Vec3 p = g.voxelCentre(i, j, k);
                const double w = tree.evaluate(p);
                const bool ref = std::fabs(w) >= 0.5;
                inside += ref;
                // Voxels whose w is within the tree's accuracy of 1/2 may go either way.
                if (ref != (v.at(i, j, k) != 0) && std::fabs(std::fabs(w) - 0.5) > 2e-3)
                    ++mismatches;
            }
    CHECK(mismatches == 0);
    CHECK(v.countInside() == doctest::Approx(double(inside)).epsilon(0.001));
    checkSolid(v, 0);
}

TEST_CASE("the voxelizer is deterministic across thread counts") {
    TriangleMesh m = torusMesh(1.0, 0.3, 40, 20);
    m.triangles.resize(m.triangles.size() - 30);
    setThreadCount(1);
    const BinaryVolume a = voxelizeMesh(m, 48, "t");
    setThreadCount(2);
    const BinaryVolume b = voxelizeMesh(m, 48, "t");
    setThreadCount(0);
    CHECK(a.inside == b.inside);
}

TEST_CASE("voxelizer bad input") {
    const TriangleMesh cube = cubeMesh(1.0);
    for (int r : {0, -5, 2049, 100000})
        CHECK_THROWS_AS(voxelizeMesh(cube, r, "cube"), InputError);
    try {
        voxelizeMesh(cube, 0, "my.off");
        FAIL("no throw");
    } catch (const InputError& e) {
        CHECK(std::string(e.what()).find("my.off: resolution 0") == 0);
    }
    CHECK_THROWS_AS(voxelizeMesh(TriangleMesh{}, 32, "empty"), InputError);
    TriangleMesh flat = cube;
    for (auto& p : flat.vertices)
        p.z = 0;
    CHECK_THROWS_AS(voxelizeMesh(flat, 32, "flat"), InputError);
    TriangleMesh nan = cube;
    nan.vertices[3].x = std::nan("");
    CHECK_THROWS_AS(voxelizeMesh(nan, 32, "nan"), InputError);
}

TEST_CASE("real open meshes voxelize to one solid (K10_DATA)") {
    const std::string dir = test::dataDir() + "/meshes";
    if (!std::filesystem::exists(dir + "/mushroom.off")) {
        test::reportSkip("K10_DATA meshes not found in " + dir);
        return;
    }
    for (auto [file, res] :
         {std::pair{"mushroom.off", 105}, std::pair{"double-torus-3-holes.off", 128}}) {
        const std::string meshFile = file; // CAPTURE is a lambda: clang 14 takes no binding
        CAPTURE(meshFile);
        const BinaryVolume v = voxelizeMesh(readMesh(dir + "/" + file), res, file);
        CHECK(objectComponents(v) == 1);
        CHECK(backgroundComponents(v) == 1);
        CHECK(emptySlabs(v) == 0);
        CHECK(voxelsNearBorder(v, kVoxelizerMargin) == 0);
        CHECK(v.countInside() > v.grid.voxelCount() / 20);
    }
}

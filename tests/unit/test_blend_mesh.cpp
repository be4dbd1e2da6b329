// Blend surface mesh and revoxelized blend, checked by brute force: every vertex on f = eps (the
// field summed over all balls), every edge in exactly two faces and traversed once each way
// (a consistently oriented closed 2-manifold), outward orientation and normals, the Euler
// characteristic of the object's topology, the same mesh on any thread count; the blend NRRD
// equals f >= eps at every voxel centre.
#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <numeric>

#include "k10/model/blob_kernel.hpp"
#include "k10/preprocess/export/blend_mesh.hpp"
#include "k10/preprocess/export/model_export.hpp"
#include "k10/preprocess/io/synth_shapes.hpp"
#include "k10/preprocess/pyramid/pyramid_builder.hpp"
#include "k10/preprocess/skeleton/topology.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

namespace {

Model buildSynth(const std::string& name, int resolution) {
    const BinaryVolume v = makeSynthShape(name, resolution);
    const Topology topo = bettiNumbers(v);
    Model m = Model::singleLevel(name, v.grid, testshapes::minimalBalls(v));
    PyramidOptions o;
    o.quiet = true;
    buildPyramid(m, v, topo, o);
    return m;
}

double bruteField(const BallSet& b, double k, const Vec3& p) {
    double f = 0;
    for (size_t i = 0; i < b.size(); ++i) {
        const double dx = p.x - b.x[i], dy = p.y - b.y[i], dz = p.z - b.z[i];
        const double R = k * double(b.radius[i]);
        f += blobKernel(dx * dx + dy * dy + dz * dz, R * R, b.strength[i]);
    }
    return f;
}

Vec3 bruteGradient(const BallSet& b, double k, const Vec3& p) {
    const double h = 1e-5;
    return Vec3{bruteField(b, k, p + Vec3{h, 0, 0}) - bruteField(b, k, p - Vec3{h, 0, 0}),
                bruteField(b, k, p + Vec3{0, h, 0}) - bruteField(b, k, p - Vec3{0, h, 0}),
                bruteField(b, k, p + Vec3{0, 0, h}) - bruteField(b, k, p - Vec3{0, 0, h})} /
           (2 * h);
}

struct MeshFacts {
    int64_t euler = 0;
    int components = 0;
    size_t edgesNotInTwoFaces = 0, directedEdgesRepeated = 0;
    double volume = 0;
};

MeshFacts facts(const SurfaceMesh& m) {
    MeshFacts f;
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (const auto& t : m.triangles)
        for (int q = 0; q < 3; ++q)
            ++directed[{t[size_t(q)], t[size_t((q + 1) % 3)]}];
    std::map<std::pair<uint32_t, uint32_t>, int> undirected;
    for (const auto& [e, n] : directed) {
        if (n != 1)
            ++f.directedEdgesRepeated;
        undirected[{std::min(e.first, e.second), std::max(e.first, e.second)}] += n;
    }
    for (const auto& [e, n] : undirected)
        if (n != 2)
            ++f.edgesNotInTwoFaces;
    f.euler = int64_t(m.vertices.size()) - int64_t(undirected.size()) + int64_t(m.triangles.size());
    std::vector<uint32_t> parent(m.vertices.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    };
    for (const auto& t : m.triangles) {
        parent[find(t[0])] = find(t[1]);
        parent[find(t[1])] = find(t[2]);
    }
    std::vector<char> used(m.vertices.size(), 0);
    for (const auto& t : m.triangles)
        for (uint32_t v : t)
            used[v] = 1;
    for (uint32_t v = 0; v < m.vertices.size(); ++v)
        f.components += used[v] && find(v) == v;
    for (const auto& t : m.triangles)
        f.volume += dot(m.vertices[t[0]], cross(m.vertices[t[1]], m.vertices[t[2]])) / 6.0;
    return f;
}

void checkLevelMesh(const Model& m, int level, int64_t euler, int components) {
    INFO(m.source << " level " << level);
    const SurfaceMesh mesh = meshBlendLevel(m, level, {});
    REQUIRE(mesh.triangles.size() > 100);
    REQUIRE(mesh.normals.size() == mesh.vertices.size());
    const BallSet balls = m.levelBalls(level);
    const double k = m.kernel.radiusFactor, eps = m.kernel.threshold;
    // Every vertex on the surface (brute-force field over all balls), every normal the unit
    // outward direction -grad f.
    double worst = 0, worstNormal = 1;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        worst = std::max(worst, std::fabs(bruteField(balls, k, mesh.vertices[v]) - eps));
        const Vec3 g = bruteGradient(balls, k, mesh.vertices[v]);
        CHECK(std::fabs(length(mesh.normals[v]) - 1) < 1e-9);
        if (length(g) > 1e-6)
            worstNormal = std::min(worstNormal, dot(mesh.normals[v], normalize(-g)));
    }
    CHECK(worst < 1e-7);
    CHECK(worstNormal > 0.999);
    // Facets agree with the vertex normals (outward orientation), nearly all of them.
    size_t against = 0;
    for (const auto& t : mesh.triangles) {
        const Vec3 n = cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                             mesh.vertices[t[2]] - mesh.vertices[t[0]]);
        against += dot(n, mesh.normals[t[0]] + mesh.normals[t[1]] + mesh.normals[t[2]]) < 0;
    }
    CHECK(double(against) < 0.002 * double(mesh.triangles.size()));
    const MeshFacts f = facts(mesh);
    CHECK(f.edgesNotInTwoFaces == 0);
    CHECK(f.directedEdgesRepeated == 0);
    CHECK(f.volume > 0);
    CHECK(f.euler == euler);
    CHECK(f.components == components);
}

} // namespace

TEST_CASE("blend mesh: closed oriented 2-manifolds on f = eps with the object's topology") {
    struct Case {
        const char* name;
        int64_t euler;
        int components;
    };
    for (const Case c : {Case{"synth:sphere", 2, 1}, Case{"synth:torus", 0, 1},
                         Case{"synth:genus2", -2, 1}, Case{"synth:hollow", 4, 2}}) {
        const Model m = buildSynth(c.name, 40);
        checkLevelMesh(m, 0, c.euler, c.components);
        checkLevelMesh(m, m.levelCount() - 1, c.euler, c.components);
    }
}

TEST_CASE("blend mesh: the same bytes on any thread count, finer with a smaller step") {
    const Model m = buildSynth("synth:torus", 40);
    setThreadCount(1);
    const SurfaceMesh a = meshBlendLevel(m, 1, {});
    setThreadCount(3);
    const SurfaceMesh b = meshBlendLevel(m, 1, {});
    setThreadCount(0);
    REQUIRE(a.vertices.size() == b.vertices.size());
    REQUIRE(a.triangles == b.triangles);
    bool same = true;
    for (size_t v = 0; v < a.vertices.size(); ++v)
        same = same && a.vertices[v].x == b.vertices[v].x && a.vertices[v].y == b.vertices[v].y &&
               a.vertices[v].z == b.vertices[v].z && a.normals[v].x == b.normals[v].x;
    CHECK(same);
    BlendMeshOptions fine;
    fine.step = 0.5 * m.grid.spacing[0];
    const SurfaceMesh c = meshBlendLevel(m, 1, fine);
    CHECK(c.triangles.size() > 3 * a.triangles.size());
    CHECK(facts(c).euler == 0);
    // The area converges: the fine and the default mesh agree within 2 %.
    CHECK(std::fabs(c.area() / a.area() - 1) < 0.02);
}

TEST_CASE("blend mesh: a step that does not fit in the memory allowed is refused") {
    const Model m = buildSynth("synth:sphere", 24);
    BlendMeshOptions o;
    o.step = 1e-4;
    CHECK_THROWS_AS(meshBlendLevel(m, 0, o), InputError);
    o.step = 0.05;
    o.maxBytes = size_t(64) << 20;
    CHECK_THROWS_AS(meshBlendLevel(m, 0, o), InputError);
    o.step = -1;
    CHECK_THROWS_AS(meshBlendLevel(m, 0, o), InputError);
}

TEST_CASE("revoxelized blend: f >= eps at every voxel centre, unlike the union") {
    const Model m = buildSynth("synth:genus2", 32);
    const int level = m.levelCount() / 2;
    const BinaryVolume v = revoxelizeBlend(m, level);
    const BallSet balls = m.levelBalls(level);
    const auto& g = m.grid;
    size_t mismatches = 0, inside = 0;
    for (int64_t k = 0; k < g.dims[2]; ++k)
        for (int64_t j = 0; j < g.dims[1]; ++j)
            for (int64_t i = 0; i < g.dims[0]; ++i) {
                const bool in = bruteField(balls, m.kernel.radiusFactor, g.voxelCentre(i, j, k)) >=
                                m.kernel.threshold;
                mismatches += in != (v.at(i, j, k) != 0);
                inside += in;
            }
    CHECK(mismatches == 0);
    CHECK(inside > 1000);
    const BinaryVolume u = rasterizeBallUnion(g, balls);
    CHECK(countMismatches(u, v) > 0);
}

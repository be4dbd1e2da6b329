// Per-level blend kernels (issue 14 item 2): the optional Level.kernel round-trips, is covered by
// the hash only when present (older files keep their hash), drives Model::levelKernel and the
// geomorph's kernel; the strength fit puts the field on the reference surface; the per-level fit
// of a build keeps every level's topology.
#include <doctest/doctest.h>

#include <cmath>
#include <unistd.h>

#include "k10/model/level_morph.hpp"
#include "k10/model/model_hash.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/preprocess/export/blend_field.hpp"
#include "k10/preprocess/export/model_export.hpp"
#include "k10/preprocess/pipeline/build_pipeline.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"
#include "k10/preprocess/pyramid/strength_fit.hpp"
#include "k10/preprocess/skeleton/topology.hpp"
#include "k10/util/input_error.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

namespace {

Model twoLevels() {
    GridGeometry g;
    g.dims = {8, 8, 8};
    BallSet b;
    b.push(2, 2, 2, 1.5f);
    b.push(4, 2, 2, 1.0f);
    Model m = Model::singleLevel("synth:test", g, b);
    m.kernel = {1.05, 0.05, true};
    m.removedAtLevel = {2, 1};
    m.parent = {0, 0};
    m.levels.resize(2);
    m.levels[1].stats.primitives = 1;
    return m;
}

std::string tmpPath(const char* name) {
    return "/tmp/k10_test_" + std::to_string(getpid()) + name;
}

} // namespace

TEST_CASE("level kernel: optional, stored, hashed only when present") {
    Model m = twoLevels();
    const std::string shared = computeContentHash(m);
    CHECK(m.levelKernel(0).radiusFactor == 1.05);
    CHECK(m.levelKernel(1).threshold == 0.05);
    m.levels[1].kernel = {1.2, 0.1};
    CHECK(m.levelKernel(1).radiusFactor == 1.2);
    CHECK(m.levelKernel(1).threshold == 0.1);
    CHECK(m.levelKernel(0).radiusFactor == 1.05); // level 0 still uses the model's
    CHECK(computeContentHash(m) != shared);
    const std::string path = tmpPath("_level_kernel.k10");
    writeModel(m, path);
    const Model r = readModel(path);
    CHECK(r.levels[0].kernel.empty());
    REQUIRE(r.levels[1].kernel.size() == 2);
    CHECK(r.levels[1].kernel[0] == 1.2);
    CHECK(r.levels[1].kernel[1] == 0.1);
    CHECK(r.contentHash == m.contentHash);
    // A level's own strengths replace its balls' strengths for that level only.
    const std::string withKernel = m.contentHash;
    m.levels[0].strengths = {0.5f, 2.0f};
    CHECK(computeContentHash(m) != withKernel);
    writeModel(m, path);
    const Model rs = readModel(path);
    CHECK(rs.levelBalls(0).strength == std::vector<float>{0.5f, 2.0f});
    CHECK(rs.levelBalls(1).strength == std::vector<float>{1.0f});
    m.levels[0].strengths = {0.5f}; // not one per ball of the level
    writeModel(m, path);
    CHECK_THROWS_AS(readModel(path), InputError);
    m.levels[0].strengths.clear();
    // A level kernel that is not finite and positive is refused on reading.
    m.levels[1].kernel = {1.2, -0.1};
    writeModel(m, path);
    CHECK_THROWS_AS(readModel(path), InputError);
    std::remove(path.c_str());
}

TEST_CASE("level kernel: files without one keep their hash") {
    // The BLAKE2b hash the code before per-level kernels gave this fixture (a model without
    // level kernels hashes the same bytes as before).
    const Model m =
        readModel(std::string(K10_SOURCE_DIR) + "/tests/unit/data/legacy_xxh3_sphere.k10");
    for (const Level& l : m.levels)
        CHECK(l.kernel.empty());
    CHECK(m.contentHash == "b538d438717bbe44640ef9723ef54c6d1aab791c2a02692a9756e5699d98bf29");
}

TEST_CASE("level kernel: the geomorph's kernel moves linearly between levels") {
    Model m = twoLevels();
    m.levels[1].kernel = {1.25, 0.15};
    CHECK(morphKernel(m, 0.0).radiusFactor == 1.05);
    CHECK(morphKernel(m, 1.0).radiusFactor == 1.25);
    CHECK(morphKernel(m, 1.0).threshold == 0.15);
    CHECK(morphKernel(m, 0.5).radiusFactor == doctest::Approx(1.15));
    CHECK(morphKernel(m, 0.5).threshold == doctest::Approx(0.10));
    CHECK_THROWS_AS(morphKernel(m, 1.5), InputError);
}

TEST_CASE("strength fit: the wide blend's field sits on the reference surface") {
    // The minimal balls of a voxel torus: with unit strengths and a wide kernel the overlaps
    // swell the surface; fitted strengths bring the field back to eps on the reference.
    const BinaryVolume obj = testshapes::torus();
    const BallSet balls = testshapes::minimalBalls(obj);
    REQUIRE(balls.size() > 20);
    const ReferenceSurface reference = ReferenceSurface::fromVolume(obj);
    const SurfacePoints points = surfacePointsOf(reference, 20000);
    REQUIRE(points.p.size() > 100);
    const double k = 1.25, eps = std::pow(1 - 1 / (k * k), 2);
    auto meanError = [&](const BallSet& b) {
        const BlendField field(b, k, eps);
        double sum = 0;
        for (const Vec3& p : points.p)
            sum += std::fabs(field.value(p) - eps);
        return sum / double(points.p.size());
    };
    const BallSet fitted = fitStrengths(balls, k, eps, points);
    const double before = meanError(balls), after = meanError(fitted);
    MESSAGE("mean |f - eps| on the reference: unit strengths " << before << ", fitted " << after);
    CHECK(after < 0.5 * before);
    for (float s : fitted.strength) {
        CHECK(s >= StrengthFitOptions{}.minStrength);
        CHECK(s <= StrengthFitOptions{}.maxStrength);
    }
    // The same bytes on one thread and on several.
    CHECK(fitStrengths(balls, k, eps, points).strength == fitted.strength);
}

TEST_CASE("level kernels of a build keep every level's topology") {
    BuildRequest request;
    request.input = "synth:torus";
    request.inputOptions.resolution = 40;
    request.showProgress = false;
    request.pyramid.quiet = true;
    request.pyramid.levelKernels = true;
    const BuildOutcome out = buildModel(request);
    const Model& m = out.model;
    int own = 0;
    for (int l = 0; l < m.levelCount(); ++l) {
        own += !m.levels[size_t(l)].kernel.empty();
        const Topology t = bettiNumbers(revoxelizeBlend(m, l));
        CHECK(t.b0 == out.topology.b0);
        CHECK(t.b1 == out.topology.b1);
        CHECK(m.levels[size_t(l)].stats.b1 == out.topology.b1);
    }
    MESSAGE(own << " of " << m.levelCount() << " levels have their own kernel");
    CHECK(own > 0);
    request.pyramid.levelKernels = false;
    const BuildOutcome shared = buildModel(request);
    for (const Level& l : shared.model.levels)
        CHECK(l.kernel.empty());
}

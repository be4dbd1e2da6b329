#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "k10/model/level_morph.hpp"
#include "k10/render/frame_renderer.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/util/input_error.hpp"
#include "test_models.hpp"

using namespace k10;

namespace {

// Three balls: ball 2 is removed at level 1 onto ball 0, ball 1 is relaxed at level 1.
Model threeBalls() {
    BallSet b;
    b.push(0, 0, 0, 2, 1);
    b.push(5, 0, 0, 1, 1);
    b.push(0, 3, 0, 1, 0.5f);
    GridGeometry g;
    g.dims = {20, 20, 20};
    Model m = Model::singleLevel("three", g, b);
    m.removedAtLevel = {2, 2, 1};
    m.parent = {0, 1, 0};
    m.levels.resize(2);
    m.levels[1].changed.push_back({1, 6, 1, 0, 1.5f, 0.8f});
    return m;
}

// randomBallsModel with a pyramid: each level removes a third of the survivors onto a random
// ball that outlives them, and relaxes a few survivors (moves and resizes them a little).
Model randomPyramid(int levels, uint32_t seed) {
    Model m = test::randomBallsModel(300, seed);
    std::mt19937 rng(seed);
    const size_t n = m.balls.size();
    m.levels.resize(size_t(levels));
    m.removedAtLevel.assign(n, uint16_t(levels));
    std::vector<uint32_t> alive(n);
    for (size_t i = 0; i < n; ++i)
        alive[i] = uint32_t(i);
    std::uniform_real_distribution<float> jitter(-0.5f, 0.5f);
    for (int l = 1; l < levels; ++l) {
        std::shuffle(alive.begin(), alive.end(), rng);
        const size_t removed = alive.size() / 3, kept = alive.size() - removed;
        for (size_t k = kept; k < alive.size(); ++k) {
            m.removedAtLevel[alive[k]] = uint16_t(l);
            m.parent[alive[k]] = alive[rng() % kept];
        }
        alive.resize(kept);
        for (size_t k = 0; k < kept / 5; ++k) {
            const uint32_t i = alive[k];
            m.levels[size_t(l)].changed.push_back({i, m.balls.x[i] + jitter(rng),
                                                   m.balls.y[i] + jitter(rng), m.balls.z[i],
                                                   m.balls.radius[i] * 1.1f, 1.0f + jitter(rng)});
        }
    }
    return m;
}

bool sameBalls(const BallSet& a, const BallSet& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.radius == b.radius &&
           a.strength == b.strength;
}

Pixels renderMask(const BallSet& balls, const Model& m, RenderMode mode, int level) {
    FrameSettings s;
    s.width = s.height = 96;
    s.mode = mode;
    s.mask = true;
    return renderFrame(*prepareBalls(balls, m.kernel, m.grid, level), s);
}

double differingShare(const Pixels& a, const Pixels& b) {
    size_t d = 0;
    for (size_t i = 0; i < a.size(); i += 3)
        d += (a[i] >= 128) != (b[i] >= 128);
    return double(d) / double(a.size() / 3);
}

} // namespace

TEST_CASE("morph: stored levels are exactly Model::levelBalls") {
    const Model m = randomPyramid(4, 7);
    for (int l = 0; l < m.levelCount(); ++l)
        CHECK(sameBalls(morphBalls(m, double(l)), m.levelBalls(l)));
}

TEST_CASE("morph: removed balls fade into their parent, relaxed balls move") {
    const Model m = threeBalls();
    const BallSet h = morphBalls(m, 0.25);
    REQUIRE(h.size() == 3);
    // Ball 0 is unchanged between the levels.
    CHECK(h.x[0] == 0.0f);
    CHECK(h.radius[0] == 2.0f);
    CHECK(h.strength[0] == 1.0f);
    // Ball 1 moves a quarter of the way to its relaxed values.
    CHECK(h.x[1] == doctest::Approx(5.25));
    CHECK(h.y[1] == doctest::Approx(0.25));
    CHECK(h.radius[1] == doctest::Approx(1.125));
    CHECK(h.strength[1] == doctest::Approx(0.95));
    // Ball 2 moves towards ball 0, grows to its radius and loses a quarter of its strength.
    CHECK(h.x[2] == 0.0f);
    CHECK(h.y[2] == doctest::Approx(2.25));
    CHECK(h.radius[2] == doctest::Approx(1.25));
    CHECK(h.strength[2] == doctest::Approx(0.375));
    // Just below level 1: the removed ball sits in its parent with (almost) no weight.
    const BallSet e = morphBalls(m, std::nextafter(1.0, 0.0));
    CHECK(e.y[2] == doctest::Approx(0.0));
    CHECK(e.strength[2] < 1e-6f);
    CHECK(morphBalls(m, 1.0).size() == 2);
}

TEST_CASE("morph: a level outside [0, L] is an input error") {
    const Model m = threeBalls();
    CHECK(levelProblem(m, 0.0).empty());
    CHECK(levelProblem(m, 1.0).empty());
    CHECK(levelProblem(m, 0.5).empty());
    CHECK_FALSE(levelProblem(m, -0.01).empty());
    CHECK_FALSE(levelProblem(m, 1.01).empty());
    CHECK_FALSE(levelProblem(m, std::nan("")).empty());
    CHECK_THROWS_AS(morphBalls(m, 2.0), InputError);
}

TEST_CASE("morph: integer levels render today's bytes, the image is continuous in t") {
    const Model m = randomPyramid(4, 11);
    for (RenderMode mode : {RenderMode::Blend, RenderMode::Union}) {
        for (int l = 0; l < m.levelCount(); ++l) {
            FrameSettings s;
            s.width = s.height = 96;
            s.mode = mode;
            CHECK(renderFrame(*prepareLevel(m, l), s) ==
                  renderFrame(*prepareBalls(morphBalls(m, double(l)), m.kernel, m.grid, l), s));
        }
        // Either side of a stored level the silhouette is (nearly) that level's.
        const Pixels at1 = renderMask(m.levelBalls(1), m, mode, 1);
        CHECK(differingShare(at1, renderMask(morphBalls(m, 1.0 + 1e-6), m, mode, 1)) < 0.002);
        CHECK(differingShare(at1, renderMask(morphBalls(m, 1.0 - 1e-6), m, mode, 0)) < 0.002);
        // Smaller steps change fewer pixels.
        const Pixels base = renderMask(morphBalls(m, 1.3), m, mode, 1);
        const double big = differingShare(base, renderMask(morphBalls(m, 1.7), m, mode, 1));
        const double small = differingShare(base, renderMask(morphBalls(m, 1.35), m, mode, 1));
        CHECK(big > 0);
        CHECK(small <= big);
    }
}

// Model values are checked on load (regression: NaN, negative and 1e30 radii were accepted and
// rendered; all radii 1e30 took 5 s a frame). Each bad model is written with a correct hash, so
// only the value checks can refuse it.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <unistd.h>

#include "k10/model/model_reader.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {

Model threeBalls() {
    GridGeometry g;
    g.dims = {10, 10, 10};
    g.spacing = {1, 1, 1};
    BallSet b;
    b.push(3, 3, 3, 2.0f);
    b.push(5, 5, 5, 2.5f);
    b.push(7, 7, 7, 1.5f);
    Model m = Model::singleLevel("synth:test", g, b);
    // Ball 2 is removed at level 1 and maps to ball 1.
    m.levels.resize(2);
    m.removedAtLevel = {2, 2, 1};
    m.parent = {0, 1, 1};
    m.levels[1].edgeA = {0};
    m.levels[1].edgeB = {1};
    m.levels[0].edgeA = {0, 1};
    m.levels[0].edgeB = {1, 2};
    return m;
}

// Writes the changed model (hash computed by writeModel) and reads it back.
void readChanged(const std::function<void(Model&)>& change) {
    Model m = threeBalls();
    change(m);
    const std::string path = "/tmp/k10_validation_" + std::to_string(getpid()) + ".k10";
    writeModel(m, path);
    struct Remove {
        std::string p;
        ~Remove() { std::remove(p.c_str()); }
    } remove{path};
    readModel(path);
}

} // namespace

TEST_CASE("a valid model passes the value checks") {
    CHECK_NOTHROW(readChanged([](Model&) {}));
}

TEST_CASE("models with bad values are refused on load") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.balls.radius[1] = nan; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.balls.radius[1] = -1; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.balls.radius[1] = 0; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.balls.radius.assign(3, 1e30f); }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.balls.x[0] = inf; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.balls.z[2] = 1e20f; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.balls.strength[0] = nan; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.kernel.threshold = -0.5; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.kernel.radiusFactor = nan; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.grid.spacing[1] = 0; }), InputError);
    CHECK_THROWS_AS(readChanged([&](Model& m) { m.grid.origin[2] = double(inf); }), InputError);
    // A parent that does not outlive its ball (here: a cycle between two removed balls).
    CHECK_THROWS_AS(readChanged([&](Model& m) {
                        m.removedAtLevel = {2, 1, 1};
                        m.parent = {0, 2, 1};
                        m.levels[1].edgeA.clear();
                        m.levels[1].edgeB.clear();
                    }),
                    InputError);
    // A relaxed value of a level is checked like the ball itself.
    CHECK_THROWS_AS(readChanged([&](Model& m) {
                        m.levels[1].changed.push_back({1, 5, 5, 5, nan, 1});
                    }),
                    InputError);
}

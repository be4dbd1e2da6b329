#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "k10/preprocess/io/synth_shapes.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "volume_topology_counts.hpp"

using namespace k10;
using namespace k10::testing;

namespace {

struct Expected {
    const char* name;
    int b1, b2;
    double (*volume)(double n); // analytic volume in voxels for resolution n
};

double lensArea(double r, double dist) { // intersection of two disks of radius r
    return 2 * r * r * std::acos(dist / (2 * r)) - 0.5 * dist * std::sqrt(4 * r * r - dist * dist);
}

const Expected kShapes[] = {
    {"sphere", 0, 0, [](double n) { return 4.0 / 3 * std::numbers::pi * std::pow(n / 2, 3); }},
    {"torus", 1, 0,
     [](double n) {
         return 2 * std::numbers::pi * std::numbers::pi * (0.375 * n) * std::pow(0.125 * n, 2);
     }},
    {"genus2", 2, 0,
     [](double n) {
         const double ro = 0.3 * n, s = 0.2 * n, ri = 0.14 * n, t = 0.12 * n;
         const double outline = 2 * std::numbers::pi * ro * ro - lensArea(ro, 2 * s);
         return (outline - 2 * std::numbers::pi * ri * ri) * 2 * t;
     }},
    {"hollow", 0, 1,
     [](double n) {
         return 4.0 / 3 * std::numbers::pi * (std::pow(n / 2, 3) - std::pow(n / 4, 3));
     }},
    // Tube of radius 0.4 around a trefoil of length 28.826 (curve units), scaled so the tube's
    // longest side (5.4716 + 0.8) spans n voxels.
    {"tube-knot", 1, 0,
     [](double n) {
         const double scale = n / (2 * 2.735814 + 0.8);
         return std::numbers::pi * std::pow(0.4 * scale, 2) * 28.826264 * scale;
     }},
};

} // namespace

TEST_CASE("synth names") {
    CHECK(isSynthName("synth:sphere"));
    CHECK_FALSE(isSynthName("sphere.off"));
    CHECK(synthShapeNames().size() == 5);
}

TEST_CASE("synth shapes have the expected topology and volume") {
    for (const Expected& e : kShapes) {
        for (int n : {32, 64}) {
            CAPTURE(e.name);
            CAPTURE(n);
            const BinaryVolume v = makeSynthShape(std::string("synth:") + e.name, n);
            CHECK(v.grid.spacing[0] == 1.0);
            const Betti b = betti(v);
            CHECK(b.b0 == 1);
            CHECK(b.b1 == e.b1);
            CHECK(b.b2 == e.b2);
            CHECK(backgroundComponents(v) == 1 + e.b2);
            CHECK(voxelsNearBorder(v, 2) == 0);
            const double tol = n >= 64 ? 0.05 : 0.1;
            CHECK(double(v.countInside()) == doctest::Approx(e.volume(n)).epsilon(tol));
            // `n` voxels along the longest side (+1 centre, + margins).
            const int64_t longest = std::max({v.grid.dims[0], v.grid.dims[1], v.grid.dims[2]});
            CHECK(longest >= n + 1);
            CHECK(longest <= n + 6);
        }
    }
}

TEST_CASE("synth shapes keep their topology from small to large resolutions") {
    for (const Expected& e : kShapes) {
        for (int n : {24, 128}) {
            if (n == 24 && std::string(e.name) == "tube-knot")
                continue; // sensible from 32 on
            CAPTURE(e.name);
            CAPTURE(n);
            const Betti b = betti(makeSynthShape(std::string("synth:") + e.name, n));
            CHECK(b.b0 == 1);
            CHECK(b.b1 == e.b1);
            CHECK(b.b2 == e.b2);
        }
    }
    const BinaryVolume big = makeSynthShape("synth:sphere", 512);
    CHECK(double(big.countInside()) == doctest::Approx(kShapes[0].volume(512)).epsilon(0.01));
}

TEST_CASE("synth shapes are deterministic across thread counts") {
    setThreadCount(1);
    const BinaryVolume a = makeSynthShape("synth:tube-knot", 48);
    setThreadCount(2);
    const BinaryVolume b = makeSynthShape("synth:tube-knot", 48);
    setThreadCount(0);
    CHECK(a.inside == b.inside);
}

TEST_CASE("synth bad input") {
    try {
        makeSynthShape("synth:cube", 32);
        FAIL("no throw");
    } catch (const InputError& e) {
        const std::string m = e.what();
        CHECK(m.rfind("synth:cube: ", 0) == 0);
        for (const auto& n : synthShapeNames())
            CHECK(m.find("synth:" + n) != std::string::npos);
    }
    for (int r : {0, -1, kSynthMinResolution - 1, 2049})
        CHECK_THROWS_AS(makeSynthShape("synth:sphere", r), InputError);
}

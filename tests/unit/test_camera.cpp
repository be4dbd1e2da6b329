#include <doctest/doctest.h>

#include <cmath>

#include "k10/util/input_error.hpp"
#include "k10/view/camera.hpp"
#include "k10/view/view_parse.hpp"

using namespace k10;

namespace {
GridGeometry unitGrid() {
    GridGeometry g;
    g.dims = {10, 20, 30};
    g.spacing = {1, 1, 1};
    g.origin = {0.5, 0.5, 0.5}; // bounds [0,10] x [0,20] x [0,30]
    return g;
}
// Pixel coordinates (continuous) where world point p projects.
void project(const Camera& c, const Vec3& p, double& px, double& py) {
    const Vec3 v = p - c.eye;
    const double z = dot(v, c.forward);
    const double sx = dot(v, c.right) / z, sy = dot(v, c.up) / z;
    px = (sx / (c.tanHalfV * c.aspect) + 1.0) * 0.5 * c.width;
    py = (1.0 - sy / c.tanHalfV) * 0.5 * c.height;
}
} // namespace

TEST_CASE("camera orbits the bounding-box centre at DIST bounding-sphere radii") {
    const GridGeometry g = unitGrid();
    const Camera c = makeCamera(g, ViewSpec{0, 0, 2}, 64, 32);
    const double radius = 0.5 * std::sqrt(10.0 * 10 + 20 * 20 + 30 * 30);
    CHECK(c.sceneRadius == doctest::Approx(radius));
    CHECK(c.target.x == doctest::Approx(5));
    CHECK(c.target.y == doctest::Approx(10));
    CHECK(c.target.z == doctest::Approx(15));
    CHECK(c.eye.x == doctest::Approx(5 + 2 * radius));
    CHECK(c.eye.y == doctest::Approx(10));
    CHECK(c.eye.z == doctest::Approx(15));
    // Azimuth 90 puts the eye on +y, elevation 90- close to the top.
    const Camera c2 = makeCamera(g, ViewSpec{90, 0, 1}, 64, 64);
    CHECK(c2.eye.y == doctest::Approx(10 + radius));
    CHECK(c2.eye.x == doctest::Approx(5));
    const Camera c3 = makeCamera(g, ViewSpec{0, 60, 1}, 64, 64);
    CHECK(c3.eye.z == doctest::Approx(15 + radius * std::sin(60 * M_PI / 180)));
}

TEST_CASE("pan moves the orbit centre along the image's right and up axes") {
    const GridGeometry g = unitGrid();
    const Camera c = makeCamera(g, ViewSpec{30, 20, 2}, 64, 64);
    const Camera p = makeCamera(g, ViewSpec{30, 20, 2, 0.5, -0.25}, 64, 64);
    const Vec3 shift = p.target - c.target;
    CHECK(dot(shift, c.right) == doctest::Approx(0.5 * c.sceneRadius));
    CHECK(dot(shift, c.up) == doctest::Approx(-0.25 * c.sceneRadius));
    CHECK(dot(shift, c.forward) == doctest::Approx(0.0).epsilon(1e-9));
    CHECK(length((p.eye - p.target) - (c.eye - c.target)) == doctest::Approx(0.0));
    CHECK(dot(p.forward, c.forward) == doctest::Approx(1.0));
    CHECK_THROWS_AS(makeCamera(g, ViewSpec{30, 20, 2, 11, 0}, 64, 64), InputError);
    CHECK_THROWS_AS(makeCamera(g, ViewSpec{30, 20, 2, 0, NAN}, 64, 64), InputError);
}

TEST_CASE("image orientation: z is up, row 0 at the top, not mirrored") {
    const GridGeometry g = unitGrid();
    // From +x looking at -x with z up, +y is on the right of the image (right-handed world).
    const Camera c = makeCamera(g, ViewSpec{0, 0, 3}, 100, 80);
    double px, py;
    project(c, c.target + Vec3{0, 1, 0}, px, py);
    CHECK(px > 50);
    CHECK(py == doctest::Approx(40));
    project(c, c.target + Vec3{0, 0, 1}, px, py);
    CHECK(py < 40);
    CHECK(px == doctest::Approx(50));
    // The centre pixel ray points at the target; corner rays span the vertical FOV.
    const Camera sq = makeCamera(g, ViewSpec{37, 21, 2}, 2, 2);
    const Vec3 mean = normalize(sq.rayDirection(0, 0) + sq.rayDirection(1, 1));
    CHECK(dot(mean, sq.forward) == doctest::Approx(1.0));
    CHECK(dot(sq.rayDirection(0, 0), sq.up) > 0);
    CHECK(dot(sq.rayDirection(0, 0), sq.right) < 0);
}

TEST_CASE("vertical field of view is fixed and horizontal follows the aspect ratio") {
    const GridGeometry g = unitGrid();
    const Camera c = makeCamera(g, ViewSpec{10, 10, 3}, 200, 100);
    CHECK(2 * std::atan(c.tanHalfV) * 180 / M_PI == doctest::Approx(kVerticalFovDeg));
    CHECK(std::tan(c.horizontalFovDeg() * M_PI / 360) ==
          doctest::Approx(2 * std::tan(kVerticalFovDeg * M_PI / 360)));
    // A point at the top edge of the vertical FOV projects onto row 0's top boundary.
    const Vec3 edge = c.eye + (c.forward + c.up * c.tanHalfV) * 10.0;
    double px, py;
    project(c, edge, px, py);
    CHECK(py == doctest::Approx(0).epsilon(1e-9));
}

TEST_CASE("views parse with or without a pan") {
    const ViewSpec v = parseView("10,20,3");
    CHECK(v.panX == 0);
    CHECK(v.panY == 0);
    const ViewSpec p = parseView("10,20,3,0.5,-1.25");
    CHECK(p.distance == 3);
    CHECK(p.panX == 0.5);
    CHECK(p.panY == -1.25);
}

TEST_CASE("bad views and sizes are input errors") {
    CHECK_THROWS_AS(parseView("1,2,3,4"), InputError);
    CHECK_THROWS_AS(parseView("1,2,3,4,x"), InputError);
    CHECK_THROWS_AS(parseView("1,2,3,40,0"), InputError);
    CHECK_THROWS_AS(parseView("1,2"), InputError);
    CHECK_THROWS_AS(parseView("a,b,c"), InputError);
    CHECK_THROWS_AS(parseView("0,90,3"), InputError);
    CHECK_THROWS_AS(parseView("0,0,0"), InputError);
    CHECK_THROWS_AS(parseView("0,0,-1"), InputError);
    CHECK_THROWS_AS(parseView("0,0,nan"), InputError);
    const ViewSpec v = parseView("30,-20,2.5");
    CHECK(v.azimuthDeg == 30);
    CHECK(v.elevationDeg == -20);
    CHECK(v.distance == 2.5);
    int w = 0, h = 0;
    CHECK_THROWS_AS(parseSize("0x10", w, h), InputError);
    CHECK_THROWS_AS(parseSize("10", w, h), InputError);
    CHECK_THROWS_AS(parseSize("10x2.5", w, h), InputError);
    parseSize("640x480", w, h);
    CHECK(w == 640);
    CHECK(h == 480);
    CHECK_THROWS_AS(makeCamera(unitGrid(), ViewSpec{}, 0, 10), InputError);
}

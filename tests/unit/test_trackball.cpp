// The display's arcball (k10/trackball.hpp) mapped onto the z-up orbit camera.
#include <doctest/doctest.h>

#include <cmath>

#include "k10/display/trackball.hpp"
#include "k10/view/camera.hpp"

using namespace k10;

TEST_CASE("arcball points lie on the unit sphere and continuous at the rim") {
    for (double x = -2; x <= 2; x += 0.25)
        for (double y = -2; y <= 2; y += 0.25)
            CHECK(length(arcballPoint(x, y)) == doctest::Approx(1));
    Vec3 c = arcballPoint(0, 0);
    CHECK(c.z == doctest::Approx(1));
    double r = std::sqrt(0.5);
    Vec3 in = arcballPoint(r - 1e-9, 0), out = arcballPoint(r + 1e-9, 0);
    CHECK(length(in - out) < 1e-6);
}

TEST_CASE("quatBetween carries one vector onto the other") {
    Vec3 a = normalize(Vec3{1, 2, 3}), b = normalize(Vec3{-2, 0.5, 1});
    Vec3 r = rotate(quatBetween(a, b), a);
    CHECK(r.x == doctest::Approx(b.x));
    CHECK(r.y == doctest::Approx(b.y));
    CHECK(r.z == doctest::Approx(b.z));
    Vec3 back = rotate(quatBetween(a, -a), a); // opposite vectors
    CHECK(back.x == doctest::Approx(-a.x));
    CHECK(back.z == doctest::Approx(-a.z));
}

TEST_CASE("eye direction and view convert both ways") {
    ViewSpec v{123, -40, 2.5};
    ViewSpec w = viewFromEyeDirection(eyeDirection(v), 2.5);
    CHECK(w.azimuthDeg == doctest::Approx(123));
    CHECK(w.elevationDeg == doctest::Approx(-40));
    CHECK(w.distance == 2.5);
}

TEST_CASE("horizontal drags turn the azimuth and vertical drags the elevation") {
    Trackball tb(ViewSpec{30, 0, 3});
    tb.rotate(256, 256, 306, 256, 512, 512); // drag right: the object turns right
    CHECK(tb.view().elevationDeg == doctest::Approx(0).epsilon(1e-9));
    CHECK(tb.view().azimuthDeg < 30); // so the eye moves the other way round
    double az = tb.view().azimuthDeg;
    tb.rotate(306, 256, 256, 256, 512, 512); // and back
    CHECK(tb.view().azimuthDeg == doctest::Approx(30));
    (void)az;
    Trackball up(ViewSpec{30, 0, 3});
    up.rotate(256, 256, 256, 206, 512, 512); // drag up: the front tips up, the eye goes down
    CHECK(up.view().elevationDeg < 0);
    CHECK(up.view().azimuthDeg == doctest::Approx(30));
}

TEST_CASE("elevation stays off the poles and zoom is clamped and reset restores home") {
    Trackball tb(ViewSpec{0, 80, 3});
    for (int i = 0; i < 20; ++i)
        tb.rotate(256, 100, 256, 400, 512, 512);
    CHECK(std::fabs(tb.view().elevationDeg) <= Trackball::kMaxElevationDeg + 1e-9);
    for (int i = 0; i < 200; ++i)
        tb.zoom(1);
    CHECK(tb.view().distance == doctest::Approx(Trackball::kMinDistance));
    for (int i = 0; i < 200; ++i)
        tb.zoom(-1);
    CHECK(tb.view().distance == doctest::Approx(Trackball::kMaxDistance));
    tb.pan(100, 50, 512, 512);
    // Dragging right and down slides the orbit centre left and up, so the object follows.
    CHECK(tb.view().panX < 0);
    CHECK(tb.view().panY > 0);
    tb.rotate(256, 256, 300, 256, 512, 512); // turning keeps the pan
    CHECK(tb.view().panX < 0);
    tb.reset();
    CHECK(tb.view().azimuthDeg == 0);
    CHECK(tb.view().elevationDeg == 80);
    CHECK(tb.view().distance == 3);
    CHECK(tb.view().panX == 0);
    CHECK(tb.view().panY == 0);
}

TEST_CASE("pan keeps the point under the cursor at the orbit centre's depth") {
    GridGeometry g;
    g.dims = {11, 21, 31};
    Trackball tb(ViewSpec{30, 20, 3});
    const Camera before = makeCamera(g, tb.view(), 400, 300);
    tb.pan(40, -30, 400, 300); // 40 px right, 30 px up
    const Camera after = makeCamera(g, tb.view(), 400, 300);
    // The old centre now projects 40 px right and 30 px up of the image centre.
    const Vec3 v = before.target - after.eye;
    const double z = dot(v, after.forward);
    const double px = (dot(v, after.right) / z / (after.tanHalfV * after.aspect) + 1) * 200;
    const double py = (1 - dot(v, after.up) / z / after.tanHalfV) * 150;
    CHECK(px == doctest::Approx(200 + 40));
    CHECK(py == doctest::Approx(150 - 30));
    // Same orientation: only the centre moved.
    CHECK(dot(before.forward, after.forward) == doctest::Approx(1.0));
}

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

TEST_CASE("the up axis: every convention is a right-handed frame whose e3 is the image's up") {
    const GridGeometry g = unitGrid();
    const struct {
        UpAxis up;
        Vec3 sky;
    } cases[] = {{UpAxis::Z, {0, 0, 1}},     {UpAxis::Y, {0, 1, 0}},
                 {UpAxis::X, {1, 0, 0}},     {UpAxis::NegZ, {0, 0, -1}},
                 {UpAxis::NegY, {0, -1, 0}}, {UpAxis::NegX, {-1, 0, 0}}};
    for (const auto& tc : cases) {
        CAPTURE(upAxisName(tc.up));
        const Vec3 e1 = orbitToWorld(tc.up, {1, 0, 0}), e2 = orbitToWorld(tc.up, {0, 1, 0});
        const Vec3 e3 = orbitToWorld(tc.up, {0, 0, 1});
        CHECK(length(e3 - tc.sky) == 0);
        CHECK(length(cross(e1, e2) - e3) == 0); // right-handed: no mirrored pictures
        const Vec3 w{0.3, -0.7, 0.2};
        CHECK(length(worldToOrbit(tc.up, orbitToWorld(tc.up, w)) - w) == 0);
        ViewSpec v{30, 20, 3};
        v.up = tc.up;
        const Camera c = makeCamera(g, v, 64, 64);
        // The sky projects upwards on the image (elevation < 90), and the camera frame is
        // orthonormal.
        CHECK(dot(c.up, tc.sky) > 0.9);
        CHECK(dot(c.right, tc.sky) == doctest::Approx(0.0).epsilon(1e-12));
        CHECK(dot(c.forward, c.right) == doctest::Approx(0.0).epsilon(1e-12));
    }
    // z up is exactly the frame it always was (same bytes for every existing view).
    ViewSpec z{30, 20, 3};
    const Camera c = makeCamera(g, z, 64, 64);
    const double az = 30 * M_PI / 180, el = 20 * M_PI / 180;
    CHECK(c.forward.x == -(std::cos(el) * std::cos(az)));
    CHECK(c.forward.z == -std::sin(el));
}

TEST_CASE("roll turns the image about the line of sight") {
    const GridGeometry g = unitGrid();
    ViewSpec v{30, 20, 3};
    const Camera c0 = makeCamera(g, v, 64, 64);
    v.rollDeg = 90;
    const Camera c1 = makeCamera(g, v, 64, 64);
    CHECK(length(c1.forward - c0.forward) == doctest::Approx(0.0));
    // Counter-clockwise by 90 degrees: the new right is the old up, the new up the old left.
    CHECK(length(c1.right - c0.up) == doctest::Approx(0.0).epsilon(1e-12));
    CHECK(length(c1.up + c0.right) == doctest::Approx(0.0).epsilon(1e-12));
}

TEST_CASE("fit: the whole bounding box is in the picture, touching the margin") {
    GridGeometry g;
    g.dims = {20, 20, 200}; // a long object, like the femur
    g.spacing = {1, 1, 1};
    g.origin = {0.5, 0.5, 0.5};
    const Vec3 lo = g.boundsMin(), hi = g.boundsMax();
    for (double az : {0.0, 30.0, 77.0})
        for (double el : {-40.0, 0.0, 20.0, 60.0})
            for (auto [w, h] : {std::pair{512, 512}, std::pair{640, 360}, std::pair{200, 400}}) {
                ViewSpec v{az, el, 3};
                v.distance = fitDistance(lo, hi, v, w, h);
                CAPTURE(az);
                CAPTURE(el);
                const int width = w; // CAPTURE is a lambda: clang 14 takes no binding
                CAPTURE(width);
                const Camera c = makeCamera(g, v, w, h);
                double minX = 1e9, maxX = -1e9, minY = 1e9, maxY = -1e9;
                for (int k = 0; k < 8; ++k) {
                    const Vec3 p{(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y,
                                 (k & 4) ? hi.z : lo.z};
                    double px, py;
                    project(c, p, px, py);
                    minX = std::min(minX, px), maxX = std::max(maxX, px);
                    minY = std::min(minY, py), maxY = std::max(maxY, py);
                }
                CHECK(minX >= 0);
                CHECK(maxX <= w);
                CHECK(minY >= 0);
                CHECK(maxY <= h);
                // Tight: some corner reaches the margin on one axis.
                const double mx = 0.5 * w * kFitMargin, my = 0.5 * h * kFitMargin;
                const bool touches = std::fabs(minX - mx) < 0.5 ||
                                     std::fabs(maxX - (w - mx)) < 0.5 ||
                                     std::fabs(minY - my) < 0.5 || std::fabs(maxY - (h - my)) < 0.5;
                CHECK(touches);
            }
    // The old default (3 radii) crops this object seen from the side; the fit is further.
    CHECK(fitDistance(lo, hi, ViewSpec{30, 20, 3}, 512, 512) > 3.0);
}

TEST_CASE("view requests: fit, roll and --up") {
    const ViewRequest d = parseViewRequest("", "");
    CHECK(d.fit);
    CHECK(!d.up);
    CHECK(d.view.azimuthDeg == 30);
    const ViewRequest f = parseViewRequest("10,5,fit,0.1,0,15", "-y");
    CHECK(f.fit);
    CHECK(f.view.rollDeg == 15);
    CHECK(f.view.panX == 0.1);
    CHECK(*f.up == UpAxis::NegY);
    const ViewRequest n = parseViewRequest("10,5,4", "");
    CHECK(!n.fit);
    CHECK(n.view.distance == 4);
    CHECK_THROWS_AS(parseViewRequest("", "w"), InputError);
    CHECK_THROWS_AS(parseViewRequest("1,2,fit,3", ""), InputError);
    CHECK_THROWS_AS(parseViewRequest("1,2,3,0,0,inf", ""), InputError);
    CHECK_THROWS_AS(parseView("1,2,fit"), InputError); // a plain view is numbers only
    const GridGeometry g = unitGrid();
    const ViewSpec r = resolveView(n, UpAxis::Y, g.boundsMin(), g.boundsMax(), 64, 64);
    CHECK(r.up == UpAxis::Y); // the model's convention without --up
    CHECK(r.distance == 4);
    const ViewSpec rf = resolveView(f, UpAxis::Y, g.boundsMin(), g.boundsMax(), 64, 64);
    CHECK(rf.up == UpAxis::NegY);
    CHECK(rf.distance == fitDistance(g.boundsMin(), g.boundsMax(), rf, 64, 64));
}

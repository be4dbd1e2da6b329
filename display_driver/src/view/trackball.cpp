#include "k10/display/trackball.hpp"

#include "k10/view/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace k10 {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Quat multiply(const Quat& a, const Quat& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
} // namespace

Quat quatBetween(const Vec3& from, const Vec3& to) {
    double c = dot(from, to);
    Vec3 axis = cross(from, to);
    if (c < -1.0 + 1e-12) {
        // Opposite vectors: any perpendicular axis will do.
        Vec3 p = std::fabs(from.x) < 0.9 ? cross(from, Vec3{1, 0, 0}) : cross(from, Vec3{0, 1, 0});
        p = normalize(p);
        return {0, p.x, p.y, p.z};
    }
    // Half-angle form: q = (1 + c, axis) normalised is the rotation by the angle between them.
    Quat q{1.0 + c, axis.x, axis.y, axis.z};
    double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Quat conjugate(const Quat& q) {
    return {q.w, -q.x, -q.y, -q.z};
}

Vec3 rotate(const Quat& q, const Vec3& v) {
    Quat p{0, v.x, v.y, v.z};
    Quat r = multiply(multiply(q, p), conjugate(q));
    return {r.x, r.y, r.z};
}

Vec3 arcballPoint(double nx, double ny) {
    double d2 = nx * nx + ny * ny;
    // Inside r^2/2 the sphere, outside the hyperbola z = r^2 / (2 sqrt(d2)) (they meet smoothly).
    double z = d2 <= 0.5 ? std::sqrt(1.0 - d2) : 0.5 / std::sqrt(d2);
    return normalize(Vec3{nx, ny, z});
}

Vec3 eyeDirection(const ViewSpec& view) {
    double az = view.azimuthDeg * kDeg, el = view.elevationDeg * kDeg;
    return orbitToWorld(view.up,
                        {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)});
}

ViewSpec viewFromEyeDirection(const Vec3& dir, double distance, UpAxis up) {
    Vec3 d = worldToOrbit(up, normalize(dir));
    ViewSpec v;
    v.up = up;
    v.azimuthDeg = std::atan2(d.y, d.x) / kDeg;
    v.elevationDeg = std::asin(std::clamp(d.z, -1.0, 1.0)) / kDeg;
    v.distance = distance;
    return v;
}

void Trackball::rotate(double x0, double y0, double x1, double y1, int width, int height) {
    if (width <= 0 || height <= 0)
        return;
    double s = 0.5 * std::min(width, height);
    auto lift = [&](double x, double y) {
        return arcballPoint((x - 0.5 * width) / s, (0.5 * height - y) / s);
    };
    Vec3 a = lift(x0, y0), b = lift(x1, y1);
    if (length(a - b) < 1e-12)
        return;
    // Camera basis of the current view, as in makeCamera (its up axis and roll).
    Vec3 toEye, right, up;
    viewBasis(view_, toEye, right, up);
    auto toWorld = [&](const Vec3& c) { return right * c.x + up * c.y + toEye * c.z; };
    // The object turns by q; the eye therefore turns by q's inverse around the centre.
    Quat q = quatBetween(toWorld(a), toWorld(b));
    Vec3 eye = ::k10::rotate(conjugate(q), toEye);
    ViewSpec next = viewFromEyeDirection(eye, view_.distance, view_.up);
    next.panX = view_.panX; // turning keeps the pan (the centre stays where it was slid)
    next.panY = view_.panY;
    next.rollDeg = view_.rollDeg;
    // Near a pole the azimuth of a z-up orbit is ill-defined: keep the old one there.
    if (std::fabs(next.elevationDeg) > kMaxElevationDeg) {
        next.elevationDeg = std::copysign(kMaxElevationDeg, next.elevationDeg);
        const Vec3 local = worldToOrbit(view_.up, eye);
        if (std::hypot(local.x, local.y) < 1e-9)
            next.azimuthDeg = view_.azimuthDeg;
    }
    view_ = next;
}

void Trackball::pan(double dx, double dy, int width, int height) {
    if (width <= 0 || height <= 0)
        return;
    (void)width;
    // The window's height spans 2 * distance * tan(fov / 2) radii at the orbit centre's depth:
    // moving the centre against the drag by that share keeps the point under the cursor.
    const double perPixel = 2.0 * view_.distance *
                            std::tan(0.5 * kVerticalFovDeg * std::numbers::pi / 180.0) /
                            double(height);
    view_.panX = std::clamp(view_.panX - dx * perPixel, -kMaxPan, kMaxPan);
    view_.panY = std::clamp(view_.panY + dy * perPixel, -kMaxPan, kMaxPan);
}

void Trackball::zoom(double wheelSteps) {
    view_.distance =
        std::clamp(view_.distance * std::pow(0.9, wheelSteps), kMinDistance, kMaxDistance);
}

void Trackball::reset() {
    view_ = home_;
}

void Trackball::fit(const Vec3& lo, const Vec3& hi, int width, int height) {
    view_.panX = view_.panY = 0;
    view_.distance =
        std::clamp(fitDistance(lo, hi, view_, width, height), kMinDistance, kMaxDistance);
}

} // namespace k10

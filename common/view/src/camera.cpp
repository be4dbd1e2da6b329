#include "k10/view/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "k10/util/input_error.hpp"

namespace k10 {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

double Camera::horizontalFovDeg() const {
    return 2.0 * std::atan(tanHalfV * aspect) / kDeg;
}

std::string viewProblem(const ViewSpec& view) {
    if (!std::isfinite(view.azimuthDeg) || !std::isfinite(view.elevationDeg) ||
        !std::isfinite(view.distance) || !std::isfinite(view.panX) || !std::isfinite(view.panY) ||
        !std::isfinite(view.rollDeg))
        return "azimuth, elevation, distance, pan and roll must be finite numbers";
    if (unsigned(view.up) >= kUpAxisCount)
        return "up must be one of x, y, z, -x, -y, -z";
    if (std::fabs(view.panX) > kMaxPan || std::fabs(view.panY) > kMaxPan)
        return "pan must be within +-" + std::to_string(int(kMaxPan)) + " bounding-sphere radii";
    // At the poles the z-up "sky" is parallel to the line of sight and the frame is undefined.
    if (std::fabs(view.elevationDeg) >= 90.0)
        return "elevation must be strictly between -90 and 90 degrees";
    if (!(view.distance > 0.0))
        return "distance must be positive (in bounding-sphere radii)";
    return {};
}

void validateView(const ViewSpec& view) {
    const std::string problem = viewProblem(view);
    if (!problem.empty())
        throw InputError("--view", problem);
}

Vec3 orbitToWorld(UpAxis up, const Vec3& l) {
    // Signed permutations only, so that a z-up view computes exactly what it always did.
    switch (up) {
    case UpAxis::Z:
        return l;
    case UpAxis::Y:
        return {l.y, l.z, l.x};
    case UpAxis::X:
        return {l.z, l.x, l.y};
    case UpAxis::NegZ:
        return {l.x, -l.y, -l.z};
    case UpAxis::NegY:
        return {-l.y, -l.z, l.x};
    case UpAxis::NegX:
        return {-l.z, l.x, -l.y};
    }
    return l;
}

Vec3 worldToOrbit(UpAxis up, const Vec3& w) {
    switch (up) {
    case UpAxis::Z:
        return w;
    case UpAxis::Y:
        return {w.z, w.x, w.y};
    case UpAxis::X:
        return {w.y, w.z, w.x};
    case UpAxis::NegZ:
        return {w.x, -w.y, -w.z};
    case UpAxis::NegY:
        return {w.z, -w.x, -w.y};
    case UpAxis::NegX:
        return {w.y, -w.z, -w.x};
    }
    return w;
}

void viewBasis(const ViewSpec& view, Vec3& toEye, Vec3& right, Vec3& up) {
    const double az = view.azimuthDeg * kDeg, el = view.elevationDeg * kDeg;
    toEye = orbitToWorld(
        view.up, Vec3{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)});
    const Vec3 forward = -toEye;
    right = normalize(cross(forward, orbitToWorld(view.up, Vec3{0, 0, 1})));
    up = cross(right, forward);
    if (view.rollDeg != 0) {
        const double c = std::cos(view.rollDeg * kDeg), s = std::sin(view.rollDeg * kDeg);
        const Vec3 r = right * c + up * s, u = up * c - right * s;
        right = r;
        up = u;
    }
}

double fitDistance(const Vec3& lo, const Vec3& hi, const ViewSpec& view, int width, int height) {
    Vec3 toEye, right, up;
    viewBasis(view, toEye, right, up);
    double radius = 0.5 * length(hi - lo);
    if (!(radius > 0))
        radius = 1.0;
    const double tanV = std::tan(0.5 * kVerticalFovDeg * kDeg) * (1.0 - kFitMargin);
    const double tanH = tanV * double(std::max(width, 1)) / double(std::max(height, 1));
    const Vec3 target = (lo + hi) * 0.5 + (right * view.panX + up * view.panY) * radius;
    double need = 0;
    for (int c = 0; c < 8; ++c) {
        const Vec3 corner{(c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z};
        const Vec3 r = corner - target;
        // The corner sits at depth D - dot(r, toEye) from an eye at distance D; it is inside
        // the field when |dot(r, right)| <= tanH * depth and |dot(r, up)| <= tanV * depth.
        const double lateral =
            std::max(std::fabs(dot(r, right)) / tanH, std::fabs(dot(r, up)) / tanV);
        need = std::max(need, dot(r, toEye) + lateral);
    }
    const double d = need / radius;
    return std::isfinite(d) ? std::clamp(d, kMinFitDistance, 1e6) : 3.0;
}

Camera makeCamera(const GridGeometry& grid, const ViewSpec& view, int width, int height) {
    validateView(view);
    if (width <= 0 || height <= 0)
        throw InputError("--size", "width and height must be positive");
    Camera c;
    c.width = width;
    c.height = height;
    c.aspect = double(width) / double(height);
    c.tanHalfV = std::tan(0.5 * kVerticalFovDeg * kDeg);
    const Vec3 lo = grid.boundsMin(), hi = grid.boundsMax();
    c.target = (lo + hi) * 0.5;
    c.sceneRadius = 0.5 * length(hi - lo);
    if (!(c.sceneRadius > 0))
        c.sceneRadius = 1.0; // empty grid: still a usable camera
    Vec3 toEye;
    viewBasis(view, toEye, c.right, c.up);
    c.forward = -toEye;
    // Pan slides the orbit centre in the image plane, so the picture moves without turning.
    if (view.panX != 0 || view.panY != 0)
        c.target = c.target + (c.right * view.panX + c.up * view.panY) * c.sceneRadius;
    c.eye = c.target + toEye * (view.distance * c.sceneRadius);
    return c;
}

} // namespace k10

#include "k10/view/camera.hpp"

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
        !std::isfinite(view.distance) || !std::isfinite(view.panX) || !std::isfinite(view.panY))
        return "azimuth, elevation, distance and pan must be finite numbers";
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
    const double az = view.azimuthDeg * kDeg, el = view.elevationDeg * kDeg;
    const Vec3 toEye{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
    c.forward = -toEye;
    c.right = normalize(cross(c.forward, Vec3{0, 0, 1}));
    c.up = cross(c.right, c.forward);
    // Pan slides the orbit centre in the image plane, so the picture moves without turning.
    if (view.panX != 0 || view.panY != 0)
        c.target = c.target + (c.right * view.panX + c.up * view.panY) * c.sceneRadius;
    c.eye = c.target + toEye * (view.distance * c.sceneRadius);
    return c;
}

} // namespace k10

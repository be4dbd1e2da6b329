#include "k10/view/error_ramp.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace k10 {

namespace {
constexpr LinearRgb kStops[4] = {
    {0.05, 0.20, 0.80}, // blue: on the exact surface
    {0.10, 0.60, 0.15}, // green
    {0.90, 0.70, 0.05}, // yellow
    {0.80, 0.05, 0.04}, // red: kLevelErrorFullScaleVoxels or more
};
} // namespace

LinearRgb levelErrorColour(double voxels) {
    const double u =
        std::clamp(std::isfinite(voxels) ? voxels / kLevelErrorFullScaleVoxels : 1.0, 0.0, 1.0) *
        3.0;
    const int i = std::min(int(u), 2);
    const double f = u - i;
    const LinearRgb& a = kStops[i];
    const LinearRgb& b = kStops[i + 1];
    return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f};
}

std::string levelErrorLegend(double voxelSize) {
    const double s = kLevelErrorFullScaleVoxels;
    return fmt::format("level-error colours: blue 0, green {:.3g}, yellow {:.3g}, red >= {:.3g} "
                       "voxels from the exact surface (1 voxel = {:.4g} model units)",
                       s / 3, 2 * s / 3, s, voxelSize);
}

} // namespace k10

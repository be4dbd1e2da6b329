#pragma once
// The colour ramp of --colour-by level-error: the object colour at a hit point from its distance
// to the exact object's surface, in voxels of the model's finest spacing: blue (on the surface),
// green, yellow, red (kLevelErrorFullScaleVoxels and beyond). Linear albedo, interpolated
// linearly between the four stops.
#include <string>

#include "k10/view/render_types.hpp"

namespace k10 {

inline constexpr double kLevelErrorFullScaleVoxels = 4.0;

LinearRgb levelErrorColour(double voxels);
// One line naming the ramp's stops, in voxels and in the model's physical units.
std::string levelErrorLegend(double voxelSize);

} // namespace k10

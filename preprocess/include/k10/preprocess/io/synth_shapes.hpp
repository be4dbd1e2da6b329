#pragma once
// Built-in test shapes "synth:NAME" on a grid of isotropic spacing 1 (grid units), with a margin so
// they never touch the border: sphere, torus (b1 = 1), genus2 (b1 = 2), hollow (a ball with a
// spherical cavity, b2 = 1) and tube-knot (a trefoil tube, b1 = 1).
#include <string>
#include <vector>

#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

bool isSynthName(const std::string& input);

// The shapes' valid names, for messages and help.
const std::vector<std::string>& synthShapeNames();

// `resolution` voxels along the shape's longest side; InputError for an unknown name or a
// resolution outside [kSynthMinResolution, 2048].
BinaryVolume makeSynthShape(const std::string& input, int resolution);

constexpr int kSynthMinResolution = 16;

} // namespace k10

#pragma once
// Simple points for the (26, 6) adjacency pair (Bertrand & Malandain 1994): flipping a simple
// voxel between object and background changes neither b0, b1 nor b2 of the object. The pyramid
// and the relaxation only accept changes whose flipped voxels are all simple (in some order), so
// every level keeps the topology of level 0.
#include <cstdint>

namespace k10 {

// cube: the 3x3x3 neighbourhood, bit (dx+1) + 3 (dy+1) + 9 (dz+1) set for object voxels; the
// centre bit is ignored. True when the centre voxel is simple.
bool isSimplePoint(uint32_t cube);

} // namespace k10

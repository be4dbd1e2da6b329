#pragma once
// Minimality filter (paper §2, Borgefors & Nyström 1997): drop every ball whose voxels are all
// covered by the remaining balls. A minimum subset is NP-hard; this is the greedy filter that
// visits balls from the smallest radius up (ties by voxel index) and drops a ball when every voxel
// it covers is covered at least twice, then decrements those counts. Every kept ball keeps a
// voxel that no other kept ball covers, so no kept ball lies in the union of the others.
#include <cstdint>
#include <vector>

#include "k10/grid_geometry.hpp"
#include "k10/preprocess/medial_axis.hpp"

namespace k10 {

// Returns the indices (into balls.centre) of the kept balls, increasing.
std::vector<uint32_t> minimalBallCover(const GridGeometry& grid, const MedialBalls& balls);

} // namespace k10

#pragma once
// Minimality filter (paper §2, Borgefors & Nyström 1997): drop every ball whose voxels are all
// covered by the remaining balls. A minimum subset is NP-hard; this is greedy in two phases:
// (1) a cover, visiting balls by decreasing power-cell size (the object voxels each ball labels
// in the reverse distance transform; ties by larger radius, then voxel index) and keeping a ball
// only when it reaches a voxel no kept ball covers yet, i.e. when it is the first ball in that
// order to cover some voxel (computed as in-order painting of a covered-voxel bitmap, threaded
// over z-slabs); (2) the filter proper, visiting the kept balls in the reverse order (smallest
// cells first) and dropping one when every voxel it covers is covered at least twice by the
// remaining ones (tracked with two witnesses per voxel, so a removal revisits only the voxels it
// witnesses). Phase 1 leaves phase 2 a few thousand balls instead of the whole medial axis. At the
// end every kept ball owns a voxel that no other kept ball covers, so no kept ball lies in the
// union of the others, and the union is unchanged.
#include <cstdint>
#include <vector>

#include "k10/model/grid_geometry.hpp"
#include "k10/preprocess/skeleton/medial_axis.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

// Returns the indices (into balls.centre) of the kept balls, increasing.
std::vector<uint32_t> minimalBallCover(const GridGeometry& grid, const MedialBalls& balls);
// The same result, faster: knowing the object (whose reduced medial axis `balls` is), the cover
// phase skips whole groups of rows whose object voxels are all covered already.
std::vector<uint32_t> minimalBallCover(const BinaryVolume& object, const MedialBalls& balls);

} // namespace k10

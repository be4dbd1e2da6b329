#pragma once
// Balls bucketed by the z-slabs (of `slab` slices) their support (radius k r) crosses, so that
// threads can splat disjoint slabs of a grid without locks.
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/model/grid_geometry.hpp"

namespace k10 {

std::vector<std::vector<uint32_t>> ballsBySlab(const GridGeometry& grid, const BallSet& balls,
                                               double radiusFactor, int64_t slab);

} // namespace k10

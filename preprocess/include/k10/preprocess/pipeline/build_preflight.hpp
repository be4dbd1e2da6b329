#pragma once
// The preflight of a build, run as soon as its grid is known (a volume's header, a mesh's
// voxelization grid, a synth shape's size) and before anything of its size is allocated:
//  - the memory estimate, so an input the machine cannot hold ends at once with exit 2 and the
//    estimate instead of a long run that dies of std::bad_alloc or the OOM killer;
//  - the coordinate range: the model stores centres and radii as float32, so the grid must be
//    resolvable in float32 (a spacing of 1e308, or a mesh vertex at 4.1e27 stretching the grid,
//    overflowed the rasterizers and the kernels' squared radii).
#include <cstdint>
#include <string>

#include "k10/model/grid_geometry.hpp"

namespace k10 {

// Peak bytes a build holds per grid voxel (distance map, labels, potential and error grids):
// peak RSS over grid voxels measured 27-34 B (synth sphere, hollow at 128, torus at 160, the
// fixed part included), so 48 B plus 64 MiB is an estimate with room, not a guess.
constexpr uint64_t kBuildBytesPerVoxel = 48;
constexpr uint64_t kBuildFixedBytes = uint64_t(64) << 20;

uint64_t estimateBuildBytes(const GridGeometry& grid);

// The budget (--max-memory): by default 3/4 of the machine's RAM, or of the address-space limit
// (ulimit -v) when that is smaller.
uint64_t defaultMemoryBudget();
void setMemoryBudget(uint64_t bytes);
uint64_t memoryBudget();

// Throws InputError(name, ...) when a coordinate's magnitude (|origin| + extent, per axis) is
// above 1e15 or above 2^22 voxels of its axis, or when the estimate exceeds the budget ("a
// AxBxC grid needs about X MiB to build, more than the Y MiB allowed").
void preflightBuildGrid(const std::string& name, const GridGeometry& grid);

} // namespace k10

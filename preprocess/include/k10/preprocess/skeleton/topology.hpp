#pragma once
// Betti numbers of a binary object with the (26, 6) adjacency pair: b0 counts 26-connected object
// components, b2 the cavities (6-connected background components other than the outside; the
// grid is surrounded by background), b1 the tunnels, from the Euler characteristic of the union
// of closed voxel cubes: chi = b0 - b1 + b2.
#include <cstdint>
#include <vector>

#include "k10/model/model.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

Topology bettiNumbers(const BinaryVolume& object);
// Same, for a mask on `grid` (no copy).
Topology bettiNumbers(const GridGeometry& grid, const std::vector<uint8_t>& inside);

// Euler characteristic V - E + F - C of the union of the object's closed unit cubes.
int64_t eulerCharacteristic(const BinaryVolume& object);
int64_t eulerCharacteristic(const GridGeometry& grid, const std::vector<uint8_t>& inside);

// Number of 26-connected object components.
int countObjectComponents(const BinaryVolume& object);

// Number of 6-connected background components, counting the outside of the grid as background.
int countBackgroundComponents(const BinaryVolume& object);

} // namespace k10

#pragma once
// Cutting a frame into tiles, ordered from the centre outwards so the middle of the image (where
// the object usually is) reaches the display first.
#include <vector>

#include "k10/view/render_types.hpp"

namespace k10 {

// Tiles of at most tileSize x tileSize covering width x height exactly (edge tiles are smaller),
// sorted by the distance of their centre to the image centre; ties broken by row then column, so
// the order is deterministic.
std::vector<TileRect> planTiles(int width, int height, int tileSize);

} // namespace k10

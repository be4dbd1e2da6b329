#include "k10/server/tile_plan.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace k10 {

std::vector<TileRect> planTiles(int width, int height, int tileSize) {
    if (width <= 0 || height <= 0 || tileSize <= 0)
        throw std::invalid_argument("planTiles: sizes must be positive");
    std::vector<TileRect> tiles;
    for (int y = 0; y < height; y += tileSize)
        for (int x = 0; x < width; x += tileSize)
            tiles.push_back({x, y, std::min(tileSize, width - x), std::min(tileSize, height - y)});
    // Twice the centre coordinates keeps everything in integers (exact ties, no float noise).
    auto key = [&](const TileRect& t) {
        int64_t dx = int64_t(2 * t.x0 + t.width) - width;
        int64_t dy = int64_t(2 * t.y0 + t.height) - height;
        return dx * dx + dy * dy;
    };
    std::stable_sort(tiles.begin(), tiles.end(),
                     [&](const TileRect& a, const TileRect& b) { return key(a) < key(b); });
    return tiles;
}

} // namespace k10

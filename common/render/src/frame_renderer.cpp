#include "k10/render/frame_renderer.hpp"

#include <algorithm>
#include <cstring>

#include "k10/util/parallel_for.hpp"
#include "k10/view/camera.hpp"

namespace k10 {

Pixels renderFrame(const PreparedLevel& level, const FrameSettings& settings) {
    validateView(settings.view);
    const int W = settings.width, H = settings.height;
    Pixels frame(size_t(W) * size_t(H) * 3);
    const int tilesX = (W + kTileSize - 1) / kTileSize, tilesY = (H + kTileSize - 1) / kTileSize;
    parallelFor(size_t(tilesX) * size_t(tilesY), [&](size_t begin, size_t end) {
        Pixels tile;
        for (size_t t = begin; t < end; ++t) {
            TileRect r;
            r.x0 = int(t % size_t(tilesX)) * kTileSize;
            r.y0 = int(t / size_t(tilesX)) * kTileSize;
            r.width = std::min(kTileSize, W - r.x0);
            r.height = std::min(kTileSize, H - r.y0);
            renderTile(level, settings, r, tile);
            for (int y = 0; y < r.height; ++y)
                std::memcpy(frame.data() + (size_t(r.y0 + y) * size_t(W) + size_t(r.x0)) * 3,
                            tile.data() + size_t(y) * size_t(r.width) * 3, size_t(r.width) * 3);
        }
    });
    return frame;
}

} // namespace k10

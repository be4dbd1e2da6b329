#include "k10/render/frame_renderer.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/view/camera.hpp"
#include "k10/view/sample_pass.hpp"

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

Pixels renderFrameSamples(const PreparedLevel& level, const FrameSettings& settings, int samples) {
    validateView(settings.view);
    if (samples < 1 || samples > kMaxSamples)
        throw InputError("--samples " + std::to_string(samples),
                         "must be between 1 and " + std::to_string(kMaxSamples));
    if (samples == 1) {
        FrameSettings s = settings;
        s.samplePass = 0;
        return renderFrame(level, s);
    }
    const int W = settings.width, H = settings.height;
    SampleSum sum(W, H);
    const int tilesX = (W + kTileSize - 1) / kTileSize, tilesY = (H + kTileSize - 1) / kTileSize;
    // Every pass of a tile at once (renderTilePasses shares the beams and the first pass's
    // depths). Tiles are disjoint, so the sums do not depend on the thread count.
    parallelFor(size_t(tilesX) * size_t(tilesY), [&](size_t begin, size_t end) {
        std::vector<Pixels> passes;
        for (size_t t = begin; t < end; ++t) {
            TileRect r;
            r.x0 = int(t % size_t(tilesX)) * kTileSize;
            r.y0 = int(t / size_t(tilesX)) * kTileSize;
            r.width = std::min(kTileSize, W - r.x0);
            r.height = std::min(kTileSize, H - r.y0);
            renderTilePasses(level, settings, r, 0, samples, passes);
            for (int pass = 0; pass < samples; ++pass)
                sum.addTile(r, passes[size_t(pass)]);
        }
    });
    return sum.resolve(samples);
}

} // namespace k10

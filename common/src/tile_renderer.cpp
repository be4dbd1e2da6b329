#include "k10/tile_renderer.hpp"

#include <string>

#include "k10/camera.hpp"
#include "k10/input_error.hpp"
#include "k10/ray_tracer.hpp"
#include "k10/shading.hpp"

namespace k10 {

std::shared_ptr<const PreparedLevel> prepareLevel(const Model& model, int level) {
    if (level < 0 || level >= model.levelCount())
        throw InputError("level " + std::to_string(level),
                         "out of range: the model has levels 0.." +
                             std::to_string(model.levelCount() - 1));
    return prepareBalls(model.levelBalls(level), model.kernel, model.grid, level);
}

void renderTile(const PreparedLevel& level, const FrameSettings& settings, const TileRect& rect,
                Pixels& out) {
    const Camera cam = makeCamera(level.grid, settings.view, settings.width, settings.height);
    if (rect.width < 0 || rect.height < 0 || rect.x0 < 0 || rect.y0 < 0 ||
        rect.x0 + rect.width > settings.width || rect.y0 + rect.height > settings.height)
        throw InputError("tile", "rectangle lies outside the frame");
    out.resize(size_t(rect.width) * size_t(rect.height) * 3);
    uint8_t* px = out.data();
    for (int y = rect.y0; y < rect.y0 + rect.height; ++y) {
        for (int x = rect.x0; x < rect.x0 + rect.width; ++x, px += 3) {
            const Vec3 dir = cam.rayDirection(x, y);
            const RayHit hit = traceRay(level, settings.mode, cam.eye, dir);
            if (settings.mask) {
                const uint8_t v = hit.hit ? 255 : 0;
                px[0] = px[1] = px[2] = v;
            } else {
                const Rgb8 c = hit.hit ? shadeHit(cam, dir, hit) : kBackground;
                px[0] = c[0];
                px[1] = c[1];
                px[2] = c[2];
            }
        }
    }
}

size_t primitiveCount(const PreparedLevel& level) {
    return level.size();
}

} // namespace k10

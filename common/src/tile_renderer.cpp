#include "k10/tile_renderer.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "k10/camera.hpp"
#include "k10/input_error.hpp"
#include "k10/ray_beam.hpp"
#include "k10/ray_tracer.hpp"
#include "k10/shading.hpp"

namespace k10 {
namespace {

// Pixels per side of a beam: its rays share one candidate list (ray_beam.hpp).
constexpr int kBeamSize = 16;
constexpr double kNoHint = std::numeric_limits<double>::infinity();

} // namespace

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
    const size_t stride = size_t(rect.width) * 3;
    thread_local BeamCandidates beam;
    // How far past the neighbour's depth a pixel's hit is looked for first (a fraction of the
    // scene radius, about two voxels at 256; 0.005-0.01 measured best on the bunny).
    const double hintSlack = 0.01 * level.sceneRadius;
    // Direction through the pixel-grid point (x, y) (pixel corners, not centres): the cone of a
    // block's outer corners holds every pixel-centre ray of the block, even a one-pixel block.
    auto cornerDir = [&](int x, int y) {
        const double sx = (double(x) / cam.width * 2.0 - 1.0) * cam.tanHalfV * cam.aspect;
        const double sy = (1.0 - double(y) / cam.height * 2.0) * cam.tanHalfV;
        return cam.forward + cam.right * sx + cam.up * sy;
    };
    for (int by = rect.y0; by < rect.y0 + rect.height; by += kBeamSize) {
        const int ey = std::min(by + kBeamSize, rect.y0 + rect.height);
        for (int bx = rect.x0; bx < rect.x0 + rect.width; bx += kBeamSize) {
            const int ex = std::min(bx + kBeamSize, rect.x0 + rect.width);
            const Vec3 corners[4] = {cornerDir(bx, by), cornerDir(ex, by), cornerDir(ex, ey),
                                     cornerDir(bx, ey)};
            gatherBeam(level, settings.mode, cam.eye, corners, beam);
            double rowHint = kNoHint;
            for (int y = by; y < ey; ++y) {
                uint8_t* px = out.data() + size_t(y - rect.y0) * stride + size_t(bx - rect.x0) * 3;
                double hint = rowHint;
                for (int x = bx; x < ex; ++x, px += 3) {
                    const Vec3 dir = cam.rayDirection(x, y);
                    const RayHit hit = traceBeamRay(level, settings.mode, beam, dir, hint);
                    // The neighbour's depth, a little further: most supports beyond it start
                    // behind this pixel's hit too (the hint only steers work, ray_tracer.hpp).
                    hint = hit.hit ? hit.t + hintSlack : kNoHint;
                    if (x == bx)
                        rowHint = hint;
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
    }
}

size_t primitiveCount(const PreparedLevel& level) {
    return level.size();
}

} // namespace k10

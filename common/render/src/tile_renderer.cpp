#include "k10/render/tile_renderer.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "k10/render/ray_beam.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/render/shading.hpp"
#include "k10/util/input_error.hpp"
#include "k10/view/camera.hpp"

namespace k10 {
namespace {

// Pixels per side of a beam: its rays share one candidate list (ray_beam.hpp).
constexpr int kBeamSize = 16;
constexpr double kNoHint = std::numeric_limits<double>::infinity();

// A pixel's likely hit depth from its neighbours' (inf where they missed): the plane through
// the left, upper and upper-left hits, else the line through the two hits to the left, else
// the nearest hit. On smooth parts the plane is within 1e-4 of the scene radius for four
// pixels in five (bunny, 512x512), so the tracer can start its sweep just before it.
inline double predictDepth(double left, double up, double upLeft, double leftLeft) {
    if (left < kNoHint && up < kNoHint && upLeft < kNoHint)
        return left + up - upLeft;
    if (left < kNoHint && leftLeft < kNoHint)
        return 2.0 * left - leftLeft;
    return left < kNoHint ? left : up;
}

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
            // Hit depths of the row above and of this row so far (inf: a miss or no pixel).
            double above[kBeamSize], current[kBeamSize];
            std::fill(above, above + kBeamSize, kNoHint);
            std::fill(current, current + kBeamSize, kNoHint);
            for (int y = by; y < ey; ++y) {
                uint8_t* px = out.data() + size_t(y - rect.y0) * stride + size_t(bx - rect.x0) * 3;
                for (int x = bx; x < ex; ++x, px += 3) {
                    const int i = x - bx;
                    const Vec3 dir = cam.rayDirection(x, y);
                    const double left = i > 0 ? current[i - 1] : kNoHint;
                    const RayHit hit =
                        traceBeamRay(level, settings.mode, beam, dir,
                                     predictDepth(left, above[i], i > 0 ? above[i - 1] : kNoHint,
                                                  i > 1 ? current[i - 2] : kNoHint));
                    current[i] = hit.hit ? hit.t : kNoHint;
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
                std::copy(current, current + kBeamSize, above);
            }
        }
    }
}

size_t primitiveCount(const PreparedLevel& level) {
    return level.size();
}

} // namespace k10

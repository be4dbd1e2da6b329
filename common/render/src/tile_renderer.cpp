#include "k10/render/tile_renderer.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "k10/render/ray_beam.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/render/shading.hpp"
#include "k10/util/input_error.hpp"
#include "k10/view/camera.hpp"
#include "k10/view/sample_pass.hpp"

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

// The depth of a later sample pass at pixel (i, j) of a block from the first pass's depths
// (finite at (i, j)): the first pass's depth there moved along the depth gradient between its
// neighbours' sample points (one-sided at the block's edge or next to a miss).
inline double predictFromFirst(const double (&first)[kBeamSize][kBeamSize],
                               const double (&firstX)[kBeamSize][kBeamSize],
                               const double (&firstY)[kBeamSize][kBeamSize], int i, int j, int w,
                               int h, double ox, double oy) {
    const double d = first[j][i];
    auto slope = [&](double lo, double loPos, double hi, double hiPos, double at) {
        // Depth change per pixel between two samples of the first pass (0 if neither is known).
        if (lo < kNoHint && hi < kNoHint)
            return (hi - lo) / (hiPos - loPos);
        if (hi < kNoHint)
            return (hi - d) / (hiPos - at);
        if (lo < kNoHint)
            return (d - lo) / (at - loPos);
        return 0.0;
    };
    const double x0 = i + firstX[j][i], y0 = j + firstY[j][i];
    const double gx = slope(
        i > 0 ? first[j][i - 1] : kNoHint, i > 0 ? i - 1 + firstX[j][i - 1] : 0.0,
        i + 1 < w ? first[j][i + 1] : kNoHint, i + 1 < w ? i + 1 + firstX[j][i + 1] : 0.0, x0);
    const double gy = slope(
        j > 0 ? first[j - 1][i] : kNoHint, j > 0 ? j - 1 + firstY[j - 1][i] : 0.0,
        j + 1 < h ? first[j + 1][i] : kNoHint, j + 1 < h ? j + 1 + firstY[j + 1][i] : 0.0, y0);
    return d + gx * (i + ox - x0) + gy * (j + oy - y0);
}

} // namespace

std::shared_ptr<const PreparedLevel> prepareLevel(const Model& model, int level) {
    if (level < 0 || level >= model.levelCount())
        throw InputError("level " + std::to_string(level),
                         "out of range: the model has levels 0.." +
                             std::to_string(model.levelCount() - 1));
    return prepareBalls(model.levelBalls(level), model.levelKernel(level), model.grid, level);
}

void renderTilePasses(const PreparedLevel& level, const FrameSettings& settings,
                      const TileRect& rect, int firstPass, int passCount,
                      std::vector<Pixels>& out) {
    const Camera cam = makeCamera(level.grid, settings.view, settings.width, settings.height);
    // 64-bit sums: x0 + width overflows an int for a hostile x0 near INT_MAX.
    if (rect.width < 0 || rect.height < 0 || rect.x0 < 0 || rect.y0 < 0 ||
        int64_t(rect.x0) + rect.width > settings.width ||
        int64_t(rect.y0) + rect.height > settings.height)
        throw InputError("tile", "rectangle lies outside the frame");
    if (firstPass < 0 || passCount < 1 || int64_t(firstPass) + passCount > kMaxSamples)
        throw InputError("sample passes " + std::to_string(firstPass) + " + " +
                             std::to_string(passCount),
                         "must lie in 0.." + std::to_string(kMaxSamples - 1));
    if (out.size() < size_t(passCount))
        out.resize(size_t(passCount));
    for (int k = 0; k < passCount; ++k)
        out[size_t(k)].resize(size_t(rect.width) * size_t(rect.height) * 3);
    const size_t stride = size_t(rect.width) * 3;
    thread_local BeamCandidates beam;
    // Direction through the pixel-grid point (x, y) (pixel corners, not centres): the cone of a
    // block's outer corners holds every ray through the block's pixels, even a one-pixel block,
    // so one gathering serves every sample pass.
    auto cornerDir = [&](int x, int y) {
        const double sx = (double(x) / cam.width * 2.0 - 1.0) * cam.tanHalfV * cam.aspect;
        const double sy = (1.0 - double(y) / cam.height * 2.0) * cam.tanHalfV;
        return cam.forward + cam.right * sx + cam.up * sy;
    };
    const Lighting lighting(cam, settings.look, settings.reference);
    // Pass k > 0: the ray through the pass's sub-pixel point (sample_pass.hpp), computed as
    // Camera::rayDirection computes the centre's; pass 0 is exactly that ray.
    auto direction = [&](int pass, int x, int y, double& ox, double& oy) {
        sampleOffset(pass, x, y, ox, oy);
        if (pass == 0)
            return cam.rayDirection(x, y);
        const double sx = ((x + ox) / cam.width * 2.0 - 1.0) * cam.tanHalfV * cam.aspect;
        const double sy = (1.0 - (y + oy) / cam.height * 2.0) * cam.tanHalfV;
        return normalize(cam.forward + cam.right * sx + cam.up * sy);
    };
    for (int by = rect.y0; by < rect.y0 + rect.height; by += kBeamSize) {
        const int ey = std::min(by + kBeamSize, rect.y0 + rect.height);
        for (int bx = rect.x0; bx < rect.x0 + rect.width; bx += kBeamSize) {
            const int ex = std::min(bx + kBeamSize, rect.x0 + rect.width);
            const Vec3 corners[4] = {cornerDir(bx, by), cornerDir(ex, by), cornerDir(ex, ey),
                                     cornerDir(bx, ey)};
            gatherBeam(level, settings.mode, cam.eye, corners, beam);
            // The first pass's hit depths and sample points over the block: later passes
            // predict their depth from them (the same pixel, moved by less than a pixel).
            double first[kBeamSize][kBeamSize], firstX[kBeamSize][kBeamSize],
                firstY[kBeamSize][kBeamSize];
            for (int k = 0; k < passCount; ++k) {
                const int pass = firstPass + k;
                Pixels& px0 = out[size_t(k)];
                // Hit depths of the row above and of this row so far (inf: a miss or no pixel).
                double above[kBeamSize], current[kBeamSize];
                std::fill(above, above + kBeamSize, kNoHint);
                std::fill(current, current + kBeamSize, kNoHint);
                for (int y = by; y < ey; ++y) {
                    const int j = y - by;
                    uint8_t* px =
                        px0.data() + size_t(y - rect.y0) * stride + size_t(bx - rect.x0) * 3;
                    for (int x = bx; x < ex; ++x, px += 3) {
                        const int i = x - bx;
                        double ox, oy;
                        const Vec3 dir = direction(pass, x, y, ox, oy);
                        const double left = i > 0 ? current[i - 1] : kNoHint;
                        double hint = predictDepth(left, above[i], i > 0 ? above[i - 1] : kNoHint,
                                                   i > 1 ? current[i - 2] : kNoHint);
                        if (k > 0 && first[j][i] < kNoHint)
                            hint = predictFromFirst(first, firstX, firstY, i, j, ex - bx, ey - by,
                                                    ox, oy);
                        const RayHit hit = traceBeamRay(level, settings.mode, beam, dir, hint);
                        current[i] = hit.hit ? hit.t : kNoHint;
                        if (k == 0) {
                            first[j][i] = current[i];
                            firstX[j][i] = ox;
                            firstY[j][i] = oy;
                        }
                        if (settings.mask) {
                            const uint8_t v = hit.hit ? 255 : 0;
                            px[0] = px[1] = px[2] = v;
                        } else {
                            const Rgb8 c =
                                hit.hit ? lighting.shade(dir, hit) : lighting.background(y);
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
}

void renderTile(const PreparedLevel& level, const FrameSettings& settings, const TileRect& rect,
                Pixels& out) {
    thread_local std::vector<Pixels> one(1);
    one[0].swap(out);
    try {
        renderTilePasses(level, settings, rect, settings.samplePass, 1, one);
    } catch (...) {
        one[0].swap(out);
        throw;
    }
    one[0].swap(out);
}

size_t primitiveCount(const PreparedLevel& level) {
    return level.size();
}

} // namespace k10

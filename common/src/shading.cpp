#include "k10/shading.hpp"

#include <algorithm>
#include <cmath>

namespace k10 {
namespace {

// x^48 by squaring (x^3, then four squarings): std::pow costs more than the whole shading.
inline double pow48(double x) {
    const double x3 = x * x * x;
    const double x6 = x3 * x3, x12 = x6 * x6, x24 = x12 * x12;
    return x24 * x24;
}

uint8_t encode(double linear) {
    const double v = std::pow(std::clamp(linear, 0.0, 1.0), 1.0 / 2.2);
    return uint8_t(std::lround(v * 255.0));
}

} // namespace

Rgb8 shadeHit(const Camera& cam, const Vec3& dir, const RayHit& hit) {
    Vec3 n = hit.normal;
    if (dot(n, dir) > 0)
        n = -n; // seen from inside (camera in the object): light the back face
    const Vec3 view = -dir;
    // Key light above-left of the camera, fill light low-right, both towards the scene.
    const Vec3 key = normalize(-cam.forward * 1.0 + cam.up * 0.9 - cam.right * 0.7);
    const Vec3 fill = normalize(-cam.forward * 1.0 - cam.up * 0.2 + cam.right * 0.9);
    const double albedo[3] = {0.78, 0.60, 0.46};
    const double ambient = 0.08;
    double rgb[3];
    const double dk = std::max(0.0, dot(n, key)), df = std::max(0.0, dot(n, fill));
    const Vec3 hk = normalize(key + view), hf = normalize(fill + view);
    const double sk = dk > 0 ? pow48(std::max(0.0, dot(n, hk))) : 0.0;
    const double sf = df > 0 ? pow48(std::max(0.0, dot(n, hf))) : 0.0;
    for (int c = 0; c < 3; ++c)
        rgb[c] = albedo[c] * (ambient + 0.85 * dk + 0.30 * df) + 0.35 * sk + 0.10 * sf;
    return {encode(rgb[0]), encode(rgb[1]), encode(rgb[2])};
}

} // namespace k10

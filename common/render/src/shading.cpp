#include "k10/render/shading.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "k10/util/check.hpp"
#include "k10/view/error_ramp.hpp"

namespace k10 {
namespace {

// x^48 by squaring (x^3, then four squarings): std::pow costs more than the whole shading.
inline double pow48(double x) {
    const double x3 = x * x * x;
    const double x6 = x3 * x3, x12 = x6 * x6, x24 = x12 * x12;
    return x24 * x24;
}

uint8_t encodeByPow(double linear) {
    const double v = std::pow(std::clamp(linear, 0.0, 1.0), 1.0 / 2.2);
    return uint8_t(std::lround(v * 255.0));
}

// first[n - 1] is the smallest linear value that encodes to n or more, found once by bisection
// over the bit patterns of doubles in [0, 1] (ordered like the values) on encodeByPow itself,
// so encoding by the table gives exactly its bytes without the pow calls. start[] indexes the
// table by a value's top bits (exponent and kStartBits of mantissa): it holds the code of the
// bucket's smallest value, and the few thresholds inside a bucket are stepped over.
struct GammaTable {
    static constexpr int kStartBits = 6;
    static constexpr int kMinExponent = -40; // below 2^-40 everything encodes to 0
    static constexpr size_t kBuckets = size_t(-kMinExponent) << kStartBits;
    std::array<double, 256> first; // first[255] = +inf: a sentinel for the steps
    std::array<uint8_t, kBuckets> start;
    static size_t bucket(double v) { // v in [2^kMinExponent, 1)
        const uint64_t bits = std::bit_cast<uint64_t>(v);
        const uint64_t lowest = std::bit_cast<uint64_t>(std::ldexp(1.0, kMinExponent));
        return size_t((bits - lowest) >> (52 - kStartBits));
    }
    uint8_t codeOf(double v) const { // by the thresholds alone
        return uint8_t(std::upper_bound(first.begin(), first.begin() + 255, v) - first.begin());
    }
    GammaTable() {
        for (int n = 1; n <= 255; ++n) {
            uint64_t lo = 0, hi = std::bit_cast<uint64_t>(1.0); // encode(hi) = 255 >= n
            while (lo < hi) {
                const uint64_t mid = lo + (hi - lo) / 2;
                if (encodeByPow(std::bit_cast<double>(mid)) >= n)
                    hi = mid;
                else
                    lo = mid + 1;
            }
            first[size_t(n - 1)] = std::bit_cast<double>(lo);
        }
        first[255] = std::numeric_limits<double>::infinity();
        const uint64_t lowest = std::bit_cast<uint64_t>(std::ldexp(1.0, kMinExponent));
        for (size_t b = 0; b < kBuckets; ++b) {
            const uint64_t base = lowest + (uint64_t(b) << (52 - kStartBits));
            start[b] = codeOf(std::bit_cast<double>(base));
        }
    }
};

uint8_t encode(double linear) {
    static const GammaTable table;
    if (!(linear > 0x1p-40))
        return table.codeOf(linear > 0 ? linear : 0.0); // also NaN -> 0, as clamp-then-pow gives
    if (linear >= 1.0)
        return 255;
    size_t code = table.start[GammaTable::bucket(linear)];
    // At most two thresholds fall inside a bucket (the unit test checks every threshold).
    code += size_t(table.first[code] <= linear);
    code += size_t(table.first[code] <= linear);
    return uint8_t(code);
}

} // namespace

uint8_t encodeGamma(double linear) {
    return encode(linear);
}

uint8_t encodeGammaByPow(double linear) {
    return encodeByPow(linear);
}

Lighting::Lighting(const Camera& cam, const LookSpec& look, const ReferenceDistance* reference)
    : look_(look) {
    if (look.colourBy == ColourBy::LevelError) {
        K10_CHECK(reference && !reference->empty(),
                  "colouring by level error without a reference distance field");
        reference_ = reference;
        eye_ = cam.eye;
        voxel_ = reference->step * 4; // codes are a quarter of the finest voxel spacing
    }
    // Key light above-left of the camera, fill light low-right, both towards the scene.
    fill_ = normalize(-cam.forward * 1.0 - cam.up * 0.2 + cam.right * 0.9);
    switch (look.light.kind) {
    case LightKind::Camera:
        key_ = normalize(-cam.forward * 1.0 + cam.up * 0.9 - cam.right * 0.7);
        break;
    case LightKind::Headlight:
        headlight_ = true;
        break;
    case LightKind::Direction: {
        const double az = look.light.azimuthDeg * (M_PI / 180.0);
        const double el = look.light.elevationDeg * (M_PI / 180.0);
        key_ =
            normalize(Vec3{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)});
        break;
    }
    }
    albedo_[0] = look.albedo.r;
    albedo_[1] = look.albedo.g;
    albedo_[2] = look.albedo.b;
    height_ = cam.height;
}

Rgb8 Lighting::shade(const Vec3& dir, const RayHit& hit) const {
    Vec3 n = hit.normal;
    if (dot(n, dir) > 0)
        n = -n; // seen from inside (camera in the object): light the back face
    const Vec3 view = -dir;
    const Vec3 key = headlight_ ? view : key_;
    const double ambient = 0.08;
    double rgb[3];
    double albedo[3] = {albedo_[0], albedo_[1], albedo_[2]};
    if (reference_) {
        const Vec3 p = eye_ + dir * hit.t;
        const LinearRgb c = levelErrorColour(reference_->absDistance(p.x, p.y, p.z) / voxel_);
        albedo[0] = c.r;
        albedo[1] = c.g;
        albedo[2] = c.b;
    }
    const double dk = std::max(0.0, dot(n, key)), df = std::max(0.0, dot(n, fill_));
    const Vec3 hk = normalize(key + view), hf = normalize(fill_ + view);
    const double sk = dk > 0 ? pow48(std::max(0.0, dot(n, hk))) : 0.0;
    const double sf = df > 0 ? pow48(std::max(0.0, dot(n, hf))) : 0.0;
    for (int c = 0; c < 3; ++c)
        rgb[c] = albedo[c] * (ambient + 0.85 * dk + 0.30 * df) + 0.35 * sk + 0.10 * sf;
    return {encode(rgb[0]), encode(rgb[1]), encode(rgb[2])};
}

Rgb8 Lighting::background(int y) const {
    const uint8_t* top = look_.backgroundTop;
    const uint8_t* bottom = look_.backgroundBottom;
    if (std::equal(top, top + 3, bottom))
        return {top[0], top[1], top[2]};
    // Row 0 is the top colour, the last row the bottom one, linear in between (gamma-encoded).
    const int span = std::max(1, height_ - 1);
    Rgb8 c;
    for (int i = 0; i < 3; ++i)
        c[size_t(i)] = uint8_t((top[i] * (span - y) + bottom[i] * y + span / 2) / span);
    return c;
}

Rgb8 shadeHit(const Camera& cam, const Vec3& dir, const RayHit& hit) {
    return Lighting(cam, LookSpec{}).shade(dir, hit);
}

} // namespace k10

#include "k10/view/sample_pass.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "k10/util/check.hpp"

namespace k10 {
namespace {

constexpr double kFixedOne = 1048576.0; // 2^20

struct LinearTable {
    std::array<uint32_t, 256> linear;
    // mid[b] = linear[b - 1] + linear[b] (b >= 1): twice the midpoint between two codes.
    std::array<uint32_t, 256> mid;
    LinearTable() {
        for (int b = 0; b < 256; ++b)
            linear[size_t(b)] = uint32_t(std::lround(kFixedOne * std::pow(b / 255.0, 2.2)));
        mid[0] = 0;
        for (size_t b = 1; b < 256; ++b) {
            // Strictly increasing, so that one pass resolves to its own bytes.
            K10_CHECK(linear[b] > linear[b - 1], "linear table not increasing at {}", b);
            mid[b] = linear[b - 1] + linear[b];
        }
    }
};

const LinearTable& table() {
    static const LinearTable t;
    return t;
}

// The code whose linear value is nearest to sum / passes (ties up): the largest b with
// 2 sum >= passes * mid[b].
inline uint8_t encodeMean(uint64_t sum, uint64_t passes, const LinearTable& t) {
    const uint64_t twice = 2 * sum;
    unsigned b = 0;
    for (unsigned step = 128; step > 0; step >>= 1)
        if (b + step <= 255 && twice >= passes * t.mid[b + step])
            b += step;
    return uint8_t(b);
}

// 32-bit mix (a finalizer of the murmur family): spreads the bits of a pixel's coordinates.
inline uint32_t mix(uint32_t h) {
    h ^= h >> 16;
    h *= 0x7feb352dU;
    h ^= h >> 15;
    h *= 0x846ca68bU;
    h ^= h >> 16;
    return h;
}

inline double radicalInverse(uint32_t k, uint32_t base) {
    double inv = 1.0 / base, f = inv, v = 0;
    while (k > 0) {
        v += f * double(k % base);
        k /= base;
        f *= inv;
    }
    return v;
}

inline double fraction(double v) {
    return v - std::floor(v);
}

} // namespace

uint32_t linearOfByte(uint8_t v) {
    return table().linear[v];
}

void sampleOffset(int pass, int x, int y, double& ox, double& oy) {
    if (pass <= 0) {
        ox = oy = 0.5;
        return;
    }
    const uint32_t h = mix(uint32_t(x) * 0x9e3779b1U ^ mix(uint32_t(y) + 0x632be5abU));
    const double shiftX = double(h >> 16) * (1.0 / 65536.0);
    const double shiftY = double(h & 0xffffU) * (1.0 / 65536.0);
    ox = fraction(radicalInverse(uint32_t(pass), 2) + shiftX);
    oy = fraction(radicalInverse(uint32_t(pass), 3) + shiftY);
}

SampleSum::SampleSum(int width, int height)
    : width_(width), height_(height), sum_(size_t(width) * size_t(height) * 3, 0) {}

void SampleSum::addTile(const TileRect& rect, const Pixels& tile) {
    K10_CHECK(tile.size() == size_t(rect.width) * size_t(rect.height) * 3,
              "sample pass tile of {} bytes is not {}x{} pixels", tile.size(), rect.width,
              rect.height);
    addTile(rect, tile.data());
}

void SampleSum::addTile(const TileRect& rect, const uint8_t* rgb) {
    K10_CHECK(rect.fitsIn(width_, height_),
              "sample pass tile {}x{} at {},{} does not fit the {}x{} frame", rect.width,
              rect.height, rect.x0, rect.y0, width_, height_);
    const uint8_t* tile = rgb;
    const LinearTable& t = table();
    for (int y = 0; y < rect.height; ++y) {
        uint32_t* dst = sum_.data() + (size_t(rect.y0 + y) * size_t(width_) + size_t(rect.x0)) * 3;
        const uint8_t* src = tile + size_t(y) * size_t(rect.width) * 3;
        for (size_t i = 0; i < size_t(rect.width) * 3; ++i)
            dst[i] += t.linear[src[i]];
    }
}

void SampleSum::addFrame(const Pixels& frame) {
    addTile(TileRect{0, 0, width_, height_}, frame);
}

Pixels SampleSum::resolve(int passes) const {
    K10_CHECK(passes >= 1 && passes <= kMaxSamples, "cannot resolve {} sample passes", passes);
    const LinearTable& t = table();
    Pixels out(sum_.size());
    for (size_t i = 0; i < sum_.size(); ++i)
        out[i] = encodeMean(sum_[i], uint64_t(passes), t);
    return out;
}

void SampleSum::resolveInto(const TileRect& rect, int passes, uint8_t* frame) const {
    K10_CHECK(passes >= 1 && passes <= kMaxSamples, "cannot resolve {} sample passes", passes);
    K10_CHECK(rect.fitsIn(width_, height_), "resolved tile {}x{} at {},{} outside the {}x{} frame",
              rect.width, rect.height, rect.x0, rect.y0, width_, height_);
    const LinearTable& t = table();
    for (int y = 0; y < rect.height; ++y) {
        const size_t at = (size_t(rect.y0 + y) * size_t(width_) + size_t(rect.x0)) * 3;
        for (size_t i = 0; i < size_t(rect.width) * 3; ++i)
            frame[at + i] = encodeMean(sum_[at + i], uint64_t(passes), t);
    }
}

void SampleSum::clear() {
    std::fill(sum_.begin(), sum_.end(), 0u);
}

} // namespace k10

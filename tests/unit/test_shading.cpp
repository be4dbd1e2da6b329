#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "k10/render/shading.hpp"

using namespace k10;

TEST_CASE("gamma encoding by table gives the bytes of the pow formula") {
    // At every threshold (the smallest value reaching each code) and the value just below it,
    // so a bucket of the table holding more thresholds than it steps over would show.
    for (int n = 1; n <= 255; ++n) {
        uint64_t lo = 0, hi = std::bit_cast<uint64_t>(1.0);
        while (lo < hi) {
            const uint64_t mid = lo + (hi - lo) / 2;
            if (encodeGammaByPow(std::bit_cast<double>(mid)) >= n)
                hi = mid;
            else
                lo = mid + 1;
        }
        const double at = std::bit_cast<double>(lo), below = std::bit_cast<double>(lo - 1);
        CHECK(encodeGamma(at) == n);
        CHECK(encodeGamma(below) == n - 1);
        CHECK(encodeGamma(at) == encodeGammaByPow(at));
        CHECK(encodeGamma(below) == encodeGammaByPow(below));
    }
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i < 200000; ++i) {
        const double v = i % 2 ? unit(rng) : std::pow(unit(rng), 8.0); // dense near 0 too
        REQUIRE(encodeGamma(v) == encodeGammaByPow(v));
    }
    const double odd[] = {0.0,
                          -0.0,
                          -1.0,
                          1.0,
                          1.5,
                          1e-300,
                          1e-13,
                          0x1p-40,
                          std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::quiet_NaN()};
    for (double v : odd)
        CHECK(encodeGamma(v) == encodeGammaByPow(v));
}

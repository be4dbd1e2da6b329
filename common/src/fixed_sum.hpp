#pragma once
// A sum whose value does not depend on the order of its terms: each term is truncated to a
// multiple of 1/scale and the integers add exactly (modulo 2^64, which is exact whenever the
// total fits, and associative either way). The scale is a power of two chosen from a bound of
// the terms and their count (fixedPointScale), so a term near the bound keeps 60 - log2(count)
// bits, more than a double sum of a few terms would; smaller terms keep the same absolute
// precision.
// The ray tracer sums its kernels this way so a hit's bits depend only on the set of kernels,
// not on the order a beam, a single ray or a skip-ahead met them in.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace k10 {

// A power of two s such that `count` terms of |term| <= 2 * bound sum to less than 2^62 once
// multiplied by s.
inline double fixedPointScale(double bound, size_t count = 1) {
    if (!(bound > 0) || !std::isfinite(bound))
        return 1.0;
    const int headroom = int(std::bit_width(count));
    return std::ldexp(1.0, std::clamp(60 - std::ilogb(bound) - headroom, -900, 900));
}

class FixedSum {
  public:
    explicit FixedSum(double scale) : scale_(scale) {}
    void add(double term) { sum_ += uint64_t(int64_t(term * scale_)); }
    double value() const { return double(int64_t(sum_)) / scale_; }

  private:
    double scale_;
    uint64_t sum_ = 0;
};

} // namespace k10

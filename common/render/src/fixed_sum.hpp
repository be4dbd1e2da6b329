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

// The exponent e such that a term |t| <= 2 * bound gives |t * 2^e| < 2^62 (fixed once per
// quantity, e.g. per level).
inline int fixedPointExponent(double bound) {
    if (!(bound > 0) || !std::isfinite(bound))
        return 0;
    return std::clamp(60 - std::ilogb(bound), -900, 900);
}

// The scale for `count` such terms, whose sum then stays below 2^62: 2^(e - bits of count),
// built directly (std::ldexp is a library call, and this runs for every hit).
inline double fixedPointScale(int exponent, size_t count) {
    const int e = std::clamp(exponent - int(std::bit_width(count)), -1000, 1000);
    return std::bit_cast<double>(uint64_t(1023 + e) << 52);
}

class FixedSum {
  public:
    explicit FixedSum(double scale) : scale_(scale) {}
    void add(double term) { sum_ += uint64_t(int64_t(term * scale_)); }
    // Adds terms already truncated by scale() and summed modulo 2^64 (kernel_sums.hpp).
    void addFixed(uint64_t fixedTerms) { sum_ += fixedTerms; }
    double scale() const { return scale_; }
    double value() const { return double(int64_t(sum_)) / scale_; }

  private:
    double scale_;
    uint64_t sum_ = 0;
};

} // namespace k10

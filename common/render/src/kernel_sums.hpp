#pragma once
// The sums over the kernels active on a span that need every kernel (the exact quartic at a
// candidate span, the gradient at the hit), four kernels at a time where the CPU has AVX-512
// (DQ and VL: a packed, truncating double -> int64 conversion), picked at run time. Each term
// is computed with the operations the tracer's scalar loop uses, in the same order, and truncated
// to fixed point the same way (fixed_sum.hpp), so the integer sums, hence the bits, are equal.
#include "k10/render/detail/beam_scan.hpp"
#include "k10/render/ray_tracer.hpp"
#include <cstddef>
#include <cstdint>

namespace k10 {

// An event of the sweep: time and the interval (EarlySupport) it belongs to.
struct SweepEvent {
    double t;
    uint32_t index, slot;
};

// True when the packed sums below run on this CPU (and K10_SWEEP_SCALAR=1 is not set: that
// selects the scalar loops for side-by-side benchmarks).
bool packedKernelSums();

// Adds, for each active kernel, int64(term_k * scale[k]) to sums[k] (k = 0..4) where term_k is
// the coefficient of tau^k of the kernel along the ray around tcur (kernelTerms in
// ray_tracer.cpp). Only when packedKernelSums().
void addQuarticSums(const PreparedLevel& L, const SweepEvent* active, size_t n,
                    const EarlySupport* ivals, double tcur, const double scale[5],
                    uint64_t sums[5]);

// Adds int64(component * scale) of each active kernel's gradient at p (blendNormal: kernels
// that are zero at p add nothing) to sums[0..2]. Only when packedKernelSums().
void addGradientSums(const PreparedLevel& L, const SweepEvent* active, size_t n,
                     const EarlySupport* ivals, const Vec3& p, double scale, uint64_t sums[3]);

// What skipAhead learns from the supports that start before ts (ray_tracer.cpp): the sum of each
// kernel's largest value on [0, ts], the running quartic (powers of t - ts) of the kernels
// still active at ts, the last event before ts, and the smallest padded core entry (bound).
// reachSum and quartic are sums of doubles taken in an order of their own here: both only
// ever reject (reachSum against eps, the quartic through a Bernstein bound), with margins
// far above their rounding, so their last bits change no hit. lastEvent and bound are exact.
struct EarlySums {
    double reachSum, lastEvent, bound;
    double quartic[5];
};

// True when summariseEarlyPacked runs on this CPU (AVX2; not with K10_SWEEP_SCALAR=1).
bool packedEarlySums();
// For ivals[0 .. n): the same arithmetic as the tracer's loop, four supports at a time.
// `out.bound` comes in as the bound so far and leaves lowered by the cores entered.
void summariseEarlyPacked(const PreparedLevel& L, const EarlySupport* ivals, size_t n, double ts,
                          EarlySums& out);

} // namespace k10

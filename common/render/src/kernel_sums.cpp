#include "kernel_sums.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define K10_SUMS_AVX512 1
#endif

// This file is compiled with -ffp-contract=off (CMakeLists.txt): the AVX-512 target brings FMA,
// and a fused multiply-add would round differently from the scalar loops.

namespace k10 {
namespace {

#if K10_SUMS_AVX512
#define K10_SUMS_TARGET __attribute__((target("avx2,avx512f,avx512dq,avx512vl")))

// What the sums need of active[j .. j+3], lane by lane into registers; lanes past n repeat the
// last kernel, and `valid` masks their terms to zero.
struct Lanes {
    __m256d tc, h2, strength, invR2, cx, cy, cz;
    __mmask8 valid;
};
template <bool centres>
K10_SUMS_TARGET inline Lanes lanesAt(const PreparedLevel& L, const SweepEvent* active, size_t j,
                                     size_t n, const EarlySupport* ivals) {
    const size_t last = n - 1;
    const EarlySupport& a = ivals[active[j].index];
    const EarlySupport& b = ivals[active[j + 1 <= last ? j + 1 : last].index];
    const EarlySupport& c = ivals[active[j + 2 <= last ? j + 2 : last].index];
    const EarlySupport& d = ivals[active[j + 3 <= last ? j + 3 : last].index];
    Lanes g;
    g.tc = _mm256_setr_pd(a.tc, b.tc, c.tc, d.tc);
    g.h2 = _mm256_setr_pd(a.h2, b.h2, c.h2, d.h2);
    g.strength = _mm256_cvtps_pd(_mm_setr_ps(L.strength[a.slot], L.strength[b.slot],
                                             L.strength[c.slot], L.strength[d.slot]));
    g.invR2 = _mm256_setr_pd(L.invSupport2[a.slot], L.invSupport2[b.slot], L.invSupport2[c.slot],
                             L.invSupport2[d.slot]);
    if constexpr (centres) {
        g.cx = _mm256_cvtps_pd(_mm_setr_ps(L.cx[a.slot], L.cx[b.slot], L.cx[c.slot], L.cx[d.slot]));
        g.cy = _mm256_cvtps_pd(_mm_setr_ps(L.cy[a.slot], L.cy[b.slot], L.cy[c.slot], L.cy[d.slot]));
        g.cz = _mm256_cvtps_pd(_mm_setr_ps(L.cz[a.slot], L.cz[b.slot], L.cz[c.slot], L.cz[d.slot]));
    } else {
        g.cx = g.cy = g.cz = _mm256_setzero_pd();
    }
    const size_t left = n - j;
    g.valid = __mmask8(left >= 4 ? 0xf : (1u << left) - 1);
    return g;
}

K10_SUMS_TARGET inline __m256i toFixed(__m256d term, __m256d scale, __mmask8 keep) {
    return _mm256_maskz_cvttpd_epi64(keep, _mm256_mul_pd(term, scale));
}

K10_SUMS_TARGET inline uint64_t laneSum(__m256i v) {
    const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return uint64_t(_mm_cvtsi128_si64(s)) + uint64_t(_mm_extract_epi64(s, 1)); // modulo 2^64
}

K10_SUMS_TARGET void quarticSumsAvx512(const PreparedLevel& L, const SweepEvent* active, size_t n,
                                       const EarlySupport* ivals, double tcur,
                                       const double scale[5], uint64_t sums[5]) {
    const __m256d one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0),
                  minusTwo = _mm256_set1_pd(-2.0), sign = _mm256_set1_pd(-0.0),
                  t = _mm256_set1_pd(tcur);
    const __m256d sc0 = _mm256_set1_pd(scale[0]), sc1 = _mm256_set1_pd(scale[1]),
                  sc2 = _mm256_set1_pd(scale[2]), sc3 = _mm256_set1_pd(scale[3]),
                  sc4 = _mm256_set1_pd(scale[4]);
    __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0, a4 = a0;
    for (size_t j = 0; j < n; j += 4) {
        const Lanes g = lanesAt<false>(L, active, j, n, ivals);
        const __m256d s = g.strength, invR2 = g.invR2;
        // kernelTerms(s, tcur - tc, h2, invR2), operation for operation.
        const __m256d e = _mm256_sub_pd(t, g.tc);
        const __m256d al =
            _mm256_sub_pd(one, _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(e, e), g.h2), invR2));
        const __m256d be = _mm256_mul_pd(_mm256_mul_pd(minusTwo, e), invR2);
        const __m256d ga = _mm256_xor_pd(invR2, sign);
        const __m256d s2 = _mm256_mul_pd(s, two);
        const __m256d k0 = _mm256_mul_pd(_mm256_mul_pd(s, al), al);
        const __m256d k1 = _mm256_mul_pd(_mm256_mul_pd(s2, al), be);
        const __m256d k2 = _mm256_mul_pd(
            s, _mm256_add_pd(_mm256_mul_pd(be, be), _mm256_mul_pd(_mm256_mul_pd(two, al), ga)));
        const __m256d k3 = _mm256_mul_pd(_mm256_mul_pd(s2, be), ga);
        const __m256d k4 = _mm256_mul_pd(_mm256_mul_pd(s, ga), ga);
        a0 = _mm256_add_epi64(a0, toFixed(k0, sc0, g.valid));
        a1 = _mm256_add_epi64(a1, toFixed(k1, sc1, g.valid));
        a2 = _mm256_add_epi64(a2, toFixed(k2, sc2, g.valid));
        a3 = _mm256_add_epi64(a3, toFixed(k3, sc3, g.valid));
        a4 = _mm256_add_epi64(a4, toFixed(k4, sc4, g.valid));
    }
    sums[0] += laneSum(a0);
    sums[1] += laneSum(a1);
    sums[2] += laneSum(a2);
    sums[3] += laneSum(a3);
    sums[4] += laneSum(a4);
}

K10_SUMS_TARGET void gradientSumsAvx512(const PreparedLevel& L, const SweepEvent* active, size_t n,
                                        const EarlySupport* ivals, const Vec3& p, double scale,
                                        uint64_t sums[3]) {
    const __m256d one = _mm256_set1_pd(1.0), minusFour = _mm256_set1_pd(-4.0),
                  zero = _mm256_setzero_pd(), sc = _mm256_set1_pd(scale);
    const __m256d px = _mm256_set1_pd(p.x), py = _mm256_set1_pd(p.y), pz = _mm256_set1_pd(p.z);
    __m256i gx = _mm256_setzero_si256(), gy = gx, gz = gx;
    for (size_t j = 0; j < n; j += 4) {
        const Lanes g = lanesAt<true>(L, active, j, n, ivals);
        const __m256d qx = _mm256_sub_pd(px, g.cx), qy = _mm256_sub_pd(py, g.cy),
                      qz = _mm256_sub_pd(pz, g.cz);
        const __m256d qq = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(qx, qx), _mm256_mul_pd(qy, qy)), _mm256_mul_pd(qz, qz));
        const __m256d u = _mm256_sub_pd(one, _mm256_mul_pd(qq, g.invR2));
        // blendNormal skips u <= 0 (and keeps a NaN, as !(u <= 0) does).
        const __mmask8 keep = g.valid & _mm256_cmp_pd_mask(u, zero, _CMP_NLE_UQ);
        const __m256d w =
            _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(minusFour, g.strength), u), g.invR2);
        gx = _mm256_add_epi64(gx, toFixed(_mm256_mul_pd(qx, w), sc, keep));
        gy = _mm256_add_epi64(gy, toFixed(_mm256_mul_pd(qy, w), sc, keep));
        gz = _mm256_add_epi64(gz, toFixed(_mm256_mul_pd(qz, w), sc, keep));
    }
    sums[0] += laneSum(gx);
    sums[1] += laneSum(gy);
    sums[2] += laneSum(gz);
}

#define K10_AVX2_TARGET __attribute__((target("avx2")))

K10_AVX2_TARGET inline void transpose4(__m256d a, __m256d b, __m256d c, __m256d d, __m256d& r0,
                                       __m256d& r1, __m256d& r2, __m256d& r3) {
    const __m256d ab0 = _mm256_unpacklo_pd(a, b), ab1 = _mm256_unpackhi_pd(a, b);
    const __m256d cd0 = _mm256_unpacklo_pd(c, d), cd1 = _mm256_unpackhi_pd(c, d);
    r0 = _mm256_permute2f128_pd(ab0, cd0, 0x20);
    r1 = _mm256_permute2f128_pd(ab1, cd1, 0x20);
    r2 = _mm256_permute2f128_pd(ab0, cd0, 0x31);
    r3 = _mm256_permute2f128_pd(ab1, cd1, 0x31);
}

K10_AVX2_TARGET inline double laneSum(__m256d v) {
    const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
    return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

// std::max(a, b) and std::min(a, b) (the first argument on ties), as Double2 has them.
K10_AVX2_TARGET inline __m256d stdMax(__m256d a, __m256d b) {
    return _mm256_max_pd(b, a);
}
K10_AVX2_TARGET inline __m256d stdMin(__m256d a, __m256d b) {
    return _mm256_min_pd(b, a);
}

K10_AVX2_TARGET void earlySumsAvx2(const PreparedLevel& L, const EarlySupport* iv, size_t n,
                                   double ts, EarlySums& out) {
    static_assert(offsetof(EarlySupport, t0) == 0 && offsetof(EarlySupport, h2) == 24);
    const __m256d tsv = _mm256_set1_pd(ts), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0),
                  two = _mm256_set1_pd(2.0), minusTwo = _mm256_set1_pd(-2.0),
                  sign = _mm256_set1_pd(-0.0), before = _mm256_set1_pd(out.bound),
                  pad = _mm256_set1_pd(1e-9), radius = _mm256_set1_pd(L.sceneRadius);
    __m256d reachSum = zero, lastEvent = zero, bound = before, p0 = zero, p1 = zero, p2 = zero,
            p3 = zero, p4 = zero;
    const __m256i laneIds = _mm256_setr_epi64x(0, 1, 2, 3);
    for (size_t j = 0; j < n; j += 4) {
        const size_t last = n - 1;
        const EarlySupport& a = iv[j];
        const EarlySupport& b = iv[j + 1 <= last ? j + 1 : last];
        const EarlySupport& c = iv[j + 2 <= last ? j + 2 : last];
        const EarlySupport& d = iv[j + 3 <= last ? j + 3 : last];
        __m256d t0, t1, tc, h2;
        transpose4(_mm256_loadu_pd(&a.t0), _mm256_loadu_pd(&b.t0), _mm256_loadu_pd(&c.t0),
                   _mm256_loadu_pd(&d.t0), t0, t1, tc, h2);
        const __m256d invR2 = _mm256_setr_pd(L.invSupport2[a.slot], L.invSupport2[b.slot],
                                             L.invSupport2[c.slot], L.invSupport2[d.slot]);
        const __m256d strength = _mm256_cvtps_pd(_mm_setr_ps(
            L.strength[a.slot], L.strength[b.slot], L.strength[c.slot], L.strength[d.slot]));
        const __m256d c2 =
            _mm256_setr_pd(L.core2[a.slot], L.core2[b.slot], L.core2[c.slot], L.core2[d.slot]);
        // Lanes past n (repeats of the last support) add nothing.
        const __m256d valid =
            _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(int64_t(n - j)), laneIds));
        // The tracer's reach, quartic terms (kernelTerms), event and core bound.
        const __m256d e = _mm256_sub_pd(stdMin(stdMax(tc, t0), stdMin(t1, tsv)), tc);
        const __m256d u = stdMax(
            _mm256_sub_pd(one, _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(e, e), h2), invR2)), zero);
        const __m256d reach = _mm256_mul_pd(_mm256_mul_pd(strength, u), u);
        const __m256d s =
            _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(t1, tsv, _CMP_GT_OQ), valid), strength);
        const __m256d ek = _mm256_sub_pd(tsv, tc);
        const __m256d al =
            _mm256_sub_pd(one, _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(ek, ek), h2), invR2));
        const __m256d be = _mm256_mul_pd(_mm256_mul_pd(minusTwo, ek), invR2);
        const __m256d ga = _mm256_xor_pd(invR2, sign);
        const __m256d s2 = _mm256_mul_pd(s, two);
        p0 = _mm256_add_pd(p0, _mm256_mul_pd(_mm256_mul_pd(s, al), al));
        p1 = _mm256_add_pd(p1, _mm256_mul_pd(_mm256_mul_pd(s2, al), be));
        p2 = _mm256_add_pd(
            p2, _mm256_mul_pd(s, _mm256_add_pd(_mm256_mul_pd(be, be),
                                               _mm256_mul_pd(_mm256_mul_pd(two, al), ga))));
        p3 = _mm256_add_pd(p3, _mm256_mul_pd(_mm256_mul_pd(s2, be), ga));
        p4 = _mm256_add_pd(p4, _mm256_mul_pd(_mm256_mul_pd(s, ga), ga));
        reachSum = _mm256_add_pd(reachSum, _mm256_and_pd(valid, reach));
        const __m256d event = _mm256_blendv_pd(t0, t1, _mm256_cmp_pd(t1, tsv, _CMP_LE_OQ));
        lastEvent = stdMax(lastEvent, _mm256_and_pd(valid, event));
        const __m256d tCore =
            stdMax(_mm256_sub_pd(tc, _mm256_sqrt_pd(stdMax(_mm256_sub_pd(c2, h2), zero))), zero);
        const __m256d padded =
            _mm256_add_pd(tCore, _mm256_mul_pd(pad, _mm256_add_pd(tCore, radius)));
        const __m256d entered = _mm256_and_pd(valid, _mm256_cmp_pd(h2, c2, _CMP_LT_OQ));
        bound = stdMin(bound, _mm256_blendv_pd(before, padded, entered));
    }
    alignas(32) double ev[4], bd[4];
    _mm256_store_pd(ev, lastEvent);
    _mm256_store_pd(bd, bound);
    out.reachSum = laneSum(reachSum);
    out.lastEvent = std::max(std::max(ev[0], ev[1]), std::max(ev[2], ev[3]));
    out.bound = std::min(std::min(bd[0], bd[1]), std::min(bd[2], bd[3]));
    out.quartic[0] = laneSum(p0);
    out.quartic[1] = laneSum(p1);
    out.quartic[2] = laneSum(p2);
    out.quartic[3] = laneSum(p3);
    out.quartic[4] = laneSum(p4);
}

bool cpuHasAvx2() {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}

bool cpuHasAvx512Sums() {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512vl");
}
#endif

} // namespace

bool packedKernelSums() {
    static const bool packed = [] {
        const char* v = std::getenv("K10_SWEEP_SCALAR");
        if (v != nullptr && v[0] == '1')
            return false;
#if K10_SUMS_AVX512
        return cpuHasAvx512Sums();
#else
        return false;
#endif
    }();
    return packed;
}

bool packedEarlySums() {
    static const bool packed = [] {
        const char* v = std::getenv("K10_SWEEP_SCALAR");
        if (v != nullptr && v[0] == '1')
            return false;
#if K10_SUMS_AVX512
        return cpuHasAvx2();
#else
        return false;
#endif
    }();
    return packed;
}

void summariseEarlyPacked(const PreparedLevel& L, const EarlySupport* ivals, size_t n, double ts,
                          EarlySums& out) {
#if K10_SUMS_AVX512
    earlySumsAvx2(L, ivals, n, ts, out);
#else
    (void)L, (void)ivals, (void)n, (void)ts, (void)out;
#endif
}

void addQuarticSums(const PreparedLevel& L, const SweepEvent* active, size_t n,
                    const EarlySupport* ivals, double tcur, const double scale[5],
                    uint64_t sums[5]) {
#if K10_SUMS_AVX512
    quarticSumsAvx512(L, active, n, ivals, tcur, scale, sums);
#else
    (void)L, (void)active, (void)n, (void)ivals, (void)tcur, (void)scale, (void)sums;
#endif
}

void addGradientSums(const PreparedLevel& L, const SweepEvent* active, size_t n,
                     const EarlySupport* ivals, const Vec3& p, double scale, uint64_t sums[3]) {
#if K10_SUMS_AVX512
    gradientSumsAvx512(L, active, n, ivals, p, scale, sums);
#else
    (void)L, (void)active, (void)n, (void)ivals, (void)p, (void)scale, (void)sums;
#endif
}

} // namespace k10

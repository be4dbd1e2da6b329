#include "k10/render/detail/beam_scan.hpp"

#include "double2.hpp"
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define K10_SCAN_AVX2 1
#endif

namespace k10 {
namespace {

// The ray tracer's closestApproach and acceptSupport's entry and exit, operation for operation
// (same bits), two lanes at a time.
ScanCounts scanPairs(const BeamLanes& B, size_t j, const double dir[3], double ts, double farFrom,
                     const ScanOutput& out) {
    const Double2 dx = Double2::splat(dir[0]), dy = Double2::splat(dir[1]),
                  dz = Double2::splat(dir[2]);
    const Double2 tsv = Double2::splat(ts), farv = Double2::splat(farFrom),
                  zero = Double2::splat(0.0);
    size_t nEarly = 0, nLate = 0, nFar = 0;
    for (; j < B.count && B.key[j] < ts; j += 4) {
        for (size_t k = 0; k < 4; k += 2) {
            const size_t c = j + k;
            const Double2 ox = Double2::load(B.ox + c), oy = Double2::load(B.oy + c),
                          oz = Double2::load(B.oz + c), r2 = Double2::load(B.r2 + c);
            const Double2 tc = ox * dx + oy * dy + oz * dz;
            const Double2 px = ox - tc * dx, py = oy - tc * dy, pz = oz - tc * dz;
            const Double2 h2 = px * px + py * py + pz * pz;
            const Mask2 crossed = h2 < r2;
            const Double2 half = sqrt(max(r2 - h2, zero));
            const Double2 t0raw = tc - half, t1 = tc + half;
            const unsigned lateBits = laneBits(crossed & (t0raw >= tsv) & (t0raw < farv));
            const unsigned farBits = laneBits(crossed & (t0raw >= tsv) & (t0raw >= farv));
            const unsigned earlyBits = laneBits(crossed & (t0raw < tsv) & (t1 > zero));
            const Double2 t0 = max(t0raw, zero);
            double t0s[2], t1s[2], tcs[2], h2s[2], halves[2];
            t0.store(t0s);
            t1.store(t1s);
            tc.store(tcs);
            h2.store(h2s);
            half.store(halves);
            for (unsigned l = 0; l < 2; ++l) {
                const uint32_t slot = B.slot[c + l];
                out.early[nEarly] = {t0s[l], t1s[l], tcs[l], h2s[l], slot};
                nEarly += (earlyBits >> l) & 1;
                out.late[nLate] = {tcs[l], h2s[l], halves[l], slot};
                nLate += (lateBits >> l) & 1;
                out.far[nFar] = {tcs[l], h2s[l], halves[l], slot};
                nFar += (farBits >> l) & 1;
            }
        }
    }
    return {j, nEarly, nLate, nFar};
}

#if K10_SCAN_AVX2
// scanPairs four lanes at a time. Only intrinsics inside: nothing compiled for AVX2 here is
// shared with the rest of the program. max(zero, x) mirrors Double2's max(x, zero).
__attribute__((target("avx2"))) ScanCounts scanQuads(const BeamLanes& B, size_t j,
                                                     const double dir[3], double ts, double farFrom,
                                                     const ScanOutput& out) {
    const __m256d dx = _mm256_set1_pd(dir[0]), dy = _mm256_set1_pd(dir[1]),
                  dz = _mm256_set1_pd(dir[2]);
    const __m256d tsv = _mm256_set1_pd(ts), farv = _mm256_set1_pd(farFrom),
                  zero = _mm256_setzero_pd();
    size_t nEarly = 0, nLate = 0, nFar = 0;
    // In chunks: first the packed arithmetic of every block of the chunk (independent blocks,
    // so the square roots' latencies overlap), then the compaction, whose stores depend on the
    // running counts.
    constexpr size_t kChunk = 8;
    alignas(32) double t0s[kChunk][4], t1s[kChunk][4], tcs[kChunk][4], h2s[kChunk][4],
        halves[kChunk][4];
    unsigned earlyBits[kChunk], lateBits[kChunk], farBits[kChunk];
    while (j < B.count && B.key[j] < ts) {
        const size_t first = j;
        size_t blocks = 0;
        for (; blocks < kChunk && j < B.count && B.key[j] < ts; ++blocks, j += 4) {
            const __m256d ox = _mm256_loadu_pd(B.ox + j), oy = _mm256_loadu_pd(B.oy + j),
                          oz = _mm256_loadu_pd(B.oz + j), r2 = _mm256_loadu_pd(B.r2 + j);
            const __m256d tc = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(ox, dx), _mm256_mul_pd(oy, dy)), _mm256_mul_pd(oz, dz));
            const __m256d px = _mm256_sub_pd(ox, _mm256_mul_pd(tc, dx));
            const __m256d py = _mm256_sub_pd(oy, _mm256_mul_pd(tc, dy));
            const __m256d pz = _mm256_sub_pd(oz, _mm256_mul_pd(tc, dz));
            const __m256d h2 = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(px, px), _mm256_mul_pd(py, py)), _mm256_mul_pd(pz, pz));
            const __m256d crossed = _mm256_cmp_pd(h2, r2, _CMP_LT_OQ);
            const __m256d half = _mm256_sqrt_pd(_mm256_max_pd(zero, _mm256_sub_pd(r2, h2)));
            const __m256d t0raw = _mm256_sub_pd(tc, half), t1 = _mm256_add_pd(tc, half);
            const __m256d beyond = _mm256_and_pd(crossed, _mm256_cmp_pd(t0raw, tsv, _CMP_GE_OQ));
            lateBits[blocks] = unsigned(
                _mm256_movemask_pd(_mm256_and_pd(beyond, _mm256_cmp_pd(t0raw, farv, _CMP_LT_OQ))));
            farBits[blocks] = unsigned(
                _mm256_movemask_pd(_mm256_and_pd(beyond, _mm256_cmp_pd(t0raw, farv, _CMP_GE_OQ))));
            earlyBits[blocks] = unsigned(_mm256_movemask_pd(
                _mm256_and_pd(_mm256_and_pd(crossed, _mm256_cmp_pd(t0raw, tsv, _CMP_LT_OQ)),
                              _mm256_cmp_pd(t1, zero, _CMP_GT_OQ))));
            _mm256_store_pd(t0s[blocks], _mm256_max_pd(zero, t0raw));
            _mm256_store_pd(t1s[blocks], t1);
            _mm256_store_pd(tcs[blocks], tc);
            _mm256_store_pd(h2s[blocks], h2);
            _mm256_store_pd(halves[blocks], half);
        }
        for (size_t b = 0; b < blocks; ++b)
            for (unsigned l = 0; l < 4; ++l) {
                const uint32_t slot = B.slot[first + 4 * b + l];
                out.early[nEarly] = {t0s[b][l], t1s[b][l], tcs[b][l], h2s[b][l], slot};
                nEarly += (earlyBits[b] >> l) & 1;
                out.late[nLate] = {tcs[b][l], h2s[b][l], halves[b][l], slot};
                nLate += (lateBits[b] >> l) & 1;
                out.far[nFar] = {tcs[b][l], h2s[b][l], halves[b][l], slot};
                nFar += (farBits[b] >> l) & 1;
            }
    }
    return {j, nEarly, nLate, nFar};
}

bool cpuHasAvx2() {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}
#endif

} // namespace

ScanCounts scanBeforeDepthPairs(const BeamLanes& beam, size_t first, const double dir[3], double ts,
                                double farFrom, const ScanOutput& out) {
    return scanPairs(beam, first, dir, ts, farFrom, out);
}

bool scanBeforeDepthQuads(const BeamLanes& beam, size_t first, const double dir[3], double ts,
                          double farFrom, const ScanOutput& out, ScanCounts& counts) {
#if K10_SCAN_AVX2
    if (cpuHasAvx2()) {
        counts = scanQuads(beam, first, dir, ts, farFrom, out);
        return true;
    }
#endif
    (void)beam, (void)first, (void)dir, (void)ts, (void)farFrom, (void)out, (void)counts;
    return false;
}

ScanCounts scanBeforeDepth(const BeamLanes& beam, size_t first, const double dir[3], double ts,
                           double farFrom, const ScanOutput& out) {
#if K10_SCAN_AVX2
    static const bool avx2 = cpuHasAvx2();
    if (avx2)
        return scanQuads(beam, first, dir, ts, farFrom, out);
#endif
    return scanPairs(beam, first, dir, ts, farFrom, out);
}

} // namespace k10

#pragma once
// Two doubles operated on together: SSE2 on x86-64, plain scalars elsewhere. Each operation
// rounds like its scalar counterpart, and min/max pick like std::min/std::max (the first
// argument on ties and NaN), so a packed loop gives the same bits as the scalar code it mirrors.
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace k10 {

#if defined(__SSE2__)

struct Double2 {
    __m128d v;
    static Double2 load(const double* p) { return {_mm_loadu_pd(p)}; }
    static Double2 splat(double x) { return {_mm_set1_pd(x)}; }
    static Double2 pair(double a, double b) { return {_mm_set_pd(b, a)}; } // lanes a, b
    void store(double* p) const { _mm_storeu_pd(p, v); }
};
// Lanes of a comparison: all ones where it holds.
struct Mask2 {
    __m128d v;
};

inline Double2 operator+(Double2 a, Double2 b) {
    return {_mm_add_pd(a.v, b.v)};
}
inline Double2 operator-(Double2 a, Double2 b) {
    return {_mm_sub_pd(a.v, b.v)};
}
inline Double2 operator*(Double2 a, Double2 b) {
    return {_mm_mul_pd(a.v, b.v)};
}
inline Double2 sqrt(Double2 a) {
    return {_mm_sqrt_pd(a.v)};
}
inline Double2 max(Double2 a, Double2 b) {
    return {_mm_max_pd(b.v, a.v)};
}
inline Double2 min(Double2 a, Double2 b) {
    return {_mm_min_pd(b.v, a.v)};
}
inline Mask2 operator<(Double2 a, Double2 b) {
    return {_mm_cmplt_pd(a.v, b.v)};
}
inline Mask2 operator<=(Double2 a, Double2 b) {
    return {_mm_cmple_pd(a.v, b.v)};
}
inline Mask2 operator>(Double2 a, Double2 b) {
    return {_mm_cmpgt_pd(a.v, b.v)};
}
inline Mask2 operator>=(Double2 a, Double2 b) {
    return {_mm_cmpge_pd(a.v, b.v)};
}
inline Mask2 operator&(Mask2 a, Mask2 b) {
    return {_mm_and_pd(a.v, b.v)};
}
inline Mask2 operator|(Mask2 a, Mask2 b) {
    return {_mm_or_pd(a.v, b.v)};
}
// m ? a : b, lane by lane.
inline Double2 select(Mask2 m, Double2 a, Double2 b) {
    return {_mm_or_pd(_mm_and_pd(m.v, a.v), _mm_andnot_pd(m.v, b.v))};
}
// Bit k set where lane k holds.
inline unsigned laneBits(Mask2 m) {
    return unsigned(_mm_movemask_pd(m.v));
}
inline double lane0(Double2 a) {
    return _mm_cvtsd_f64(a.v);
}
inline double lane1(Double2 a) {
    return _mm_cvtsd_f64(_mm_unpackhi_pd(a.v, a.v));
}

#else

struct Double2 {
    double x[2];
    static Double2 load(const double* p) { return {{p[0], p[1]}}; }
    static Double2 splat(double v) { return {{v, v}}; }
    static Double2 pair(double a, double b) { return {{a, b}}; }
    void store(double* p) const { p[0] = x[0], p[1] = x[1]; }
};
struct Mask2 {
    bool b[2];
};

inline Double2 operator+(Double2 a, Double2 b) {
    return {{a.x[0] + b.x[0], a.x[1] + b.x[1]}};
}
inline Double2 operator-(Double2 a, Double2 b) {
    return {{a.x[0] - b.x[0], a.x[1] - b.x[1]}};
}
inline Double2 operator*(Double2 a, Double2 b) {
    return {{a.x[0] * b.x[0], a.x[1] * b.x[1]}};
}
inline Double2 sqrt(Double2 a) {
    return {{std::sqrt(a.x[0]), std::sqrt(a.x[1])}};
}
inline Double2 max(Double2 a, Double2 b) {
    return {{a.x[0] < b.x[0] ? b.x[0] : a.x[0], a.x[1] < b.x[1] ? b.x[1] : a.x[1]}};
}
inline Double2 min(Double2 a, Double2 b) {
    return {{b.x[0] < a.x[0] ? b.x[0] : a.x[0], b.x[1] < a.x[1] ? b.x[1] : a.x[1]}};
}
inline Mask2 operator<(Double2 a, Double2 b) {
    return {{a.x[0] < b.x[0], a.x[1] < b.x[1]}};
}
inline Mask2 operator<=(Double2 a, Double2 b) {
    return {{a.x[0] <= b.x[0], a.x[1] <= b.x[1]}};
}
inline Mask2 operator>(Double2 a, Double2 b) {
    return {{a.x[0] > b.x[0], a.x[1] > b.x[1]}};
}
inline Mask2 operator>=(Double2 a, Double2 b) {
    return {{a.x[0] >= b.x[0], a.x[1] >= b.x[1]}};
}
inline Mask2 operator&(Mask2 a, Mask2 b) {
    return {{a.b[0] && b.b[0], a.b[1] && b.b[1]}};
}
inline Mask2 operator|(Mask2 a, Mask2 b) {
    return {{a.b[0] || b.b[0], a.b[1] || b.b[1]}};
}
inline Double2 select(Mask2 m, Double2 a, Double2 b) {
    return {{m.b[0] ? a.x[0] : b.x[0], m.b[1] ? a.x[1] : b.x[1]}};
}
inline unsigned laneBits(Mask2 m) {
    return unsigned(m.b[0]) | unsigned(m.b[1]) << 1;
}
inline double lane0(Double2 a) {
    return a.x[0];
}
inline double lane1(Double2 a) {
    return a.x[1];
}

#endif

} // namespace k10

#pragma once
// The lower envelope of parabolas f[i] + w2 (u - x_i)^2 over sites at increasing integer
// positions x_i (Felzenszwalb & Huttenlocher's linear scan), evaluated at integer u. One
// algorithm shared by the distance transform (contiguous runs of sites) and the medial axis's
// power labelling (sparse sites), so both round the same way.
#include <limits>

namespace k10::detail {

// position(i) gives x_i. For u in [uBegin, uEnd), best[u] = the site minimising the parabola.
// Scratch v and z hold count and count + 1 entries. count must be >= 1.
template <class Position>
inline void lowerEnvelope(Position position, const double* f, int count, double w2, int uBegin,
                          int uEnd, int* v, double* z, int* best) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    int k = 0;
    v[0] = 0;
    z[0] = -kInf;
    for (int q = 1; q < count; ++q) {
        const double xq = double(position(q)), fq = f[q] + w2 * xq * xq;
        double s;
        for (;;) {
            const double xp = double(position(v[k])), fp = f[v[k]] + w2 * xp * xp;
            s = (fq - fp) / (2.0 * w2 * (xq - xp));
            if (s > z[k] || k == 0)
                break;
            --k;
        }
        ++k;
        v[k] = q;
        z[k] = s;
    }
    z[k + 1] = kInf;
    int j = 0;
    for (int u = uBegin; u < uEnd; ++u) {
        while (z[j + 1] < double(u))
            ++j;
        // Near a crossing the rounded abscissa may name the wrong one of two neighbours: take the
        // smaller value of the two, so the result is the minimum of the exact expressions.
        int s = v[j];
        if (j < k) {
            const int t = v[j + 1];
            const double a = double(u - position(s)), b = double(u - position(t));
            if (f[t] + w2 * b * b < f[s] + w2 * a * a)
                s = t;
        }
        best[u] = s;
    }
}

} // namespace k10::detail

#include "k10/render/quartic_root.hpp"

#include <algorithm>
#include <cmath>

namespace k10 {
namespace {

inline double evalPoly(const double c[5], double t) {
    return (((c[4] * t + c[3]) * t + c[2]) * t + c[1]) * t + c[0];
}
inline double evalDeriv(const double c[5], double t) {
    return ((4.0 * c[4] * t + 3.0 * c[3]) * t + 2.0 * c[2]) * t + c[1];
}

int signChanges(const double b[5]) {
    int changes = 0;
    bool prevNeg = b[0] < 0;
    for (int i = 1; i < 5; ++i) {
        if (b[i] == 0)
            continue;
        const bool neg = b[i] < 0;
        if (neg != prevNeg)
            ++changes;
        prevNeg = neg;
    }
    return changes;
}

// Root bracketed in [lo, hi] with p(lo) < 0 <= p(hi): Newton steps kept inside the bracket,
// bisection when a step leaves it or stalls. The first guess is where the Bernstein control
// polygon b (on [lo, hi]) first crosses zero: close to the root, so Newton needs fewer steps
// than from the middle.
double polishRoot(const double c[5], const double b[5], double lo, double hi, double tolerance) {
    double u = 0.5;
    for (int k = 0; k < 4; ++k)
        if (b[k] < 0 && b[k + 1] >= 0) {
            u = (k + b[k] / (b[k] - b[k + 1])) * 0.25;
            break;
        }
    double t = lo + u * (hi - lo);
    if (!(t > lo && t < hi))
        t = 0.5 * (lo + hi);
    for (int it = 0; it < 64 && hi - lo > tolerance; ++it) {
        const double v = evalPoly(c, t);
        if (v < 0)
            lo = t;
        else
            hi = t;
        const double d = evalDeriv(c, t);
        double next = d != 0 ? t - v / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi))
            next = 0.5 * (lo + hi);
        if (std::fabs(next - t) < 0.25 * tolerance) {
            t = next;
            break;
        }
        t = next;
    }
    return std::clamp(t, lo, hi);
}

} // namespace

bool firstQuarticRoot(const double c[5], double width, double tolerance, double& root) {
    if (c[0] >= 0) {
        root = 0;
        return true;
    }
    // Bernstein coefficients on [0, width] (u = tau / width).
    const double w = width;
    const double a0 = c[0], a1 = c[1] * w, a2 = c[2] * w * w, a3 = c[3] * w * w * w,
                 a4 = c[4] * w * w * w * w;
    struct Piece {
        double b[5];
        double lo, hi; // in tau
    };
    Piece stack[64];
    int top = 0;
    stack[top++] = {{a0, a0 + a1 / 4.0, a0 + a1 / 2.0 + a2 / 6.0,
                     a0 + 0.75 * a1 + 0.5 * a2 + 0.25 * a3, a0 + a1 + a2 + a3 + a4},
                    0.0,
                    w};
    while (top > 0) {
        const Piece p = stack[--top];
        double bmax = p.b[0];
        for (int i = 1; i < 5; ++i)
            bmax = std::max(bmax, p.b[i]);
        if (bmax < 0)
            continue;      // the polynomial stays below the iso-value here
        if (p.b[0] >= 0) { // this piece starts on or above: its left end is the root
            root = p.lo;
            return true;
        }
        if (p.b[4] >= 0 && signChanges(p.b) == 1) {
            root = polishRoot(c, p.b, p.lo, p.hi, tolerance);
            return true;
        }
        if (p.hi - p.lo <= tolerance || top >= 62) {
            // A tangential touch (double root) narrowed to the tolerance: count it as a hit.
            root = 0.5 * (p.lo + p.hi);
            return true;
        }
        // de Casteljau split at the middle; push the right half first so the left is searched
        // first (we want the smallest root).
        const double* b = p.b;
        const double l1 = 0.5 * (b[0] + b[1]), m1 = 0.5 * (b[1] + b[2]), r1 = 0.5 * (b[2] + b[3]),
                     s1 = 0.5 * (b[3] + b[4]);
        const double l2 = 0.5 * (l1 + m1), m2 = 0.5 * (m1 + r1), r2 = 0.5 * (r1 + s1);
        const double l3 = 0.5 * (l2 + m2), m3 = 0.5 * (m2 + r2);
        const double mid = 0.5 * (l3 + m3);
        const double tm = 0.5 * (p.lo + p.hi);
        stack[top++] = {{mid, m3, r2, s1, b[4]}, tm, p.hi};
        stack[top++] = {{b[0], l1, l2, l3, mid}, p.lo, tm};
    }
    return false;
}

} // namespace k10

#include "k10/preprocess/pyramid/surface_probes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "k10/util/parallel_for.hpp"

namespace k10 {

ProbeLines ProbeLines::forArea(double area, size_t crossings, size_t families, unsigned seed) {
    ProbeLines L;
    families = std::max<size_t>(1, families);
    crossings = std::max<size_t>(1, crossings);
    L.spacing = std::sqrt(double(families) * std::max(area, 1e-300) / (2.0 * double(crossings)));
    // Spherical Fibonacci points on the half sphere z > 0 (z uniform: area-uniform directions);
    // lines are undirected, so the half sphere covers every direction once.
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (size_t k = 0; k < families; ++k) {
        const double z = (double(k) + 0.5) / double(families);
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = golden * double(k);
        const Vec3 d{r * std::cos(phi), r * std::sin(phi), z};
        // The plane's axes: the world axis least aligned with d, made orthogonal.
        const Vec3 a = std::fabs(d.x) <= std::fabs(d.y) && std::fabs(d.x) <= std::fabs(d.z)
                           ? Vec3{1, 0, 0}
                           : (std::fabs(d.y) <= std::fabs(d.z) ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
        const Vec3 e1 = normalize(cross(d, a));
        L.direction.push_back(d);
        L.e1.push_back(e1);
        L.e2.push_back(cross(d, e1));
        // Offsets from the R2 low-discrepancy sequence (another stretch of it per seed).
        const double n = double(k) + double(seed) * double(families);
        const double fu = 0.5 + n * 0.7548776662466927, fv = 0.5 + n * 0.5698402909980532;
        L.offsetU.push_back(fu - std::floor(fu));
        L.offsetV.push_back(fv - std::floor(fv));
    }
    return L;
}

namespace {

double evalPoly(const double* c, int n, double x) {
    double v = c[n];
    for (int i = n - 1; i >= 0; --i)
        v = v * x + c[i];
    return v;
}

// The root of c (degree n) in [lo, hi], where it changes sign (glo, ghi: its values at the ends):
// Illinois regula falsi, the bracket kept, to a bracket of 1e-13 of the span (bisection steps
// when the secant stalls).
double bracketRoot(const double* c, int n, double lo, double hi, double glo, double ghi) {
    const double tol = 1e-13 * (hi - lo);
    int side = 0;
    for (int it = 0; it < 200 && hi - lo > tol; ++it) {
        double x = lo + (hi - lo) * glo / (glo - ghi);
        if (!(x > lo && x < hi) || it % 8 == 7)
            x = 0.5 * (lo + hi);
        const double g = evalPoly(c, n, x);
        if (g == 0)
            return x;
        if ((g > 0) == (glo > 0)) {
            lo = x;
            glo = g;
            if (side == -1)
                ghi *= 0.5;
            side = -1;
        } else {
            hi = x;
            ghi = g;
            if (side == 1)
                glo *= 0.5;
            side = 1;
        }
    }
    return 0.5 * (lo + hi);
}

// The points of (0, L) where the polynomial c (degree n <= 4) changes sign, ascending: between
// consecutive sign changes of its derivative it is monotone, so each such piece holds at most one.
int signChanges(const double* c, int n, double L, double* roots) {
    if (n <= 0)
        return 0;
    double d[4];
    for (int i = 0; i < n; ++i)
        d[i] = double(i + 1) * c[i + 1];
    double x[6];
    x[0] = 0;
    const int m = 1 + signChanges(d, n - 1, L, x + 1);
    x[m] = L;
    int count = 0;
    double gl = evalPoly(c, n, x[0]);
    for (int p = 0; p < m; ++p) {
        const double gr = evalPoly(c, n, x[p + 1]);
        if ((gl >= 0) != (gr >= 0))
            roots[count++] = bracketRoot(c, n, x[p], x[p + 1], gl, gr);
        gl = gr;
    }
    return count;
}

struct LineBall {
    uint32_t id;
    double tc, h2, w; // position of the centre along the line, half chord^2, strength / R^4
};

struct Scratch {
    std::vector<std::pair<double, int>> events;
    std::vector<std::pair<double, double>> cores;
    std::vector<int> active, where;
    std::vector<uint32_t> ids;
};

// The crossings of one line (origin o, direction d) with f = eps, ascending along it.
void crossLine(const BlendField& field, const Vec3& o, const Vec3& d,
               const std::vector<LineBall>& balls, Scratch& sc, std::vector<SurfaceSample>& out) {
    const double eps = field.threshold();
    // Support ends: +(index + 1) enters, -(index + 1) leaves. Cores: where one ball alone
    // reaches eps (shrunk against rounding), so the field is inside whatever the others add; the
    // surface lies outside their union, which is all that is searched.
    auto& events = sc.events;
    auto& cores = sc.cores;
    events.clear();
    cores.clear();
    for (const LineBall& lb : balls) {
        const double hc2 = lb.h2 - std::sqrt(eps / lb.w);
        if (hc2 > 0) {
            const double hc = std::sqrt(hc2) * (1 - 1e-9);
            cores.push_back({lb.tc - hc, lb.tc + hc});
        }
    }
    std::sort(cores.begin(), cores.end());
    size_t merged = 0;
    for (size_t q = 0; q < cores.size(); ++q) {
        if (merged > 0 && cores[q].first <= cores[merged - 1].second)
            cores[merged - 1].second = std::max(cores[merged - 1].second, cores[q].second);
        else
            cores[merged++] = cores[q];
    }
    cores.resize(merged);
    // A ball whose chord lies inside the cores never meets the part searched (nor its points,
    // where its gradient is then zero): only the others are swept.
    auto& ids = sc.ids;
    ids.clear();
    for (size_t b = 0; b < balls.size(); ++b) {
        const LineBall& lb = balls[b];
        const double h = std::sqrt(lb.h2), lo = lb.tc - h, hi = lb.tc + h;
        auto it =
            std::upper_bound(cores.begin(), cores.end(), std::pair<double, double>{lo, 1e300});
        if (it != cores.begin() && std::prev(it)->second >= hi)
            continue;
        events.push_back({lo, int(b) + 1});
        events.push_back({hi, -(int(b) + 1)});
        ids.push_back(lb.id);
    }
    std::sort(events.begin(), events.end());
    auto& active = sc.active;
    auto& where = sc.where;
    active.clear();
    where.assign(balls.size(), -1);
    bool positive = false; // the side at the end of the part searched last (outside all: -)
    auto emit = [&](double t) {
        const Vec3 p = o + d * t;
        const Vec3 g = field.gradientOf(p, ids);
        if (length(g) > 0)
            out.push_back({p, normalize(-g)});
    };
    // [a, a + L] outside every core, under the active balls.
    auto search = [&](double a, double L) {
        if (active.empty()) {
            if (positive)
                emit(a);
            positive = false;
            return;
        }
        // f(a + x) - eps as a quartic in x: each term w (A - B x - x^2)^2 with
        // A = h^2 - (a - tc)^2 and B = 2 (a - tc).
        double c[5] = {-eps, 0, 0, 0, 0};
        for (int b : active) {
            const LineBall& lb = balls[size_t(b)];
            const double u = a - lb.tc, A = lb.h2 - u * u, B = 2 * u;
            c[0] += lb.w * A * A;
            c[1] += lb.w * (-2 * A * B);
            c[2] += lb.w * (B * B - 2 * A);
            c[3] += lb.w * (2 * B);
            c[4] += lb.w;
        }
        // Its Bernstein coefficients on [0, L] bound it (convex hull): a part that is all on
        // one side needs no root search.
        const double a1 = c[1] * L, a2 = c[2] * L * L, a3 = c[3] * L * L * L,
                     a4 = c[4] * L * L * L * L;
        const double bern[5] = {c[0], c[0] + a1 / 4, c[0] + a1 / 2 + a2 / 6,
                                c[0] + 0.75 * a1 + a2 / 2 + a3 / 4, c[0] + a1 + a2 + a3 + a4};
        const bool allIn = std::all_of(bern, bern + 5, [](double v) { return v >= 0; });
        const bool allOut = std::all_of(bern, bern + 5, [](double v) { return v < 0; });
        if (allIn || allOut) {
            if (allIn != positive)
                emit(a);
            positive = allIn;
            return;
        }
        if ((c[0] >= 0) != positive)
            emit(a);
        double roots[4];
        const int n = signChanges(c, 4, L, roots);
        for (int r = 0; r < n; ++r)
            emit(a + roots[r]);
        positive = evalPoly(c, 4, L) >= 0;
    };
    size_t core = 0;
    for (size_t e = 0; e < events.size();) {
        const double a = events[e].first;
        for (; e < events.size() && events[e].first == a; ++e) {
            const int code = events[e].second;
            const int b = std::abs(code) - 1;
            if (code > 0) {
                where[size_t(b)] = int(active.size());
                active.push_back(b);
            } else {
                const int at = where[size_t(b)];
                where[size_t(active.back())] = at;
                active[size_t(at)] = active.back();
                active.pop_back();
            }
        }
        if (e == events.size())
            break;
        const double bEnd = events[e].first;
        // The span [a, bEnd] less the cores.
        double x = a;
        while (x < bEnd) {
            while (core < cores.size() && cores[core].second <= x)
                ++core;
            if (core < cores.size() && cores[core].first <= x) {
                if (!positive)
                    emit(x);
                positive = true;
                x = std::min(bEnd, cores[core].second);
            } else {
                const double next = core < cores.size() ? std::min(bEnd, cores[core].first) : bEnd;
                if (next > x)
                    search(x, next - x);
                x = next;
            }
        }
    }
}

} // namespace

std::vector<SurfaceSample> probeBlendSurface(const BlendField& field, const ProbeLines& lines) {
    const size_t families = lines.families();
    std::vector<std::vector<SurfaceSample>> perFamily(families);
    const double s = lines.spacing;
    parallelFor(families, [&](size_t f0, size_t f1) {
        std::vector<uint32_t> start, hitBalls;
        std::vector<int64_t> range; // per ball: i0, i1, j0, j1
        std::vector<LineBall> balls;
        Scratch scratch;
        for (size_t f = f0; f < f1; ++f) {
            const Vec3 &d = lines.direction[f], &e1 = lines.e1[f], &e2 = lines.e2[f];
            const double ou = lines.offsetU[f], ov = lines.offsetV[f];
            // Line (i, j) passes through ((i + ou) s) e1 + ((j + ov) s) e2. The balls of each
            // line, in index order, by a counting sort over the lattice of lines that meet a
            // support's box.
            const size_t n = field.size();
            range.resize(4 * n);
            int64_t iMin = INT64_MAX, iMax = INT64_MIN, jMin = INT64_MAX, jMax = INT64_MIN;
            for (size_t b = 0; b < n; ++b) {
                const Vec3 c = field.centre(b);
                const double Rs = std::sqrt(field.support2(b)) / s;
                const double cu = dot(c, e1) / s - ou, cv = dot(c, e2) / s - ov;
                int64_t* r = range.data() + 4 * b;
                r[0] = int64_t(std::ceil(cu - Rs));
                r[1] = int64_t(std::floor(cu + Rs));
                r[2] = int64_t(std::ceil(cv - Rs));
                r[3] = int64_t(std::floor(cv + Rs));
                iMin = std::min(iMin, r[0]);
                iMax = std::max(iMax, r[1]);
                jMin = std::min(jMin, r[2]);
                jMax = std::max(jMax, r[3]);
            }
            if (iMin > iMax || jMin > jMax)
                continue;
            const int64_t nj = jMax - jMin + 1;
            const size_t lineCount = size_t((iMax - iMin + 1) * nj);
            auto meets = [&](size_t b, int64_t i, int64_t j) {
                const Vec3 c = field.centre(b);
                const double du = dot(c, e1) - (double(i) + ou) * s,
                             dv = dot(c, e2) - (double(j) + ov) * s;
                return du * du + dv * dv < field.support2(b);
            };
            start.assign(lineCount + 1, 0);
            for (int pass = 0; pass < 2; ++pass) {
                for (size_t b = 0; b < n; ++b) {
                    const int64_t* r = range.data() + 4 * b;
                    for (int64_t i = r[0]; i <= r[1]; ++i)
                        for (int64_t j = r[2]; j <= r[3]; ++j)
                            if (meets(b, i, j)) {
                                const size_t line = size_t((i - iMin) * nj + (j - jMin));
                                if (pass == 0)
                                    ++start[line + 1];
                                else
                                    hitBalls[start[line]++] = uint32_t(b);
                            }
                }
                if (pass == 0) {
                    for (size_t l = 0; l < lineCount; ++l)
                        start[l + 1] += start[l];
                    hitBalls.resize(start[lineCount]);
                } else {
                    // start[l] is now line l's end: shift back to the starts.
                    for (size_t l = lineCount; l > 0; --l)
                        start[l] = start[l - 1];
                    start[0] = 0;
                }
            }
            std::vector<SurfaceSample>& out = perFamily[f];
            for (size_t line = 0; line < lineCount; ++line) {
                if (start[line] == start[line + 1])
                    continue;
                const int64_t i = iMin + int64_t(line) / nj, j = jMin + int64_t(line) % nj;
                const Vec3 o = e1 * ((double(i) + ou) * s) + e2 * ((double(j) + ov) * s);
                balls.clear();
                for (uint32_t h = start[line]; h < start[line + 1]; ++h) {
                    const uint32_t b = hitBalls[h];
                    const Vec3 c = field.centre(b);
                    const double tc = dot(c, d); // o is normal to d
                    const double du = dot(c, e1) - (double(i) + ou) * s,
                                 dv = dot(c, e2) - (double(j) + ov) * s;
                    const double rho2 = du * du + dv * dv;
                    const double R2 = field.support2(b);
                    const double h2 = R2 - rho2;
                    if (!(h2 > 0))
                        continue;
                    balls.push_back({b, tc, h2, field.strength(b) / (R2 * R2)});
                }
                crossLine(field, o, d, balls, scratch, out);
            }
        }
    });
    size_t total = 0;
    for (const auto& v : perFamily)
        total += v.size();
    std::vector<SurfaceSample> all;
    all.reserve(total);
    for (auto& v : perFamily)
        all.insert(all.end(), v.begin(), v.end());
    return all;
}

} // namespace k10

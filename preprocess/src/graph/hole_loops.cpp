#include "k10/preprocess/graph/hole_loops.hpp"

#include <algorithm>
#include <numeric>

#include "k10/util/parallel_for.hpp"
#include "k10/util/vec3.hpp"

namespace k10 {
namespace {

Vec3 centreOf(const BallSet& b, uint32_t i) {
    return {b.x[i], b.y[i], b.z[i]};
}

// Symmetric difference of two sorted index vectors (addition over GF(2)).
void xorInto(std::vector<uint32_t>& v, const std::vector<uint32_t>& w, std::vector<uint32_t>& tmp) {
    tmp.clear();
    std::set_symmetric_difference(v.begin(), v.end(), w.begin(), w.end(), std::back_inserter(tmp));
    v.swap(tmp);
}

} // namespace

bool ballsShareAPoint(const BallSet& balls, uint32_t a, uint32_t b, uint32_t c) {
    const uint32_t id[3] = {a, b, c};
    Vec3 cen[3];
    double r2[3];
    for (int t = 0; t < 3; ++t) {
        cen[t] = centreOf(balls, id[t]);
        r2[t] = double(balls.radius[id[t]]) * balls.radius[id[t]];
    }
    // Power distance f_t(x) = |x - c_t|^2 - r_t^2; the balls share a point iff min_x max_t f_t < 0.
    // All f_t have the same Hessian, so the minimiser has an active set of 1, 2 or 3 balls and is
    // one of the seven candidates below; every candidate is a valid witness when max f < 0.
    auto worst = [&](const Vec3& x) {
        double m = -1e300;
        for (int t = 0; t < 3; ++t) {
            const Vec3 d = x - cen[t];
            m = std::max(m, dot(d, d) - r2[t]);
        }
        return m;
    };
    for (int t = 0; t < 3; ++t)
        if (worst(cen[t]) < 0)
            return true;
    // Radical plane of (i, j): 2 (c_j - c_i) . x = |c_j|^2 - |c_i|^2 - r_j^2 + r_i^2.
    auto planeRhs = [&](int i, int j) {
        return 0.5 * (dot(cen[j], cen[j]) - dot(cen[i], cen[i]) - r2[j] + r2[i]);
    };
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j) {
            const Vec3 n = cen[j] - cen[i];
            const double nn = dot(n, n);
            if (nn <= 0)
                continue;
            const double t = (planeRhs(i, j) - dot(n, cen[i])) / nn;
            if (worst(cen[i] + n * t) < 0)
                return true;
        }
    // Radical axis: x = c0 + s n1 + t n2 with n1.x = h1, n2.x = h2.
    const Vec3 n1 = cen[1] - cen[0], n2 = cen[2] - cen[0];
    const double a11 = dot(n1, n1), a12 = dot(n1, n2), a22 = dot(n2, n2);
    const double det = a11 * a22 - a12 * a12;
    if (det > 1e-12 * a11 * a22) {
        const double b1 = planeRhs(0, 1) - dot(n1, cen[0]), b2 = planeRhs(0, 2) - dot(n2, cen[0]);
        const double s = (b1 * a22 - b2 * a12) / det, t = (a11 * b2 - a12 * b1) / det;
        if (worst(cen[0] + n1 * s + n2 * t) < 0)
            return true;
    }
    return false;
}

HoleLoops findHoleLoops(const BallSet& balls, const OverlapGraph& g,
                        const std::vector<uint8_t>& inTree) {
    HoleLoops out;
    const size_t m = g.edgeCount();
    // Generator index of each non-tree edge: rank in the preference order (weight, then id).
    std::vector<uint32_t> candidates;
    for (size_t e = 0; e < m; ++e)
        if (!inTree[e])
            candidates.push_back(uint32_t(e));
    std::stable_sort(candidates.begin(), candidates.end(),
                     [&](uint32_t a, uint32_t b) { return g.weight[a] < g.weight[b]; });
    constexpr uint32_t kTree = UINT32_MAX;
    std::vector<uint32_t> gen(m, kTree);
    for (size_t r = 0; r < candidates.size(); ++r)
        gen[candidates[r]] = uint32_t(r);
    if (candidates.empty())
        return out;

    std::vector<std::vector<uint32_t>> pivot(candidates.size());
    std::vector<uint32_t> vec, tmp;
    // Common neighbours c of a and b, with the edge ids (a,c) and (b,c).
    auto forCommon = [&](uint32_t a, uint32_t b, auto&& fn) {
        uint32_t q = g.offset[a], r = g.offset[b];
        const uint32_t qe = g.offset[a + 1], re = g.offset[b + 1];
        while (q < qe && r < re) {
            const uint32_t ca = g.adjacency[q], cb = g.adjacency[r];
            if (ca < cb)
                ++q;
            else if (cb < ca)
                ++r;
            else {
                if (fn(ca, g.adjacencyEdge[q], g.adjacencyEdge[r]))
                    return;
                ++q;
                ++r;
            }
        }
    };
    // Peeling: a non-tree edge that spans a triangle of the nerve whose two other edges are
    // trivial (tree edges or already peeled) is itself a boundary: its unit vector lies in the
    // relation space, so it is a pivot of any reduction and can be settled without algebra.
    // This removes almost every candidate; only the survivors go through the full reduction.
    std::vector<uint8_t> trivial(inTree);
    std::vector<uint32_t> open(candidates);
    for (;;) {
        std::vector<uint8_t> peel(open.size(), 0);
        parallelFor(
            open.size(),
            [&](size_t b0, size_t b1) {
                for (size_t t = b0; t < b1; ++t) {
                    const uint32_t e = open[t], a = g.edgeA[e], b = g.edgeB[e];
                    forCommon(a, b, [&](uint32_t c, uint32_t eac, uint32_t ebc) {
                        if (!trivial[eac] || !trivial[ebc])
                            return false;
                        if (!ballsShareAPoint(balls, a, b, c))
                            return false;
                        peel[t] = 1;
                        return true;
                    });
                }
            },
            64);
        std::vector<uint32_t> still;
        for (size_t t = 0; t < open.size(); ++t) {
            if (peel[t]) {
                trivial[open[t]] = 1;
                pivot[gen[open[t]]] = {gen[open[t]]};
            } else
                still.push_back(open[t]);
        }
        const bool progress = still.size() < open.size();
        open.swap(still);
        if (!progress)
            break;
    }
    // Full GF(2) reduction of the triangles that contain a surviving candidate (the others only
    // involve settled generators, which are zero in homology).
    std::sort(open.begin(), open.end(), [&](uint32_t a, uint32_t b) { return gen[a] < gen[b]; });
    for (uint32_t e : open) {
        const uint32_t a = g.edgeA[e], b = g.edgeB[e];
        forCommon(a, b, [&](uint32_t c, uint32_t eac, uint32_t ebc) {
            if (!ballsShareAPoint(balls, a, b, c))
                return false;
            ++out.triangles;
            vec.clear();
            for (uint32_t x : {e, eac, ebc})
                if (!trivial[x])
                    vec.push_back(gen[x]);
            std::sort(vec.begin(), vec.end());
            while (!vec.empty()) {
                auto& col = pivot[vec.back()];
                if (col.empty()) {
                    col = vec;
                    break;
                }
                xorInto(vec, col, tmp);
            }
            return false;
        });
    }
    for (size_t r = 0; r < candidates.size(); ++r)
        if (pivot[r].empty())
            out.edges.push_back(candidates[r]);
    return out;
}

} // namespace k10

#include "k10/preprocess/pyramid/strength_fit.hpp"

#include <algorithm>
#include <cmath>

#include "k10/preprocess/export/blend_field.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"

namespace k10 {

SurfacePoints surfacePointsOf(const ReferenceSurface& reference, size_t maxPoints) {
    SurfacePoints out;
    const TriangleMesh& mesh = reference.mesh();
    const size_t n = mesh.triangles.size();
    const size_t stride = std::max<size_t>(1, (n + maxPoints - 1) / std::max<size_t>(1, maxPoints));
    for (size_t t = 0; t < n; t += stride) {
        const auto& tri = mesh.triangles[t];
        const Vec3 a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
        const double area = 0.5 * length(cross(b - a, c - a));
        if (!(area > 0))
            continue;
        out.p.push_back((a + b + c) * (1.0 / 3.0));
        out.w.push_back(area * double(stride));
    }
    return out;
}

BallSet fitStrengths(const BallSet& balls, double radiusFactor, double threshold,
                     const SurfacePoints& points, const StrengthFitOptions& options) {
    BallSet unit = balls;
    unit.strength.assign(balls.size(), 1.0f);
    const BlendField field(unit, radiusFactor, threshold);
    const size_t m = points.p.size(), n = balls.size();
    // Rows of A (CSR), each scaled by sqrt(w_j / mean w) so the points weigh by area.
    double meanW = 0;
    for (double w : points.w)
        meanW += w;
    meanW = m > 0 ? meanW / double(m) : 1.0;
    // A as CSR (rows in order, built in fixed chunks so the layout does not depend on the
    // threads) and its transpose, so both products run in parallel without races.
    const size_t chunks = std::min<size_t>(m, 256);
    std::vector<std::vector<uint32_t>> chunkCols(chunks);
    std::vector<std::vector<double>> chunkVals(chunks);
    std::vector<uint32_t> rowLen(m, 0);
    std::vector<double> rowScale(m);
    parallelFor(
        chunks,
        [&](size_t c0, size_t c1) {
            std::vector<uint32_t> ids;
            for (size_t c = c0; c < c1; ++c)
                for (size_t j = c * m / chunks; j < (c + 1) * m / chunks; ++j) {
                    field.ballsNear(points.p[j], points.p[j], ids);
                    rowScale[j] = std::sqrt(points.w[j] / meanW);
                    for (uint32_t i : ids) {
                        const double v = field.term(i, points.p[j]);
                        if (v > 0) {
                            chunkCols[c].push_back(i);
                            chunkVals[c].push_back(v * rowScale[j]);
                            ++rowLen[j];
                        }
                    }
                }
        },
        1);
    std::vector<size_t> rowStart(m + 1, 0);
    for (size_t j = 0; j < m; ++j)
        rowStart[j + 1] = rowStart[j] + rowLen[j];
    std::vector<uint32_t> cols;
    std::vector<double> vals;
    cols.reserve(rowStart[m]);
    vals.reserve(rowStart[m]);
    for (size_t c = 0; c < chunks; ++c) {
        cols.insert(cols.end(), chunkCols[c].begin(), chunkCols[c].end());
        vals.insert(vals.end(), chunkVals[c].begin(), chunkVals[c].end());
    }
    std::vector<size_t> colStart(n + 1, 0);
    for (uint32_t i : cols)
        ++colStart[i + 1];
    for (size_t i = 0; i < n; ++i)
        colStart[i + 1] += colStart[i];
    std::vector<uint32_t> tRows(cols.size());
    std::vector<double> tVals(cols.size());
    {
        std::vector<size_t> fill(colStart.begin(), colStart.end() - 1);
        for (size_t j = 0; j < m; ++j)
            for (size_t e = rowStart[j]; e < rowStart[j + 1]; ++e) {
                const size_t at = fill[cols[e]]++;
                tRows[at] = uint32_t(j);
                tVals[at] = vals[e];
            }
    }
    std::vector<double> diag(n, 0.0), rhs(n, 0.0);
    for (size_t i = 0; i < n; ++i)
        for (size_t e = colStart[i]; e < colStart[i + 1]; ++e) {
            diag[i] += tVals[e] * tVals[e];
            rhs[i] += tVals[e] * threshold * rowScale[tRows[e]];
        }
    double meanDiag = 0;
    size_t seen = 0;
    for (double d : diag)
        if (d > 0) {
            meanDiag += d;
            ++seen;
        }
    meanDiag = seen > 0 ? meanDiag / double(seen) : 1.0;
    const double lambda2 = options.regularisation * meanDiag;
    for (size_t i = 0; i < n; ++i)
        rhs[i] += lambda2;
    // y = (A^T A + lambda^2 I) x; every sum in a fixed order: the same bits on any thread count.
    std::vector<double> ax(m);
    auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
        parallelFor(
            m,
            [&](size_t j0, size_t j1) {
                for (size_t j = j0; j < j1; ++j) {
                    double s = 0;
                    for (size_t e = rowStart[j]; e < rowStart[j + 1]; ++e)
                        s += vals[e] * x[cols[e]];
                    ax[j] = s;
                }
            },
            1024);
        parallelFor(
            n,
            [&](size_t i0, size_t i1) {
                for (size_t i = i0; i < i1; ++i) {
                    double s = lambda2 * x[i];
                    for (size_t e = colStart[i]; e < colStart[i + 1]; ++e)
                        s += tVals[e] * ax[tRows[e]];
                    y[i] = s;
                }
            },
            128);
    };
    // Conjugate gradients from s = 1, Jacobi-preconditioned, on the balls not held at a bound;
    // a ball whose solution leaves [minStrength, maxStrength] is then held at that bound and the
    // others solved again (a few rounds of an active set: the bounds matter, a ball the least
    // squares want negative otherwise swells the surface).
    std::vector<double> x(n, 1.0), r(n), z(n), p(n), q(n), precond(n);
    std::vector<uint8_t> held(n, 0);
    for (size_t i = 0; i < n; ++i)
        precond[i] = 1.0 / (diag[i] + lambda2);
    for (int round = 0; round < options.rounds; ++round) {
        apply(x, q);
        double rz = 0;
        for (size_t i = 0; i < n; ++i) {
            r[i] = held[i] ? 0.0 : rhs[i] - q[i];
            z[i] = precond[i] * r[i];
            p[i] = z[i];
            rz += r[i] * z[i];
        }
        for (int it = 0; it < options.iterations && rz > 0; ++it) {
            apply(p, q);
            double pq = 0;
            for (size_t i = 0; i < n; ++i)
                if (!held[i])
                    pq += p[i] * q[i];
            if (!(pq > 0))
                break;
            const double alpha = rz / pq;
            double rzNext = 0;
            for (size_t i = 0; i < n; ++i) {
                if (held[i])
                    continue;
                x[i] += alpha * p[i];
                r[i] -= alpha * q[i];
                z[i] = precond[i] * r[i];
                rzNext += r[i] * z[i];
            }
            const double beta = rzNext / rz;
            rz = rzNext;
            for (size_t i = 0; i < n; ++i)
                p[i] = held[i] ? 0.0 : z[i] + beta * p[i];
        }
        size_t newlyHeld = 0;
        for (size_t i = 0; i < n; ++i) {
            if (held[i])
                continue;
            if (x[i] < options.minStrength || x[i] > options.maxStrength) {
                x[i] = std::clamp(x[i], double(options.minStrength), double(options.maxStrength));
                held[i] = 1;
                ++newlyHeld;
            }
        }
        if (newlyHeld == 0)
            break;
    }
    size_t atBound = 0;
    for (uint8_t h : held)
        atBound += h;
    spdlog::debug("strength fit k {:.3f}: {} points, {} balls, {} nonzeros, {} at a bound",
                  radiusFactor, m, n, vals.size(), atBound);
    BallSet out = balls;
    out.strength.resize(n);
    for (size_t i = 0; i < n; ++i)
        out.strength[i] = std::clamp(float(x[i]), options.minStrength, options.maxStrength);
    return out;
}

} // namespace k10

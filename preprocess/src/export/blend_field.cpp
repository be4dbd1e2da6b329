#include "k10/preprocess/export/blend_field.hpp"

#include <algorithm>
#include <cmath>

#include "k10/model/blob_kernel.hpp"

namespace k10 {

BlendField::BlendField(const BallSet& balls, double radiusFactor, double threshold)
    : eps_(threshold) {
    const size_t n = balls.size();
    cx_.resize(n);
    cy_.resize(n);
    cz_.resize(n);
    r2_.resize(n);
    s_.resize(n);
    core2_.resize(n);
    lo_ = {1e300, 1e300, 1e300};
    hi_ = {-1e300, -1e300, -1e300};
    for (size_t i = 0; i < n; ++i) {
        cx_[i] = balls.x[i];
        cy_[i] = balls.y[i];
        cz_[i] = balls.z[i];
        const double R = radiusFactor * double(balls.radius[i]);
        r2_[i] = R * R;
        s_[i] = balls.strength.empty() ? 1.0 : double(balls.strength[i]);
        // Core: where s (1 - d^2/R^2)^2 >= eps, shrunk by 1e-9 against rounding.
        const double iso = isolatedBlobRadius(R, s_[i], threshold);
        core2_[i] = iso * iso * (1 - 1e-9);
        lo_ = vmin(lo_, Vec3{cx_[i] - R, cy_[i] - R, cz_[i] - R});
        hi_ = vmax(hi_, Vec3{cx_[i] + R, cy_[i] + R, cz_[i] + R});
    }
    if (n == 0)
        return;
    // A uniform grid of cells over the supports' box, about four cells per ball; each ball is
    // listed in every cell its support's box meets.
    const Vec3 ext = hi_ - lo_;
    cell_ = std::max(std::cbrt(ext.x * ext.y * ext.z / (4.0 * double(n))), 1e-9 * length(ext));
    for (int a = 0; a < 3; ++a)
        cells_[size_t(a)] = std::clamp<int64_t>(int64_t(std::ceil(ext[a] / cell_)), 1, 4096);
    ballCellLo_.resize(3 * n);
    std::vector<int64_t> hiCell(3 * n);
    const size_t cellCount = size_t(cells_[0] * cells_[1] * cells_[2]);
    cellStart_.assign(cellCount + 1, 0);
    for (size_t i = 0; i < n; ++i) {
        const double R = std::sqrt(r2_[i]);
        const double c[3] = {cx_[i], cy_[i], cz_[i]};
        for (int a = 0; a < 3; ++a) {
            ballCellLo_[3 * i + size_t(a)] = cellOf(a, c[a] - R);
            hiCell[3 * i + size_t(a)] = cellOf(a, c[a] + R);
        }
        forEachCell(ballCellLo_.data() + 3 * i, hiCell.data() + 3 * i,
                    [&](size_t cell) { ++cellStart_[cell + 1]; });
    }
    for (size_t c = 0; c < cellCount; ++c)
        cellStart_[c + 1] += cellStart_[c];
    cellBalls_.resize(cellStart_[cellCount]);
    std::vector<uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (size_t i = 0; i < n; ++i)
        forEachCell(ballCellLo_.data() + 3 * i, hiCell.data() + 3 * i,
                    [&](size_t cell) { cellBalls_[fill[cell]++] = uint32_t(i); });
}

double BlendField::term(size_t i, const Vec3& p) const {
    const double dx = p.x - cx_[i], dy = p.y - cy_[i], dz = p.z - cz_[i];
    return blobKernel(dx * dx + dy * dy + dz * dz, r2_[i], s_[i]);
}

namespace {

// Calls span(b, j, i0, i1) for the samples [i0, i1] of row j inside ball b's sphere of squared
// radius rad2[b] in slice z (rows and ends with one sample of slack: callers test exactly).
template <class Span>
void forEachSliceSpan(const std::vector<double>& cx, const std::vector<double>& cy,
                      const std::vector<double>& cz, const std::vector<double>& rad2, double z,
                      double x0, double y0, double sx, double sy, int64_t nx, int64_t ny,
                      Span&& span) {
    for (size_t b = 0; b < cx.size(); ++b) {
        const double dz = z - cz[b];
        const double rem = rad2[b] - dz * dz;
        if (!(rem > 0))
            continue;
        const double rho = std::sqrt(rem);
        const int64_t j0 = std::max<int64_t>(0, int64_t(std::floor((cy[b] - rho - y0) / sy)) - 1);
        const int64_t j1 =
            std::min<int64_t>(ny - 1, int64_t(std::ceil((cy[b] + rho - y0) / sy)) + 1);
        for (int64_t j = j0; j <= j1; ++j) {
            const double dy = y0 + double(j) * sy - cy[b];
            const double remY = rem - dy * dy;
            if (!(remY > 0))
                continue;
            const double half = std::sqrt(remY);
            const int64_t i0 =
                std::max<int64_t>(0, int64_t(std::floor((cx[b] - half - x0) / sx)) - 1);
            const int64_t i1 =
                std::min<int64_t>(nx - 1, int64_t(std::ceil((cx[b] + half - x0) / sx)) + 1);
            if (i0 <= i1)
                span(b, j, i0, i1);
        }
    }
}

} // namespace

void BlendField::sampleSlice(double z, double x0, double y0, double sx, double sy, int64_t nx,
                             int64_t ny, double* out) const {
    forEachSliceSpan(cx_, cy_, cz_, r2_, z, x0, y0, sx, sy, nx, ny,
                     [&](size_t b, int64_t j, int64_t i0, int64_t i1) {
                         const double py = y0 + double(j) * sy;
                         double* row = out + j * nx;
                         for (int64_t i = i0; i <= i1; ++i) {
                             const double v = term(b, {x0 + double(i) * sx, py, z});
                             if (v != 0)
                                 row[i] += v;
                         }
                     });
}

void BlendField::sampleSliceSigns(double z, double x0, double y0, double sx, double sy, int64_t nx,
                                  int64_t ny, double* g, uint8_t* core) const {
    const size_t n = size_t(nx * ny);
    std::fill(core, core + n, uint8_t(0));
    // Inside some ball's core its own term alone reaches eps, and the others only add: the
    // sample is inside whatever they are, so only the shells beyond the cores are summed.
    auto inCore = [&](size_t b, int64_t i, double py) {
        const double dx = x0 + double(i) * sx - cx_[b], dy = py - cy_[b], dz = z - cz_[b];
        return dx * dx + dy * dy + dz * dz < core2_[b];
    };
    // The exact run of a span inside ball b's core (first > last when empty).
    auto coreRun = [&](size_t b, int64_t i0, int64_t i1, double py, int64_t& first, int64_t& last) {
        first = i0;
        last = i1;
        while (first <= last && !inCore(b, first, py))
            ++first;
        while (last >= first && !inCore(b, last, py))
            --last;
    };
    forEachSliceSpan(cx_, cy_, cz_, core2_, z, x0, y0, sx, sy, nx, ny,
                     [&](size_t b, int64_t j, int64_t i0, int64_t i1) {
                         int64_t first, last;
                         coreRun(b, i0, i1, y0 + double(j) * sy, first, last);
                         if (first <= last)
                             std::fill(core + j * nx + first, core + j * nx + last + 1, uint8_t(1));
                     });
    std::fill(g, g + n, 0.0);
    auto add = [&](size_t b, double* row, const uint8_t* c, int64_t from, int64_t to, double py) {
        for (int64_t i = from; i <= to; ++i)
            if (!c[i])
                row[i] += term(b, {x0 + double(i) * sx, py, z});
    };
    forEachSliceSpan(
        cx_, cy_, cz_, r2_, z, x0, y0, sx, sy, nx, ny,
        [&](size_t b, int64_t j, int64_t i0, int64_t i1) {
            const double py = y0 + double(j) * sy;
            double* row = g + j * nx;
            const uint8_t* c = core + j * nx;
            // The ball's own core run is all flagged: skip it.
            int64_t first = 1, last = 0;
            const double dy = py - cy_[b], dz = z - cz_[b];
            const double rem = core2_[b] - dy * dy - dz * dz;
            if (rem > 0) {
                const double half = std::sqrt(rem);
                coreRun(b,
                        std::max<int64_t>(i0, int64_t(std::floor((cx_[b] - half - x0) / sx)) - 1),
                        std::min<int64_t>(i1, int64_t(std::ceil((cx_[b] + half - x0) / sx)) + 1),
                        py, first, last);
            }
            if (first > last) {
                add(b, row, c, i0, i1, py);
            } else {
                add(b, row, c, i0, first - 1, py);
                add(b, row, c, last + 1, i1, py);
            }
        });
    for (size_t s = 0; s < n; ++s)
        g[s] = core[s] ? 1.0 : g[s] - eps_;
}

bool BlendField::meets(uint32_t b, const Vec3& lo, const Vec3& hi) const {
    const double dx = std::max({lo.x - cx_[b], 0.0, cx_[b] - hi.x}),
                 dy = std::max({lo.y - cy_[b], 0.0, cy_[b] - hi.y}),
                 dz = std::max({lo.z - cz_[b], 0.0, cz_[b] - hi.z});
    return dx * dx + dy * dy + dz * dz < r2_[b];
}

void BlendField::keepNear(const std::vector<uint32_t>& ids, const Vec3& lo, const Vec3& hi,
                          std::vector<uint32_t>& kept) const {
    kept.clear();
    for (uint32_t b : ids)
        if (meets(b, lo, hi))
            kept.push_back(b);
}

void BlendField::ballsNear(const Vec3& lo, const Vec3& hi, std::vector<uint32_t>& ids) const {
    ids.clear();
    if (cellStart_.empty())
        return;
    int64_t c0[3], c1[3];
    for (int a = 0; a < 3; ++a) {
        c0[a] = cellOf(a, lo[a]);
        c1[a] = cellOf(a, hi[a]);
    }
    // A ball listed in several cells of the query is reported from the first of them only (the
    // cell at the low corner of its cells' overlap with the query's), so each once, in cell then
    // insertion order: the same query always lists the same balls in the same order.
    for (int64_t z = c0[2]; z <= c1[2]; ++z)
        for (int64_t y = c0[1]; y <= c1[1]; ++y)
            for (int64_t x = c0[0]; x <= c1[0]; ++x) {
                const size_t cell = size_t(x + cells_[0] * (y + cells_[1] * z));
                for (uint32_t s = cellStart_[cell]; s < cellStart_[cell + 1]; ++s) {
                    const uint32_t b = cellBalls_[s];
                    const int64_t here[3] = {x, y, z};
                    bool first = true;
                    for (int a = 0; a < 3 && first; ++a)
                        first = here[a] == std::max(c0[a], ballCellLo_[size_t(b) * 3 + size_t(a)]);
                    if (first && meets(b, lo, hi))
                        ids.push_back(b);
                }
            }
}

int64_t BlendField::cellOf(int a, double v) const {
    return std::clamp<int64_t>(int64_t(std::floor((v - lo_[a]) / cell_)), 0, cells_[size_t(a)] - 1);
}

double BlendField::valueOf(const Vec3& p, const std::vector<uint32_t>& ids) const {
    double f = 0;
    for (uint32_t i : ids) {
        const double v = term(i, p);
        if (v != 0)
            f += v;
    }
    return f;
}

Vec3 BlendField::gradientOf(const Vec3& p, const std::vector<uint32_t>& ids) const {
    Vec3 g;
    for (uint32_t i : ids) {
        const Vec3 d{p.x - cx_[i], p.y - cy_[i], p.z - cz_[i]};
        const double d2 = dot(d, d);
        if (d2 >= r2_[i])
            continue;
        const double u = 1.0 - d2 / r2_[i];
        g += d * (-4.0 * s_[i] * u / r2_[i]); // d/dp of s u^2
    }
    return g;
}

double BlendField::value(const Vec3& p) const {
    std::vector<uint32_t> ids;
    ballsNear(p, p, ids);
    return valueOf(p, ids);
}

Vec3 BlendField::gradient(const Vec3& p) const {
    std::vector<uint32_t> ids;
    ballsNear(p, p, ids);
    return gradientOf(p, ids);
}

} // namespace k10

#include "k10/preprocess/pyramid/reference_surface.hpp"

#include <algorithm>
#include <cmath>

#include "k10/preprocess/export/iso_surface.hpp"
#include "k10/util/parallel_for.hpp"

namespace k10 {
namespace {

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0)
        return a;
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3)
        return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return a + ab * (d1 / (d1 - d3));
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6)
        return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

} // namespace

ReferenceSurface::ReferenceSurface(TriangleMesh mesh) : mesh_(std::move(mesh)) {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    double edgeSum = 0;
    for (const auto& t : mesh_.triangles) {
        const Vec3 &a = mesh_.vertices[t[0]], &b = mesh_.vertices[t[1]], &c = mesh_.vertices[t[2]];
        const Vec3 n = cross(b - a, c - a);
        const double len = length(n);
        if (!(len > 0) || !std::isfinite(len))
            continue;
        tris_.push_back(t);
        normals_.push_back(n / len);
        area_ += 0.5 * len;
        edgeSum += length(b - a) + length(c - b) + length(a - c);
        lo = vmin(lo, vmin(a, vmin(b, c)));
        hi = vmax(hi, vmax(a, vmax(b, c)));
    }
    if (tris_.empty())
        return;
    // Cells of about one mean edge (queries lie near the surface: few rings), at most 512 along
    // the longest side.
    const Vec3 ext = hi - lo;
    const double longest = std::max({ext.x, ext.y, ext.z, 1e-12});
    cell_ = std::max(edgeSum / (3.0 * double(tris_.size())), longest / 512.0);
    lo_ = lo;
    for (int a = 0; a < 3; ++a)
        cells_[size_t(a)] = std::max<int64_t>(1, int64_t(std::ceil(ext[a] / cell_)) + 1);
    auto cellRange = [&](size_t t, int64_t c0[3], int64_t c1[3]) {
        const auto& tr = tris_[t];
        const Vec3 &a = mesh_.vertices[tr[0]], &b = mesh_.vertices[tr[1]],
                   &c = mesh_.vertices[tr[2]];
        const Vec3 tlo = vmin(a, vmin(b, c)), thi = vmax(a, vmax(b, c));
        for (int q = 0; q < 3; ++q) {
            c0[q] =
                std::clamp<int64_t>(int64_t((tlo[q] - lo_[q]) / cell_), 0, cells_[size_t(q)] - 1);
            c1[q] =
                std::clamp<int64_t>(int64_t((thi[q] - lo_[q]) / cell_), 0, cells_[size_t(q)] - 1);
        }
    };
    const size_t nc = size_t(cells_[0] * cells_[1] * cells_[2]);
    cellStart_.assign(nc + 1, 0);
    for (size_t t = 0; t < tris_.size(); ++t) {
        int64_t c0[3], c1[3];
        cellRange(t, c0, c1);
        for (int64_t z = c0[2]; z <= c1[2]; ++z)
            for (int64_t y = c0[1]; y <= c1[1]; ++y)
                for (int64_t x = c0[0]; x <= c1[0]; ++x)
                    ++cellStart_[size_t(x + cells_[0] * (y + cells_[1] * z)) + 1];
    }
    for (size_t c = 0; c < nc; ++c)
        cellStart_[c + 1] += cellStart_[c];
    cellTris_.resize(cellStart_[nc]);
    std::vector<uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (size_t t = 0; t < tris_.size(); ++t) {
        int64_t c0[3], c1[3];
        cellRange(t, c0, c1);
        for (int64_t z = c0[2]; z <= c1[2]; ++z)
            for (int64_t y = c0[1]; y <= c1[1]; ++y)
                for (int64_t x = c0[0]; x <= c1[0]; ++x)
                    cellTris_[fill[size_t(x + cells_[0] * (y + cells_[1] * z))]++] = uint32_t(t);
    }
}

ReferenceSurface ReferenceSurface::fromMesh(const TriangleMesh& mesh) {
    return ReferenceSurface(mesh);
}

ReferenceSurface ReferenceSurface::fromVolume(const BinaryVolume& object) {
    // Gaussian sigma = 1 voxel, truncated at 3 sigma, separable, on the grid padded by 4 voxels
    // of background so the iso-surface closes even where the object touches the grid's border.
    const GridGeometry& g = object.grid;
    const int64_t pad = 4;
    const int64_t nx = g.dims[0] + 2 * pad, ny = g.dims[1] + 2 * pad, nz = g.dims[2] + 2 * pad;
    std::vector<float> a(size_t(nx * ny * nz), 0.0f), b(a.size(), 0.0f);
    for (int64_t k = 0; k < g.dims[2]; ++k)
        for (int64_t j = 0; j < g.dims[1]; ++j)
            for (int64_t i = 0; i < g.dims[0]; ++i)
                a[size_t((i + pad) + nx * ((j + pad) + ny * (k + pad)))] =
                    object.at(i, j, k) ? 1.f : 0.f;
    float w[7];
    double wsum = 0;
    for (int d = -3; d <= 3; ++d)
        wsum += std::exp(-0.5 * d * d);
    for (int d = -3; d <= 3; ++d)
        w[d + 3] = float(std::exp(-0.5 * d * d) / wsum);
    const int64_t stride[3] = {1, nx, nx * ny};
    const int64_t dim[3] = {nx, ny, nz};
    for (int axis = 0; axis < 3; ++axis) {
        const std::vector<float>& src = axis == 1 ? b : a;
        std::vector<float>& dst = axis == 1 ? a : b;
        parallelFor(size_t(nz), [&](size_t k0, size_t k1) {
            for (int64_t k = int64_t(k0); k < int64_t(k1); ++k)
                for (int64_t j = 0; j < ny; ++j)
                    for (int64_t i = 0; i < nx; ++i) {
                        const int64_t idx[3] = {i, j, k};
                        const size_t at = size_t(i + nx * (j + ny * k));
                        float s = 0;
                        for (int d = -3; d <= 3; ++d) {
                            const int64_t q = idx[axis] + d;
                            if (q >= 0 && q < dim[axis])
                                s += w[d + 3] * src[size_t(int64_t(at) + d * stride[axis])];
                        }
                        dst[at] = s;
                    }
        });
    }
    const std::vector<float>& smooth = b; // x into b, y back into a, z into b
    SampleLattice L;
    L.origin = g.voxelCentre(-pad, -pad, -pad);
    L.step = g.spacing;
    L.dims = {nx, ny, nz};
    IsoSurfaceSource src;
    src.sample = [&](int64_t k, double* out) {
        const size_t n = size_t(nx * ny);
        for (size_t s = 0; s < n; ++s)
            out[s] = double(smooth[size_t(k) * n + s]) - 0.5;
    };
    auto valueAt = [&](const Vec3& p) {
        const int64_t i = std::llround((p.x - L.origin.x) / L.step[0]),
                      j = std::llround((p.y - L.origin.y) / L.step[1]),
                      k = std::llround((p.z - L.origin.z) / L.step[2]);
        return double(smooth[size_t(i + nx * (j + ny * k))]) - 0.5;
    };
    src.place = [&](const Vec3& in, const Vec3& out, Vec3& position, Vec3& normal) {
        const double gi = valueAt(in), go = valueAt(out);
        const double t = gi > go ? gi / (gi - go) : 0.5; // linear interpolation of the samples
        position = in + (out - in) * t;
        normal = normalize(out - in);
    };
    SurfaceMesh iso = extractIsoSurface(L, src, size_t(1) << 31);
    TriangleMesh mesh;
    mesh.vertices = std::move(iso.vertices);
    mesh.triangles = std::move(iso.triangles);
    return ReferenceSurface(std::move(mesh));
}

ReferenceSurface::Nearest ReferenceSurface::nearest(const Vec3& p) const {
    Nearest best;
    best.distance2 = 1e300;
    if (tris_.empty())
        return best;
    int64_t c[3];
    bool insideBox = true;
    for (int q = 0; q < 3; ++q) {
        const int64_t raw = int64_t(std::floor((p[q] - lo_[q]) / cell_));
        c[q] = std::clamp<int64_t>(raw, 0, cells_[size_t(q)] - 1);
        insideBox = insideBox && raw == c[q];
    }
    // Distance from p to the faces of its own cell, to bound the rings' distance tightly.
    double slack = cell_;
    if (insideBox)
        for (int q = 0; q < 3; ++q) {
            const double f = (p[q] - lo_[q]) / cell_ - double(c[q]);
            slack = std::min(slack, std::min(f, 1.0 - f) * cell_);
        }
    else
        slack = 0;
    const int64_t maxRing = std::max({cells_[0], cells_[1], cells_[2]});
    for (int64_t r = 0; r <= maxRing; ++r) {
        // Cells of ring r are at least r - 1 cells plus p's distance to its own cell's faces
        // away from p (from p's projection on the grid's box when p lies outside it, which is
        // no farther from any point of the box).
        const double bound = r == 0 ? 0.0 : double(r - 1) * cell_ + slack;
        if (best.distance2 < bound * bound)
            break;
        for (int64_t z = c[2] - r; z <= c[2] + r; ++z) {
            if (z < 0 || z >= cells_[2])
                continue;
            for (int64_t y = c[1] - r; y <= c[1] + r; ++y) {
                if (y < 0 || y >= cells_[1])
                    continue;
                const bool shellYZ = std::abs(z - c[2]) == r || std::abs(y - c[1]) == r;
                for (int64_t x = c[0] - r; x <= c[0] + r;
                     x += (shellYZ ? 1 : std::max<int64_t>(1, 2 * r))) {
                    if (x < 0 || x >= cells_[0])
                        continue;
                    const size_t cell = size_t(x + cells_[0] * (y + cells_[1] * z));
                    for (uint32_t s = cellStart_[cell]; s < cellStart_[cell + 1]; ++s) {
                        const auto& t = tris_[cellTris_[s]];
                        const Vec3 q = closestOnTriangle(
                            p, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]);
                        const Vec3 d = q - p;
                        const double d2 = dot(d, d);
                        // Ties go to the lowest triangle index: the same answer in any order.
                        if (d2 < best.distance2 ||
                            (d2 == best.distance2 && cellTris_[s] < best.triangle)) {
                            best.distance2 = d2;
                            best.triangle = cellTris_[s];
                            best.point = q;
                        }
                    }
                }
            }
        }
    }
    return best;
}

} // namespace k10

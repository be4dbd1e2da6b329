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
    for (const auto& t : mesh_.triangles) {
        const Vec3 &a = mesh_.vertices[t[0]], &b = mesh_.vertices[t[1]], &c = mesh_.vertices[t[2]];
        const Vec3 n = cross(b - a, c - a);
        const double len = length(n);
        if (!(len > 0) || !std::isfinite(len))
            continue;
        tris_.push_back(t);
        normals_.push_back(n / len);
        area_ += 0.5 * len;
    }
    if (tris_.empty())
        return;
    // Median splits of the centroids along the widest axis, four triangles a leaf; ties by
    // index, so the tree is the same on every run.
    const size_t n = tris_.size();
    std::vector<Vec3> tlo(n), thi(n), centroid(n);
    for (size_t t = 0; t < n; ++t) {
        const auto& tr = tris_[t];
        const Vec3 &a = mesh_.vertices[tr[0]], &b = mesh_.vertices[tr[1]],
                   &c = mesh_.vertices[tr[2]];
        tlo[t] = vmin(a, vmin(b, c));
        thi[t] = vmax(a, vmax(b, c));
        centroid[t] = (a + b + c) / 3.0;
    }
    order_.resize(n);
    for (size_t t = 0; t < n; ++t)
        order_[t] = uint32_t(t);
    nodes_.reserve(2 * (n / 2 + 1));
    nodes_.push_back({});
    struct Task {
        uint32_t node, first, count;
    };
    std::vector<Task> tasks{{0, 0, uint32_t(n)}};
    while (!tasks.empty()) {
        const Task task = tasks.back();
        tasks.pop_back();
        // Plain comparisons (the coordinates are finite): fmin/fmax are library calls, and this
        // loop runs over every triangle at every depth of the tree.
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        double clo[3] = {1e300, 1e300, 1e300}, chi[3] = {-1e300, -1e300, -1e300};
        for (uint32_t q = task.first; q < task.first + task.count; ++q) {
            const uint32_t t = order_[q];
            const Vec3 &a = tlo[t], &b = thi[t], &c = centroid[t];
            for (int k = 0; k < 3; ++k) {
                lo[k] = a[k] < lo[k] ? a[k] : lo[k];
                hi[k] = b[k] > hi[k] ? b[k] : hi[k];
                clo[k] = c[k] < clo[k] ? c[k] : clo[k];
                chi[k] = c[k] > chi[k] ? c[k] : chi[k];
            }
        }
        nodes_[task.node].lo = {lo[0], lo[1], lo[2]};
        nodes_[task.node].hi = {hi[0], hi[1], hi[2]};
        if (task.count <= 4) {
            nodes_[task.node].first = task.first;
            nodes_[task.node].count = task.count;
            continue;
        }
        const Vec3 ext{chi[0] - clo[0], chi[1] - clo[1], chi[2] - clo[2]};
        const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
        const auto begin = order_.begin() + task.first;
        const uint32_t half = task.count / 2;
        std::nth_element(begin, begin + half, begin + task.count, [&](uint32_t x, uint32_t y) {
            const double cx = centroid[x][axis], cy = centroid[y][axis];
            return cx != cy ? cx < cy : x < y;
        });
        const uint32_t left = uint32_t(nodes_.size());
        nodes_.push_back({});
        nodes_.push_back({});
        nodes_[task.node].first = left;
        nodes_[task.node].count = 0;
        tasks.push_back({left, task.first, half});
        tasks.push_back({left + 1, task.first + half, task.count - half});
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
    return nearest(p, UINT32_MAX);
}

ReferenceSurface::Nearest ReferenceSurface::nearest(const Vec3& p, uint32_t hint) const {
    Nearest best;
    best.distance2 = 1e300;
    if (tris_.empty())
        return best;
    if (hint < tris_.size()) {
        const auto& tr = tris_[hint];
        best.point = closestOnTriangle(p, mesh_.vertices[tr[0]], mesh_.vertices[tr[1]],
                                       mesh_.vertices[tr[2]]);
        best.distance2 = dot(best.point - p, best.point - p);
        best.triangle = hint;
    }
    auto boxDistance2 = [&](const Node& node) {
        const double dx = std::max({node.lo.x - p.x, 0.0, p.x - node.hi.x}),
                     dy = std::max({node.lo.y - p.y, 0.0, p.y - node.hi.y}),
                     dz = std::max({node.lo.z - p.z, 0.0, p.z - node.hi.z});
        return dx * dx + dy * dy + dz * dz;
    };
    // Nearer child first; a node farther than the best so far cannot hold a nearer point (an
    // equally near one may hold a lower index: ties go to the lowest triangle index, so the answer
    // is the same whatever the order of the search).
    std::pair<uint32_t, double> stack[128];
    int top = 0;
    stack[top++] = {0, boxDistance2(nodes_[0])};
    while (top > 0) {
        const auto [at, bound] = stack[--top];
        if (bound > best.distance2)
            continue;
        const Node& node = nodes_[at];
        if (node.count > 0) {
            for (uint32_t q = node.first; q < node.first + node.count; ++q) {
                const uint32_t t = order_[q];
                const auto& tr = tris_[t];
                const Vec3 c = closestOnTriangle(p, mesh_.vertices[tr[0]], mesh_.vertices[tr[1]],
                                                 mesh_.vertices[tr[2]]);
                const Vec3 d = c - p;
                const double d2 = dot(d, d);
                if (d2 < best.distance2 || (d2 == best.distance2 && t < best.triangle)) {
                    best.distance2 = d2;
                    best.triangle = t;
                    best.point = c;
                }
            }
            continue;
        }
        const double dl = boxDistance2(nodes_[node.first]),
                     dr = boxDistance2(nodes_[node.first + 1]);
        if (dl <= dr) {
            stack[top++] = {node.first + 1, dr};
            stack[top++] = {node.first, dl};
        } else {
            stack[top++] = {node.first, dl};
            stack[top++] = {node.first + 1, dr};
        }
    }
    return best;
}

} // namespace k10

// Voxelization by generalized winding numbers without evaluating them at every voxel.
//
// The winding number w only jumps across the surface (by exactly 1) and varies continuously
// elsewhere; on a closed mesh it is constant away from the surface. So:
//  1. Conservatively mark every 6-neighbour edge between voxel centres that a triangle crosses
//     (with a tolerance, so no crossing is lost to rounding: over-cutting is harmless).
//  2. Label the 6-connected regions of the uncut edge graph (runs along x + union-find).
//  3. Evaluate w once per region, at its first voxel (fast winding-number tree).
//  4. Open meshes: w varies inside a region near the boundary edges (holes) and across the
//     "soap film" w = 1/2 that spans them. Regions that touch a zone around boundary edges, or
//     whose samples on a coarse lattice disagree with their seed, are resolved per 4^3 block: a
//     block without surface or boundary whose 8 corner values agree clearly is filled, the others
//     are evaluated voxel by voxel. Regions whose seed lies on the surface (w near 1/2) are
//     evaluated voxel by voxel too.
// Inside is |w| >= 1/2, so a consistently inverted mesh gives the same solid.
#include "k10/preprocess/voxel/mesh_voxelizer.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <spdlog/spdlog.h>

#include "k10/preprocess/support/progress.hpp"
#include "k10/preprocess/voxel/winding_number.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

namespace k10 {

namespace {

constexpr double kEps = 1e-6;          // crossing tolerance, voxel units
constexpr uint8_t kCut[3] = {1, 2, 4}; // edge from the voxel to its +x / +y / +z neighbour is cut
constexpr uint8_t kZone = 8;           // voxel close to a boundary edge of an open mesh
constexpr int kBlock = 4;
constexpr double kZoneRadius = 3.0;     // voxels
constexpr double kTreeError = 0.02;     // bound on the fast winding number's error (beta = 2)
constexpr double kSeedAmbiguity = 0.25; // seed this close to 1/2: resolve voxel by voxel
constexpr double kCornerMargin = 0.1;   // lattice values this close to 1/2 are not trusted
constexpr double kDegenerateProjection = 1e-3;

inline double ambiguity(double w) {
    return std::fabs(std::fabs(w) - 0.5);
}
inline uint8_t side(double w) {
    return std::fabs(w) >= 0.5 ? 1 : 0;
}

struct Dims {
    int64_t n[3];
    size_t index(int64_t i, int64_t j, int64_t k) const {
        return size_t(i) + size_t(n[0]) * (size_t(j) + size_t(n[1]) * size_t(k));
    }
    size_t count() const { return size_t(n[0]) * size_t(n[1]) * size_t(n[2]); }
};

inline void atomicOr(uint8_t& byte, uint8_t bits) {
    std::atomic_ref<uint8_t>(byte).fetch_or(bits, std::memory_order_relaxed);
}

inline double cross2(double ax, double ay, double bx, double by) {
    return ax * by - ay * bx;
}

double pointSegmentDistance2D(double px, double py, double ax, double ay, double bx, double by) {
    const double ex = bx - ax, ey = by - ay, l2 = ex * ex + ey * ey;
    double t = l2 > 0 ? ((px - ax) * ex + (py - ay) * ey) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double dx = px - (ax + t * ex), dy = py - (ay + t * ey);
    return std::sqrt(dx * dx + dy * dy);
}

// Step 1: for each axis a, the lines through voxel centres parallel to a that meet the triangle
// (within kEps) get the edge(s) around the crossing marked as cut.
void rasterizeTriangle(const Vec3 (&v)[3], const Dims& d, std::vector<uint8_t>& cut) {
    const Vec3 n3 = cross(v[1] - v[0], v[2] - v[0]);
    const double nlen = length(n3);
    if (!(nlen > 0))
        return; // zero area: separates nothing and adds nothing to w
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        double P[3][2], X[3];
        for (int i = 0; i < 3; ++i) {
            P[i][0] = v[i][b];
            P[i][1] = v[i][c];
            X[i] = v[i][a];
        }
        const double area2 =
            cross2(P[1][0] - P[0][0], P[1][1] - P[0][1], P[2][0] - P[0][0], P[2][1] - P[0][1]);
        const double sgn = area2 >= 0 ? 1.0 : -1.0;
        const bool collinear = std::fabs(area2) <= 1e-12 * nlen;
        const bool wellPosed = std::fabs(area2) >= kDegenerateProjection * nlen;
        double elen[3];
        for (int i = 0; i < 3; ++i) {
            const int k = (i + 1) % 3;
            const double ex = P[k][0] - P[i][0], ey = P[k][1] - P[i][1];
            elen[i] = std::sqrt(ex * ex + ey * ey);
        }
        const double xmin = std::min({X[0], X[1], X[2]}), xmax = std::max({X[0], X[1], X[2]});
        const int64_t j0 =
            std::max<int64_t>(0, int64_t(std::ceil(std::min({P[0][0], P[1][0], P[2][0]}) - kEps)));
        const int64_t j1 = std::min<int64_t>(
            d.n[b] - 1, int64_t(std::floor(std::max({P[0][0], P[1][0], P[2][0]}) + kEps)));
        const int64_t k0 =
            std::max<int64_t>(0, int64_t(std::ceil(std::min({P[0][1], P[1][1], P[2][1]}) - kEps)));
        const int64_t k1 = std::min<int64_t>(
            d.n[c] - 1, int64_t(std::floor(std::max({P[0][1], P[1][1], P[2][1]}) + kEps)));
        for (int64_t k = k0; k <= k1; ++k) {
            for (int64_t j = j0; j <= j1; ++j) {
                const double px = double(j), py = double(k);
                bool inside = true;
                if (collinear) {
                    double dist = 1e300;
                    for (int i = 0; i < 3; ++i) {
                        const int q = (i + 1) % 3;
                        dist = std::min(dist, pointSegmentDistance2D(px, py, P[i][0], P[i][1],
                                                                     P[q][0], P[q][1]));
                    }
                    inside = dist <= kEps;
                } else {
                    for (int i = 0; i < 3 && inside; ++i) {
                        const int q = (i + 1) % 3;
                        const double e = sgn * cross2(P[q][0] - P[i][0], P[q][1] - P[i][1],
                                                      px - P[i][0], py - P[i][1]);
                        inside = e >= -kEps * elen[i];
                    }
                }
                if (!inside)
                    continue;
                double lo = xmin - kEps, hi = xmax + kEps;
                if (wellPosed) {
                    const double l0 =
                        cross2(P[2][0] - P[1][0], P[2][1] - P[1][1], px - P[1][0], py - P[1][1]) /
                        area2;
                    const double l1 =
                        cross2(P[0][0] - P[2][0], P[0][1] - P[2][1], px - P[2][0], py - P[2][1]) /
                        area2;
                    const double x =
                        std::clamp(l0 * X[0] + l1 * X[1] + (1.0 - l0 - l1) * X[2], xmin, xmax);
                    lo = x - kEps;
                    hi = x + kEps;
                }
                // Edge e joins centres e and e+1 along a: cut when [e, e+1] meets [lo, hi].
                const int64_t e0 = std::max<int64_t>(0, int64_t(std::ceil(lo - 1.0)));
                const int64_t e1 = std::min<int64_t>(d.n[a] - 2, int64_t(std::floor(hi)));
                for (int64_t e = e0; e <= e1; ++e) {
                    int64_t ijk[3];
                    ijk[a] = e;
                    ijk[b] = j;
                    ijk[c] = k;
                    atomicOr(cut[d.index(ijk[0], ijk[1], ijk[2])], kCut[a]);
                }
            }
        }
    }
}

// Edges of the mesh whose oriented multiplicity is not zero, i.e. where the surface has a rim:
// an edge used once, or twice in the same direction. Vertices at identical positions are welded
// first, so meshes stored with split vertices are not mistaken for open ones.
struct BoundaryEdge {
    Vec3 a, b;
    int multiplicity; // net number of oriented uses
};

std::vector<BoundaryEdge> boundaryEdges(const TriangleMesh& mesh, const std::vector<Vec3>& u) {
    const size_t nv = mesh.vertices.size();
    std::vector<uint32_t> byPos(nv), canon(nv);
    for (size_t i = 0; i < nv; ++i)
        byPos[i] = uint32_t(i);
    auto key = [&](uint32_t i) -> const Vec3& { return mesh.vertices[i]; };
    auto same = [](const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
    std::sort(byPos.begin(), byPos.end(), [&](uint32_t a, uint32_t b) {
        const Vec3 &p = key(a), &q = key(b);
        if (p.x != q.x)
            return p.x < q.x;
        if (p.y != q.y)
            return p.y < q.y;
        if (p.z != q.z)
            return p.z < q.z;
        return a < b;
    });
    for (size_t i = 0; i < nv; ++i)
        canon[byPos[i]] =
            (i > 0 && same(key(byPos[i]), key(byPos[i - 1]))) ? canon[byPos[i - 1]] : byPos[i];

    // Bucket the undirected edges by their smaller end (counting sort, linear), then sum the
    // orientations per (smaller, larger) pair inside each short bucket.
    std::vector<uint32_t> bucketStart(nv + 1, 0);
    for (const auto& t : mesh.triangles)
        for (int i = 0; i < 3; ++i) {
            const uint32_t a = canon[t[i]], b = canon[t[(i + 1) % 3]];
            if (a != b)
                ++bucketStart[std::min(a, b) + 1];
        }
    for (size_t i = 0; i < nv; ++i)
        bucketStart[i + 1] += bucketStart[i];
    std::vector<int64_t> entries(bucketStart[nv]); // larger end * 2 + (1 if reversed)
    std::vector<uint32_t> fillPos(bucketStart.begin(), bucketStart.end() - 1);
    for (const auto& t : mesh.triangles)
        for (int i = 0; i < 3; ++i) {
            const uint32_t a = canon[t[i]], b = canon[t[(i + 1) % 3]];
            if (a == b)
                continue;
            entries[fillPos[std::min(a, b)]++] = int64_t(std::max(a, b)) * 2 + (a > b ? 1 : 0);
        }
    std::vector<BoundaryEdge> out;
    for (size_t a = 0; a < nv; ++a) {
        auto first = entries.begin() + bucketStart[a], last = entries.begin() + bucketStart[a + 1];
        std::sort(first, last);
        for (auto it = first; it != last;) {
            const int64_t other = *it / 2;
            int sum = 0;
            for (; it != last && *it / 2 == other; ++it)
                sum += (*it & 1) ? -1 : 1;
            if (sum != 0)
                out.push_back({u[a], u[size_t(other)], sum});
        }
    }
    return out;
}

void markZone(const BoundaryEdge& edge, const Dims& d, std::vector<uint8_t>& cut) {
    const Vec3 e[2] = {edge.a, edge.b};
    const Vec3 lo = vmin(e[0], e[1]), hi = vmax(e[0], e[1]);
    int64_t a0[3], a1[3];
    for (int a = 0; a < 3; ++a) {
        a0[a] = std::max<int64_t>(0, int64_t(std::ceil(lo[a] - kZoneRadius)));
        a1[a] = std::min<int64_t>(d.n[a] - 1, int64_t(std::floor(hi[a] + kZoneRadius)));
    }
    const Vec3 dir = e[1] - e[0];
    const double l2 = dot(dir, dir);
    for (int64_t k = a0[2]; k <= a1[2]; ++k)
        for (int64_t j = a0[1]; j <= a1[1]; ++j)
            for (int64_t i = a0[0]; i <= a1[0]; ++i) {
                const Vec3 p{double(i), double(j), double(k)};
                double t = l2 > 0 ? dot(p - e[0], dir) / l2 : 0.0;
                t = std::clamp(t, 0.0, 1.0);
                const Vec3 q = e[0] + dir * t - p;
                if (dot(q, q) <= kZoneRadius * kZoneRadius)
                    atomicOr(cut[d.index(i, j, k)], kZone);
            }
}

// Off the surface, grad w is the Biot-Savart field of the boundary curve,
// grad w(p) = 1/(4 pi) sum_e m_e int_e (x - p) x dl / |x - p|^3, so |grad w| <= 1/(4 pi) sum_e
// |m_e| len_e / dist(p, e)^2. Boundary edges are grouped into clusters (by 16-voxel cell) to
// evaluate that bound over a block cheaply.
struct EdgeCluster {
    Vec3 lo, hi;
    double weightedLength; // sum of |m_e| len_e
};

std::vector<EdgeCluster> clusterBoundary(const std::vector<BoundaryEdge>& edges) {
    std::map<std::array<int64_t, 3>, EdgeCluster> cells;
    for (const BoundaryEdge& e : edges) {
        const Vec3 mid = (e.a + e.b) * 0.5;
        const std::array<int64_t, 3> key = {int64_t(std::floor(mid.x / 16)),
                                            int64_t(std::floor(mid.y / 16)),
                                            int64_t(std::floor(mid.z / 16))};
        auto it = cells.try_emplace(key, EdgeCluster{vmin(e.a, e.b), vmax(e.a, e.b), 0.0}).first;
        EdgeCluster& c = it->second;
        c.lo = vmin(c.lo, vmin(e.a, e.b));
        c.hi = vmax(c.hi, vmax(e.a, e.b));
        c.weightedLength += std::abs(e.multiplicity) * length(e.b - e.a);
    }
    std::vector<EdgeCluster> out;
    for (auto& [key, c] : cells)
        out.push_back(c);
    return out;
}

// Upper bound of |grad w| over the box [lo, hi] (voxel units); infinite if a cluster touches it.
double gradientBound(const std::vector<EdgeCluster>& clusters, const Vec3& lo, const Vec3& hi) {
    double g = 0;
    for (const EdgeCluster& c : clusters) {
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
            const double gap = std::max({0.0, c.lo[a] - hi[a], lo[a] - c.hi[a]});
            d2 += gap * gap;
        }
        if (d2 <= 0)
            return std::numeric_limits<double>::infinity();
        g += c.weightedLength / d2;
    }
    return g / (4 * std::numbers::pi);
}

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

} // namespace

BinaryVolume voxelizeMesh(const TriangleMesh& mesh, int resolution, const std::string& name) {
    if (resolution < 1 || resolution > 2048)
        throw InputError(name, "resolution " + std::to_string(resolution) +
                                   " is out of range (1 to 2048 voxels along the longest side)");
    if (mesh.triangles.empty())
        throw InputError(name, "mesh has no faces");
    Timer timer;
    Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
    for (const auto& t : mesh.triangles)
        for (uint32_t v : t) {
            if (v >= mesh.vertices.size())
                throw InputError(name, "triangle refers to a missing vertex");
            const Vec3& p = mesh.vertices[v];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw InputError(name, "mesh has a non-finite vertex coordinate");
            lo = vmin(lo, p);
            hi = vmax(hi, p);
        }
    const Vec3 ext = hi - lo;
    const double longest = std::max({ext.x, ext.y, ext.z});
    if (!(longest > 0))
        throw InputError(name, "mesh has zero extent");

    // Geometry: `resolution` voxels across the longest side, the object centred, a margin around.
    const double h = longest / resolution;
    GridGeometry geo;
    geo.spacing = {h, h, h};
    for (int a = 0; a < 3; ++a) {
        const int64_t span = std::max<int64_t>(1, int64_t(std::ceil(ext[a] / h - 1e-9)));
        geo.dims[a] = span + 2 * kVoxelizerMargin;
        geo.origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * double(geo.dims[a] - 1) * h;
    }
    const Dims d{{geo.dims[0], geo.dims[1], geo.dims[2]}};
    const int64_t nx = d.n[0], ny = d.n[1], nz = d.n[2];

    // Everything below works in voxel coordinates (voxel centres at integers); the winding number
    // is invariant under this similarity.
    std::vector<Vec3> u(mesh.vertices.size());
    for (size_t i = 0; i < u.size(); ++i) {
        const Vec3& p = mesh.vertices[i];
        u[i] = {(p.x - geo.origin[0]) / h, (p.y - geo.origin[1]) / h, (p.z - geo.origin[2]) / h};
    }
    const auto boundary = boundaryEdges(mesh, u);
    const bool open = !boundary.empty();
    spdlog::debug("voxelize: {} boundary edges at {:.0f} ms", boundary.size(), timer.elapsedMs());

    size_t blockCount[3];
    for (int a = 0; a < 3; ++a)
        blockCount[a] = size_t((d.n[a] + kBlock - 1) / kBlock);
    const size_t nBlocks = blockCount[0] * blockCount[1] * blockCount[2];
    Progress progress("voxelize", 70 + nBlocks); // blocks count only when resolved

    // The result's voxels first hold the cut bits; the fill below turns them into the result, so
    // the voxelizer needs one byte per voxel (two for open meshes).
    BinaryVolume vol(geo);
    std::vector<uint8_t>& cut = vol.inside;
    parallelFor(
        mesh.triangles.size(),
        [&](size_t t0, size_t t1) {
            for (size_t t = t0; t < t1; ++t) {
                const auto& tri = mesh.triangles[t];
                const Vec3 v[3] = {u[tri[0]], u[tri[1]], u[tri[2]]};
                rasterizeTriangle(v, d, cut);
            }
        },
        1024);
    parallelFor(
        boundary.size(),
        [&](size_t e0, size_t e1) {
            for (size_t e = e0; e < e1; ++e)
                markZone(boundary[e], d, cut);
        },
        64);
    progress.advance(20);
    spdlog::debug("voxelize: cuts and zone marked at {:.0f} ms", timer.elapsedMs());

    // Step 2: runs along x split at cut x-edges, joined across uncut y/z edges by union-find.
    const size_t rows = size_t(ny) * size_t(nz);
    std::vector<uint64_t> runStart(rows + 1, 0);
    parallelFor(
        rows,
        [&](size_t r0, size_t r1) {
            for (size_t r = r0; r < r1; ++r) {
                const uint8_t* row = cut.data() + r * size_t(nx);
                uint64_t n = 1;
                for (int64_t x = 0; x < nx; ++x)
                    n += row[x] & kCut[0];
                runStart[r + 1] = n;
            }
        },
        256);
    for (size_t r = 0; r < rows; ++r)
        runStart[r + 1] += runStart[r];
    const uint64_t nRuns = runStart[rows];
    if (nRuns >= std::numeric_limits<uint32_t>::max())
        throw std::runtime_error("voxelizer: too many runs for 32-bit labels");

    const size_t pairGrain = 64;
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> pairChunks((rows + pairGrain - 1) /
                                                                       pairGrain);
    parallelFor(
        rows,
        [&](size_t r0, size_t r1) {
            auto& out = pairChunks[r0 / pairGrain];
            for (size_t r = r0; r < r1; ++r) {
                const int64_t j = int64_t(r % size_t(ny)), k = int64_t(r / size_t(ny));
                for (int axis = 1; axis <= 2; ++axis) {
                    if ((axis == 1 && j + 1 >= ny) || (axis == 2 && k + 1 >= nz))
                        continue;
                    const size_t r2 = r + (axis == 1 ? 1 : size_t(ny));
                    const uint8_t* A = cut.data() + r * size_t(nx);
                    const uint8_t* B = cut.data() + r2 * size_t(nx);
                    uint32_t ra = uint32_t(runStart[r]), rb = uint32_t(runStart[r2]);
                    uint64_t last = ~uint64_t(0);
                    for (int64_t x = 0; x < nx; ++x) {
                        if (!(A[x] & kCut[axis])) {
                            const uint64_t key = (uint64_t(ra) << 32) | rb;
                            if (key != last)
                                out.emplace_back(ra, rb);
                            last = key;
                        }
                        ra += A[x] & kCut[0];
                        rb += B[x] & kCut[0];
                    }
                }
            }
        },
        pairGrain);
    std::vector<uint32_t> parent(nRuns);
    for (uint64_t i = 0; i < nRuns; ++i)
        parent[i] = uint32_t(i);
    for (const auto& chunk : pairChunks)
        for (auto [a, b] : chunk) {
            uint32_t ra = findRoot(parent, a), rb = findRoot(parent, b);
            if (ra == rb)
                continue;
            // Linking to the smaller id keeps every root the first run of its region.
            if (ra < rb)
                parent[rb] = ra;
            else
                parent[ra] = rb;
        }
    pairChunks.clear();
    pairChunks.shrink_to_fit();
    // Dense component ids in order of their first run.
    std::vector<uint32_t> seedRun, component(nRuns);
    for (uint64_t i = 0; i < nRuns; ++i) {
        const uint32_t root = findRoot(parent, uint32_t(i));
        if (root == i) {
            component[i] = uint32_t(seedRun.size());
            seedRun.push_back(uint32_t(i));
        } else {
            component[i] = component[root]; // root < i: already numbered
        }
    }
    parent.clear();
    parent.shrink_to_fit();
    const size_t nComp = seedRun.size();
    progress.advance(20);
    spdlog::debug("voxelize: {} runs, {} regions at {:.0f} ms", nRuns, seedRun.size(),
                  timer.elapsedMs());

    // Step 3: one winding number per region, at its first voxel. A closed mesh usually has only
    // a handful of regions; summing every triangle exactly is then cheaper than building the tree.
    std::vector<Vec3> seedPoint(nComp);
    parallelFor(
        nComp,
        [&](size_t c0, size_t c1) {
            for (size_t c = c0; c < c1; ++c) {
                const uint32_t run = seedRun[c];
                const size_t r =
                    size_t(std::upper_bound(runStart.begin(), runStart.end(), uint64_t(run)) -
                           runStart.begin()) -
                    1;
                // The run's first voxel: skip the cuts before it in the row.
                const uint8_t* row = cut.data() + r * size_t(nx);
                uint64_t id = runStart[r];
                int64_t x = 0;
                while (id < run)
                    id += row[x++] & kCut[0];
                seedPoint[c] = Vec3(double(x), double(r % size_t(ny)), double(r / size_t(ny)));
            }
        },
        64);
    const TriangleMesh scaled{u, mesh.triangles};
    std::optional<WindingNumberTree> treeStore;
    auto tree = [&]() -> const WindingNumberTree& {
        if (!treeStore)
            treeStore.emplace(scaled);
        return *treeStore;
    };
    std::vector<double> seedW(nComp);
    std::vector<uint8_t> varying(nComp, 0);
    if (!open && nComp <= 16) {
        const size_t grain = 4096, chunks = (scaled.triangles.size() + grain - 1) / grain;
        std::vector<double> partial(chunks);
        for (size_t c = 0; c < nComp; ++c) {
            parallelForChunks(
                scaled.triangles.size(), grain, [&](size_t chunk, size_t t0, size_t t1) {
                    double w = 0;
                    for (size_t t = t0; t < t1; ++t) {
                        const auto& tri = scaled.triangles[t];
                        w += triangleWindingNumber(u[tri[0]], u[tri[1]], u[tri[2]], seedPoint[c]);
                    }
                    partial[chunk] = w;
                });
            seedW[c] = 0;
            for (double w : partial)
                seedW[c] += w; // per-chunk sums in chunk order: the same on any thread count
        }
    } else {
        const WindingNumberTree& t = tree();
        parallelFor(
            nComp,
            [&](size_t c0, size_t c1) {
                for (size_t c = c0; c < c1; ++c)
                    seedW[c] = t.evaluate(seedPoint[c]);
            },
            16);
    }
    for (size_t c = 0; c < nComp; ++c)
        varying[c] = ambiguity(seedW[c]) < kSeedAmbiguity;
    progress.advance(10);

    // Step 4 (open meshes): lattice samples every kBlock voxels, regions near boundary edges.
    auto latticeCoord = [&](int a, size_t b) {
        return std::min<int64_t>(int64_t(b) * kBlock, d.n[a] - 1);
    };
    const size_t L[3] = {blockCount[0] + 1, blockCount[1] + 1, blockCount[2] + 1};
    std::vector<double> lattice;
    size_t exactEvaluations = nComp;
    if (open) {
        const WindingNumberTree& latticeTree = tree();
        lattice.resize(L[0] * L[1] * L[2]);
        std::vector<uint32_t> latticeComp(lattice.size());
        parallelFor(
            L[1] * L[2],
            [&](size_t q0, size_t q1) {
                for (size_t q = q0; q < q1; ++q) {
                    const int64_t j = latticeCoord(1, q % L[1]), k = latticeCoord(2, q / L[1]);
                    const size_t r = size_t(j) + size_t(ny) * size_t(k);
                    const uint8_t* row = cut.data() + r * size_t(nx);
                    uint64_t run = runStart[r];
                    int64_t x = 0;
                    for (size_t a = 0; a < L[0]; ++a) {
                        const int64_t xa = latticeCoord(0, a);
                        for (; x < xa; ++x)
                            run += row[x] & kCut[0];
                        latticeComp[q * L[0] + a] = component[run];
                        lattice[q * L[0] + a] =
                            latticeTree.evaluate(Vec3(double(xa), double(j), double(k)));
                    }
                }
            },
            4);
        exactEvaluations += lattice.size();
        for (size_t p = 0; p < lattice.size(); ++p) {
            const uint32_t c = latticeComp[p];
            if (side(lattice[p]) != side(seedW[c]) || ambiguity(lattice[p]) < kCornerMargin)
                varying[c] = 1;
        }
        // Regions reaching the zone around boundary edges.
        parallelFor(
            rows,
            [&](size_t r0, size_t r1) {
                for (size_t r = r0; r < r1; ++r) {
                    const uint8_t* row = cut.data() + r * size_t(nx);
                    uint64_t run = runStart[r];
                    for (int64_t x = 0; x < nx; ++x) {
                        if (row[x] & kZone)
                            std::atomic_ref<uint8_t>(varying[component[run]])
                                .store(1, std::memory_order_relaxed);
                        run += row[x] & kCut[0];
                    }
                }
            },
            64);
    }
    progress.advance(20);

    // Fill: region value, or 2 for regions resolved per block below.
    // Nothing outside the mesh's bounding box can be inside: this keeps the margin empty even if
    // an odd open mesh has w >= 1/2 outside its hull.
    int64_t in0[3], in1[3];
    for (int a = 0; a < 3; ++a) {
        in0[a] = int64_t(std::ceil((lo[a] - geo.origin[a]) / h - kEps));
        in1[a] = int64_t(std::floor((hi[a] - geo.origin[a]) / h + kEps));
    }
    uint8_t* out = vol.inside.data();
    bool anyVarying = false;
    for (uint8_t v : varying)
        anyVarying = anyVarying || v;
    // Undecided regions are resolved per block below, which still needs the cut bits.
    const std::vector<uint8_t> cutCopy = anyVarying ? cut : std::vector<uint8_t>{};
    const uint8_t* bits = cutCopy.data();
    std::atomic<size_t> insideCount{0};
    parallelFor(
        rows,
        [&](size_t r0, size_t r1) {
            size_t n = 0;
            for (size_t r = r0; r < r1; ++r) {
                const int64_t j = int64_t(r % size_t(ny)), k = int64_t(r / size_t(ny));
                uint8_t* row = out + r * size_t(nx);
                if (j < in0[1] || j > in1[1] || k < in0[2] || k > in1[2]) {
                    std::fill(row, row + nx, uint8_t(0));
                    continue;
                }
                uint64_t run = runStart[r];
                for (int64_t x = 0; x < nx; ++x) {
                    const uint32_t c = component[run];
                    run += row[x] & kCut[0]; // read the bits before overwriting them
                    const uint8_t value =
                        (x >= in0[0] && x <= in1[0]) ? (varying[c] ? 2 : side(seedW[c])) : 0;
                    row[x] = value;
                    n += value == 1;
                }
            }
            insideCount += n;
        },
        64);
    runStart.clear();
    runStart.shrink_to_fit();
    component.clear();
    component.shrink_to_fit();

    // Blocks holding undecided voxels: decide (read-only) which can be filled from their corners,
    // then fill or evaluate, each block writing only its own voxels.
    std::vector<uint8_t> blockFill(anyVarying ? nBlocks : 0, 0); // 0: done, 1/2: fill 0/1, 3: exact
    auto blockRange = [&](size_t b, int64_t(&b0)[3], int64_t(&b1)[3]) {
        const size_t bi[3] = {b % blockCount[0], (b / blockCount[0]) % blockCount[1],
                              b / (blockCount[0] * blockCount[1])};
        for (int a = 0; a < 3; ++a) {
            b0[a] = int64_t(bi[a]) * kBlock;
            b1[a] = std::min<int64_t>(b0[a] + kBlock, d.n[a]);
        }
    };
    parallelFor(
        blockFill.size(),
        [&](size_t q0, size_t q1) {
            for (size_t b = q0; b < q1; ++b) {
                int64_t b0[3], b1[3];
                blockRange(b, b0, b1);
                bool any = false;
                for (int64_t k = b0[2]; k < b1[2] && !any; ++k)
                    for (int64_t j = b0[1]; j < b1[1] && !any; ++j)
                        for (int64_t i = b0[0]; i < b1[0] && !any; ++i)
                            any = out[d.index(i, j, k)] == 2;
                if (!any)
                    continue;
                blockFill[b] = 3;
                if (!open)
                    continue;
                // Closure: the block plus its upper lattice faces, i.e. the box between its
                // corners.
                int64_t c1[3];
                for (int a = 0; a < 3; ++a)
                    c1[a] = std::min<int64_t>(b1[a], d.n[a] - 1);
                bool clean = true;
                for (int64_t k = b0[2]; k <= c1[2] && clean; ++k)
                    for (int64_t j = b0[1]; j <= c1[1] && clean; ++j)
                        for (int64_t i = b0[0]; i <= c1[0] && clean; ++i) {
                            const size_t v = d.index(i, j, k);
                            const uint8_t cbits = bits[v];
                            clean = out[v] == 2 && !(cbits & kZone) &&
                                    !(i < c1[0] && (cbits & kCut[0])) &&
                                    !(j < c1[1] && (cbits & kCut[1])) &&
                                    !(k < c1[2] && (cbits & kCut[2]));
                        }
                if (!clean)
                    continue;
                const size_t bi[3] = {size_t(b0[0] / kBlock), size_t(b0[1] / kBlock),
                                      size_t(b0[2] / kBlock)};
                int sides = 0;
                bool sure = true;
                for (int corner = 0; corner < 8; ++corner) {
                    const size_t li = bi[0] + (corner & 1), lj = bi[1] + ((corner >> 1) & 1),
                                 lk = bi[2] + ((corner >> 2) & 1);
                    const double w = lattice[li + L[0] * (lj + L[1] * lk)];
                    sure = sure && ambiguity(w) >= kCornerMargin;
                    sides += side(w);
                }
                if (sure && (sides == 0 || sides == 8))
                    blockFill[b] = sides ? 2 : 1;
            }
        },
        64);
    std::atomic<size_t> perVoxel{0};
    const WindingNumberTree* exactTree = nullptr;
    for (uint8_t f : blockFill)
        if (f == 3) {
            exactTree = &tree();
            break;
        }
    // A block that cannot be filled from its corners: its undecided voxels split into pieces that
    // no surface crosses (uncut edges inside the block). Within a piece w changes by at most the
    // Biot-Savart gradient bound times the path length, so one clear sample decides it; voxels of
    // the boundary zone, unclear pieces and closed-mesh surface regions are evaluated one by one.
    const std::vector<EdgeCluster> clusters = clusterBoundary(boundary);
    auto resolveBlock = [&](const int64_t(&b0)[3], const int64_t(&b1)[3]) -> size_t {
        const WindingNumberTree& t = *exactTree;
        const int64_t sx = b1[0] - b0[0], sy = b1[1] - b0[1], sz = b1[2] - b0[2];
        const double gradient =
            open ? gradientBound(clusters, Vec3(double(b0[0]), double(b0[1]), double(b0[2])),
                                 Vec3(double(b1[0] - 1), double(b1[1] - 1), double(b1[2] - 1)))
                 : std::numeric_limits<double>::infinity();
        int8_t piece[kBlock * kBlock * kBlock];
        size_t local[kBlock * kBlock * kBlock], queue[kBlock * kBlock * kBlock];
        size_t evaluated = 0;
        auto lindex = [&](int64_t i, int64_t j, int64_t k) {
            return size_t(i + sx * (j + sy * k));
        };
        for (int64_t k = 0; k < sz; ++k)
            for (int64_t j = 0; j < sy; ++j)
                for (int64_t i = 0; i < sx; ++i) {
                    const size_t v = d.index(b0[0] + i, b0[1] + j, b0[2] + k), l = lindex(i, j, k);
                    local[l] = v;
                    piece[l] = out[v] == 2 ? ((open && !(bits[v] & kZone)) ? -1 : -2) : 0;
                }
        auto exact = [&](size_t l) {
            const int64_t i = b0[0] + int64_t(l % size_t(sx)),
                          j = b0[1] + int64_t((l / size_t(sx)) % size_t(sy)),
                          k = b0[2] + int64_t(l / size_t(sx * sy));
            ++evaluated;
            return t.evaluate(Vec3(double(i), double(j), double(k)));
        };
        const size_t n = size_t(sx * sy * sz);
        for (size_t l = 0; l < n; ++l) {
            if (piece[l] == -2)
                out[local[l]] = side(exact(l));
            if (piece[l] != -1)
                continue;
            // Flood the piece from l through uncut edges between undecided non-zone voxels.
            size_t head = 0, tail = 0;
            queue[tail++] = l;
            piece[l] = 1;
            while (head < tail) {
                const size_t c = queue[head++];
                const int64_t i = int64_t(c % size_t(sx)),
                              j = int64_t((c / size_t(sx)) % size_t(sy)),
                              k = int64_t(c / size_t(sx * sy));
                const int64_t step[3] = {1, sx, sx * sy}, pos[3] = {i, j, k},
                              size[3] = {sx, sy, sz};
                for (int a = 0; a < 3; ++a) {
                    if (pos[a] + 1 < size[a] && !(bits[local[c]] & kCut[a])) {
                        const size_t m = c + size_t(step[a]);
                        if (piece[m] == -1)
                            piece[m] = int8_t(piece[c] + 1), queue[tail++] = m;
                    }
                    if (pos[a] > 0) {
                        const size_t m = c - size_t(step[a]);
                        if (piece[m] == -1 && !(bits[local[m]] & kCut[a]))
                            piece[m] = int8_t(piece[c] + 1), queue[tail++] = m;
                    }
                }
            }
            // Along the piece's uncut paths (at most `depth` steps from l) w changes by at most
            // gradient * depth, so a sample clearer than that (plus the tree's error) decides it.
            const double depth = double(piece[queue[tail - 1]] - 1);
            const double w = exact(l);
            if (ambiguity(w) >= gradient * depth + kTreeError) {
                for (size_t q = 0; q < tail; ++q)
                    out[local[queue[q]]] = side(w);
            } else {
                out[local[l]] = side(w);
                for (size_t q = 1; q < tail; ++q)
                    out[local[queue[q]]] = side(exact(queue[q]));
            }
            for (size_t q = 0; q < tail; ++q)
                piece[queue[q]] = 0;
        }
        return evaluated;
    };

    parallelFor(
        blockFill.size(),
        [&](size_t q0, size_t q1) {
            size_t evaluated = 0;
            progress.advance(q1 - q0);
            for (size_t b = q0; b < q1; ++b) {
                if (blockFill[b] == 0)
                    continue;
                int64_t b0[3], b1[3];
                blockRange(b, b0, b1);
                if (blockFill[b] < 3) {
                    for (int64_t k = b0[2]; k < b1[2]; ++k)
                        for (int64_t j = b0[1]; j < b1[1]; ++j)
                            for (int64_t i = b0[0]; i < b1[0]; ++i) {
                                uint8_t& v = out[d.index(i, j, k)];
                                if (v == 2)
                                    v = uint8_t(blockFill[b] - 1);
                            }
                    continue;
                }
                evaluated += resolveBlock(b0, b1);
            }
            perVoxel += evaluated;
        },
        16);
    exactEvaluations += perVoxel;

    if (anyVarying) {
        insideCount = 0;
        parallelFor(
            rows,
            [&](size_t r0, size_t r1) {
                size_t n = 0;
                for (size_t r = r0; r < r1; ++r) {
                    const uint8_t* row = out + r * size_t(nx);
                    for (int64_t x = 0; x < nx; ++x)
                        n += row[x];
                }
                insideCount += n;
            },
            256);
    }
    progress.finish();
    if (insideCount == 0)
        throw InputError(name, "no voxel centre is inside the mesh at resolution " +
                                   std::to_string(resolution) + " (flat, tiny or not a surface?)");
    spdlog::info("voxelized {} at {}: {}x{}x{} grid, {} inside, {} regions, {} boundary edges, {} "
                 "winding-number evaluations, {:.0f} ms",
                 name, resolution, nx, ny, nz, size_t(insideCount), nComp, boundary.size(),
                 exactEvaluations, timer.elapsedMs());
    return vol;
}

} // namespace k10

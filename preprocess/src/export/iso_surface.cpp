#include "k10/preprocess/export/iso_surface.hpp"

#include <algorithm>
#include <atomic>

#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

namespace k10 {
namespace {

// Corner c of a cube has offsets (c & 1, c >> 1 & 1, c >> 2 & 1). The six tetrahedra of the main
// diagonal 0-7 are 0, 1 << a, 1 << a | 1 << b, 7 for the permutations (a, b, c) of the axes; all
// their edges join corners u, v with u's bits inside v's, i.e. lattice point + offset(u) to
// lattice point + offset(u) + offset(v ^ u): 7 edge directions per lattice point.
struct TetEdge {
    uint8_t u, v; // cube corners, u's bits a subset of v's
};
struct CaseTriangles {
    uint8_t count = 0;
    TetEdge tri[2][3];
};
struct Tables {
    std::array<std::array<CaseTriangles, 16>, 6> cases;
};

Vec3 cornerOffset(int c) {
    return {double(c & 1), double((c >> 1) & 1), double((c >> 2) & 1)};
}

Tables makeTables() {
    Tables t;
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int p = 0; p < 6; ++p) {
        const int a = perms[p][0], b = perms[p][1];
        const int corners[4] = {0, 1 << a, (1 << a) | (1 << b), 7};
        for (int mask = 1; mask < 15; ++mask) {
            std::vector<int> in, out;
            for (int q = 0; q < 4; ++q)
                (mask >> q & 1 ? in : out).push_back(corners[q]);
            auto edge = [](int x, int y) {
                const int lo = (x & y) == x ? x : y;
                return TetEdge{uint8_t(lo), uint8_t(lo == x ? y : x)};
            };
            std::vector<std::array<TetEdge, 3>> tris;
            if (in.size() == 1)
                tris.push_back({edge(in[0], out[0]), edge(in[0], out[1]), edge(in[0], out[2])});
            else if (in.size() == 3)
                tris.push_back({edge(out[0], in[0]), edge(out[0], in[1]), edge(out[0], in[2])});
            else {
                // Quad ik, il, jl, jk (a cycle around the cut), split along ik-jl.
                const TetEdge ik = edge(in[0], out[0]), il = edge(in[0], out[1]),
                              jl = edge(in[1], out[1]), jk = edge(in[1], out[0]);
                tris.push_back({ik, il, jl});
                tris.push_back({ik, jl, jk});
            }
            // Orient each triangle outward: with the vertices at edge midpoints (the level set
            // of the linear interpolant of +-1), the normal must point from the inside corners'
            // centroid to the outside ones'. This is a consistent orientation of the whole
            // surface, and it stays one when vertices move along their edges.
            Vec3 cin, cout;
            for (int c : in)
                cin += cornerOffset(c) / double(in.size());
            for (int c : out)
                cout += cornerOffset(c) / double(out.size());
            CaseTriangles& ct = t.cases[size_t(p)][size_t(mask)];
            for (auto& tr : tris) {
                auto mid = [](const TetEdge& e) {
                    return (cornerOffset(e.u) + cornerOffset(e.v)) * 0.5;
                };
                const Vec3 n = cross(mid(tr[1]) - mid(tr[0]), mid(tr[2]) - mid(tr[0]));
                if (dot(n, cout - cin) < 0)
                    std::swap(tr[1], tr[2]);
                for (int q = 0; q < 3; ++q)
                    ct.tri[ct.count][q] = tr[size_t(q)];
                ++ct.count;
            }
        }
    }
    return t;
}

const Tables& tables() {
    static const Tables t = makeTables();
    return t;
}

// Edge key: (lattice point index * 7 + direction - 1) * 2 + (1 if the low end is inside).
constexpr uint64_t kDirs = 7;

} // namespace

double SurfaceMesh::area() const {
    double a = 0;
    for (const auto& t : triangles)
        a += 0.5 * length(cross(vertices[t[1]] - vertices[t[0]], vertices[t[2]] - vertices[t[0]]));
    return a;
}

SurfaceMesh extractIsoSurface(const SampleLattice& L, const IsoSurfaceSource& source,
                              size_t maxTriangles) {
    SurfaceMesh mesh;
    const int64_t nx = L.dims[0], ny = L.dims[1], nz = L.dims[2];
    if (nx < 2 || ny < 2 || nz < 2)
        return mesh;
    const Tables& tab = tables();
    const size_t slice = size_t(nx * ny);
    const int64_t layers = nz - 1;
    const int64_t chunkLayers = 8; // slices at chunk ends are sampled twice
    const size_t chunks = size_t((layers + chunkLayers - 1) / chunkLayers);
    std::vector<std::vector<uint64_t>> keys(chunks);
    std::atomic<size_t> total{0};
    std::atomic<bool> tooLarge{false};
    const int64_t dOff[8] = {0,
                             1,
                             nx,
                             nx + 1,
                             int64_t(slice),
                             int64_t(slice) + 1,
                             int64_t(slice) + nx,
                             int64_t(slice) + nx + 1};
    Timer tt;
    parallelFor(chunks, [&](size_t c0, size_t c1) {
        std::vector<double> lower(slice), upper(slice);
        size_t lastSize = 0;
        for (size_t c = c0; c < c1 && !tooLarge; ++c) {
            const int64_t k0 = int64_t(c) * chunkLayers, k1 = std::min(layers, k0 + chunkLayers);
            source.sample(k0, lower.data());
            std::vector<uint64_t>& out = keys[c];
            // About what the previous chunk of this worker needed, to spare regrowth copies.
            out.reserve(lastSize + lastSize / 4);
            for (int64_t k = k0; k < k1; ++k) {
                source.sample(k + 1, upper.data());
                const size_t before = out.size();
                for (int64_t j = 0; j + 1 < ny; ++j)
                    for (int64_t i = 0; i + 1 < nx; ++i) {
                        const size_t s = size_t(i + nx * j);
                        const double g[8] = {lower[s],          lower[s + 1],     lower[s + nx],
                                             lower[s + nx + 1], upper[s],         upper[s + 1],
                                             upper[s + nx],     upper[s + nx + 1]};
                        // Not `cubeMask |= (g[q] >= 0) << q`: GCC 12 with -fsanitize=undefined
                        // (shift and bounds checks together) miscompiles that form on a local
                        // floating-point array, reading the index from garbage, so every cube
                        // came out uncrossed in the sanitized build.
                        int cubeMask = 0;
                        for (int q = 0; q < 8; ++q)
                            if (g[q] >= 0)
                                cubeMask |= 1 << q;
                        if (cubeMask == 0 || cubeMask == 255)
                            continue;
                        const uint64_t base =
                            uint64_t(i) + uint64_t(nx) * (uint64_t(j) + uint64_t(ny) * uint64_t(k));
                        const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                                 {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
                        for (int p = 0; p < 6; ++p) {
                            const int a = perms[p][0], b = perms[p][1];
                            const int corners[4] = {0, 1 << a, (1 << a) | (1 << b), 7};
                            int mask = 0;
                            for (int q = 0; q < 4; ++q)
                                mask |= ((cubeMask >> corners[q]) & 1) << q;
                            const CaseTriangles& ct = tab.cases[size_t(p)][size_t(mask)];
                            for (int t = 0; t < ct.count; ++t)
                                for (int q = 0; q < 3; ++q) {
                                    const TetEdge e = ct.tri[t][q];
                                    const uint64_t point = base + uint64_t(dOff[e.u]);
                                    out.push_back((point * kDirs + uint64_t(e.v ^ e.u) - 1) * 2 +
                                                  uint64_t((cubeMask >> e.u) & 1));
                                }
                        }
                    }
                std::swap(lower, upper);
                if ((total += (out.size() - before) / 3) > maxTriangles) {
                    tooLarge = true;
                    break;
                }
            }
            lastSize = out.size();
        }
    });
    const double keysMs = tt.elapsedMs();
    tt.reset();
    if (tooLarge)
        throw MeshTooLarge("the mesh would have more than " + std::to_string(maxTriangles) +
                           " triangles");

    // Vertices: the crossed edges in key order (lattice order), whatever the chunking was. Each
    // chunk sorts its own keys; chunk c's lattice points lie in slices [k0, k1] and only its
    // top slice is shared (with chunk c + 1's bottom), so the sorted runs join in chunk order
    // once each bottom slice is united with the previous chunk's top.
    size_t corners = 0;
    for (const auto& k : keys)
        corners += k.size();
    std::vector<std::vector<uint64_t>> sorted(chunks);
    auto sliceOf = [&](uint64_t key) { return int64_t((key >> 1) / kDirs / slice); };
    std::vector<size_t> topStart(chunks); // first key of chunk c in its top slice
    parallelFor(chunks, [&](size_t c0, size_t c1) {
        for (size_t c = c0; c < c1; ++c) {
            std::vector<uint64_t>& u = sorted[c];
            u = keys[c];
            std::sort(u.begin(), u.end());
            u.erase(std::unique(u.begin(), u.end()), u.end());
            const int64_t top = std::min(layers, int64_t(c + 1) * chunkLayers);
            topStart[c] =
                size_t(std::partition_point(u.begin(), u.end(),
                                            [&](uint64_t k) { return sliceOf(k) < top; }) -
                       u.begin());
        }
    });
    // Chunk c contributes: (its keys below its top) united with chunk c - 1's top keys, which
    // all sort before chunk c's keys above its bottom slice.
    std::vector<std::vector<uint64_t>> joined(chunks);
    parallelFor(chunks, [&](size_t c0, size_t c1) {
        for (size_t c = c0; c < c1; ++c) {
            const std::vector<uint64_t>& u = sorted[c];
            std::vector<uint64_t>& out = joined[c];
            if (c == 0) {
                out.assign(u.begin(), u.begin() + std::ptrdiff_t(topStart[c]));
            } else {
                const std::vector<uint64_t>& prev = sorted[c - 1];
                out.reserve(topStart[c] + prev.size() - topStart[c - 1]);
                std::set_union(prev.begin() + std::ptrdiff_t(topStart[c - 1]), prev.end(),
                               u.begin(), u.begin() + std::ptrdiff_t(topStart[c]),
                               std::back_inserter(out));
            }
            if (c + 1 == chunks)
                out.insert(out.end(), u.begin() + std::ptrdiff_t(topStart[c]), u.end());
        }
    });
    sorted.clear();
    std::vector<uint64_t> edges;
    {
        size_t total = 0;
        std::vector<size_t> at(chunks);
        for (size_t c = 0; c < chunks; ++c) {
            at[c] = total;
            total += joined[c].size();
        }
        edges.resize(total);
        parallelFor(chunks, [&](size_t c0, size_t c1) {
            for (size_t c = c0; c < c1; ++c) {
                std::copy(joined[c].begin(), joined[c].end(),
                          edges.begin() + std::ptrdiff_t(at[c]));
                std::vector<uint64_t>().swap(joined[c]);
            }
        });
    }
    if (edges.size() > size_t(UINT32_MAX))
        throw MeshTooLarge("the mesh would have more than 2^32 vertices");

    mesh.vertices.resize(edges.size());
    mesh.normals.resize(edges.size());
    const double sortMs = tt.elapsedMs();
    tt.reset();
    parallelFor(
        edges.size(),
        [&](size_t b, size_t e) {
            for (size_t v = b; v < e; ++v) {
                const uint64_t key = edges[v];
                const bool lowInside = key & 1;
                const uint64_t dir = (key >> 1) % kDirs + 1, point = (key >> 1) / kDirs;
                const int64_t i = int64_t(point % uint64_t(nx)),
                              j = int64_t(point / uint64_t(nx) % uint64_t(ny)),
                              k = int64_t(point / slice);
                const Vec3 lo = L.point(i, j, k);
                const Vec3 hi = L.point(i + int64_t(dir & 1), j + int64_t(dir >> 1 & 1),
                                        k + int64_t(dir >> 2 & 1));
                source.place(lowInside ? lo : hi, lowInside ? hi : lo, mesh.vertices[v],
                             mesh.normals[v]);
            }
        },
        256);

    const double placeMs = tt.elapsedMs();
    tt.reset();
    mesh.triangles.resize(corners / 3);
    size_t offset = 0;
    std::vector<size_t> firstTriangle(chunks);
    for (size_t c = 0; c < chunks; ++c) {
        firstTriangle[c] = offset;
        offset += keys[c].size() / 3;
    }
    parallelFor(chunks, [&](size_t c0, size_t c1) {
        for (size_t c = c0; c < c1; ++c) {
            const std::vector<uint64_t>& k = keys[c];
            for (size_t t = 0; t < k.size() / 3; ++t)
                for (int q = 0; q < 3; ++q)
                    mesh.triangles[firstTriangle[c] + t][size_t(q)] = uint32_t(
                        std::lower_bound(edges.begin(), edges.end(), k[3 * t + size_t(q)]) -
                        edges.begin());
        }
    });
    spdlog::debug("iso-surface: lattice and keys {:.0f} ms, sorted edges {:.0f} ms, vertices "
                  "placed {:.0f} ms, triangles {:.0f} ms",
                  keysMs, sortMs, placeMs, tt.elapsedMs());
    return mesh;
}

} // namespace k10

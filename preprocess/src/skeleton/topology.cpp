#include "k10/preprocess/skeleton/topology.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <numeric>
#include <vector>

#include "k10/util/parallel_for.hpp"

namespace k10 {
namespace {

// Components are counted on row runs (maximal x-intervals of equal value) joined with a
// union-find: one pass over the voxels, then work proportional to the number of runs, instead of a
// voxel-by-voxel flood fill.
struct RowRuns {
    std::vector<uint32_t> rowStart;  // runs of row r: [rowStart[r], rowStart[r + 1])
    std::vector<int32_t> begin, end; // [begin, end) in x
};

RowRuns extractRuns(const GridGeometry& grid, const uint8_t* inside, bool value) {
    const auto& d = grid.dims;
    RowRuns runs;
    const size_t rows = size_t(d[1] * d[2]);
    runs.rowStart.resize(rows + 1);
    for (size_t r = 0; r < rows; ++r) {
        runs.rowStart[r] = uint32_t(runs.begin.size());
        const uint8_t* row = inside + r * size_t(d[0]);
        int64_t i = 0;
        while (i < d[0]) {
            while (i < d[0] && (row[i] != 0) != value)
                ++i;
            if (i == d[0])
                break;
            const int64_t s = i;
            while (i < d[0] && (row[i] != 0) == value)
                ++i;
            runs.begin.push_back(int32_t(s));
            runs.end.push_back(int32_t(i));
        }
    }
    runs.rowStart[rows] = uint32_t(runs.begin.size());
    return runs;
}

struct DisjointSets {
    std::vector<uint32_t> parent;
    explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t a) {
        while (parent[a] != a) {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        return a;
    }
    void unite(uint32_t a, uint32_t b) {
        a = find(a);
        b = find(b);
        if (a != b)
            parent[std::max(a, b)] = std::min(a, b);
    }
};

// Joins the runs of row r with those of an earlier row q. Runs [b, e) and [b', e') touch when
// they overlap (6-adjacency) or overlap after growing by one voxel (26-adjacency, diagonal rows).
void joinRows(const RowRuns& runs, size_t r, size_t q, int slack, DisjointSets& sets) {
    uint32_t a = runs.rowStart[r], aEnd = runs.rowStart[r + 1];
    uint32_t b = runs.rowStart[q], bEnd = runs.rowStart[q + 1];
    while (a < aEnd && b < bEnd) {
        if (runs.begin[b] < runs.end[a] + slack && runs.begin[a] < runs.end[b] + slack)
            sets.unite(a, b);
        // Advance the run that ends first; the other may still touch the next one.
        if (runs.end[a] < runs.end[b])
            ++a;
        else
            ++b;
    }
}

// Components of the voxels equal to `value`. full26: 26-adjacency, else 6. With outsideJoins,
// runs touching the grid border join one extra "outside" set, which always counts.
int countComponents(const GridGeometry& grid, const uint8_t* inside, bool value, bool full26,
                    bool outsideJoins) {
    const auto& d = grid.dims;
    const RowRuns runs = extractRuns(grid, inside, value);
    const uint32_t outside = uint32_t(runs.begin.size());
    DisjointSets sets(runs.begin.size() + 1);
    const int slack = full26 ? 1 : 0;
    for (int64_t k = 0; k < d[2]; ++k)
        for (int64_t j = 0; j < d[1]; ++j) {
            const size_t r = size_t(j + d[1] * k);
            if (runs.rowStart[r] == runs.rowStart[r + 1])
                continue;
            if (outsideJoins) {
                const bool borderRow = j == 0 || k == 0 || j == d[1] - 1 || k == d[2] - 1;
                for (uint32_t a = runs.rowStart[r]; a < runs.rowStart[r + 1]; ++a)
                    if (borderRow || runs.begin[a] == 0 || runs.end[a] == d[0])
                        sets.unite(a, outside);
            }
            if (j > 0)
                joinRows(runs, r, r - size_t(1), slack, sets);
            if (k > 0) {
                const size_t below = r - size_t(d[1]);
                joinRows(runs, r, below, slack, sets);
                if (full26) {
                    if (j > 0)
                        joinRows(runs, r, below - 1, slack, sets);
                    if (j + 1 < d[1])
                        joinRows(runs, r, below + 1, slack, sets);
                }
            }
        }
    const uint32_t outsideRoot = sets.find(outside);
    int components = outsideJoins ? 1 : 0;
    for (uint32_t a = 0; a < outside; ++a)
        if (sets.find(a) == a && (!outsideJoins || a != outsideRoot))
            ++components;
    return components;
}

} // namespace

int countObjectComponents(const BinaryVolume& object) {
    return countComponents(object.grid, object.inside.data(), true, true, false);
}

int countBackgroundComponents(const BinaryVolume& object) {
    return countComponents(object.grid, object.inside.data(), false, false, true);
}

int64_t eulerCharacteristic(const BinaryVolume& object) {
    return eulerCharacteristic(object.grid, object.inside);
}

int64_t eulerCharacteristic(const GridGeometry& grid, const std::vector<uint8_t>& inside) {
    // Each lattice cell (vertex, edge, face, cube) of the closed-cube complex is present when any
    // voxel incident to it is inside. Walking the vertex lattice (dims + 1 per axis) and looking
    // at the 2x2x2 voxels around each vertex counts every cell once: a cell is attributed to its
    // lowest-corner vertex. The four voxel rows around a row of vertices are copied into rows
    // with one background voxel at each end, so the grid needs no padded copy.
    const auto& d = grid.dims;
    const int64_t nx = d[0], ny = d[1], nz = d[2];
    std::atomic<int64_t> chi{0};
    parallelFor(size_t(nz + 1), [&](size_t z0, size_t z1) {
        std::vector<uint8_t> rows(size_t(4 * (nx + 2)), 0);
        uint8_t* r[4] = {rows.data() + 1, rows.data() + (nx + 2) + 1,
                         rows.data() + 2 * (nx + 2) + 1, rows.data() + 3 * (nx + 2) + 1};
        auto load = [&](uint8_t* dst, int64_t y, int64_t z) {
            if (y < 0 || z < 0 || y >= ny || z >= nz) {
                std::fill(dst, dst + nx, uint8_t(0));
                return;
            }
            const uint8_t* src = inside.data() + grid.index(0, y, z);
            for (int64_t i = 0; i < nx; ++i)
                dst[i] = src[i] ? 1 : 0;
        };
        int64_t V = 0, E = 0, F = 0, C = 0;
        for (int64_t z = int64_t(z0); z < int64_t(z1); ++z)
            for (int64_t y = 0; y <= ny; ++y) {
                // r[0] = (y-1, z-1), r[1] = (y, z-1), r[2] = (y-1, z), r[3] = (y, z).
                load(r[0], y - 1, z - 1);
                load(r[1], y, z - 1);
                load(r[2], y - 1, z);
                load(r[3], y, z);
                for (int64_t x = 0; x <= nx; ++x) {
                    const int a000 = r[0][x - 1], a100 = r[0][x];
                    const int a010 = r[1][x - 1], a110 = r[1][x];
                    const int a001 = r[2][x - 1], a101 = r[2][x];
                    const int a011 = r[3][x - 1], a111 = r[3][x];
                    V += (a000 | a100 | a010 | a110 | a001 | a101 | a011 | a111);
                    // Edges from this vertex towards +x, +y, +z: each touches 4 voxels.
                    E += (a100 | a110 | a101 | a111); // +x edge
                    E += (a010 | a110 | a011 | a111); // +y edge
                    E += (a001 | a101 | a011 | a111); // +z edge
                    // Faces spanned from this vertex in +x+y, +x+z, +y+z: each touches 2 voxels.
                    F += (a110 | a111);
                    F += (a101 | a111);
                    F += (a011 | a111);
                    C += a111;
                }
            }
        chi += V - E + F - C;
    });
    return chi;
}

Topology bettiNumbers(const BinaryVolume& object) {
    return bettiNumbers(object.grid, object.inside);
}

Topology bettiNumbers(const GridGeometry& grid, const std::vector<uint8_t>& inside) {
    Topology t;
    // The two component counts are serial walks: they run side by side.
    int counts[2] = {0, 0};
    parallelFor(
        2,
        [&](size_t b, size_t e) {
            for (size_t task = b; task < e; ++task)
                counts[task] = task == 0 ? countComponents(grid, inside.data(), true, true, false)
                                         : countComponents(grid, inside.data(), false, false, true);
        },
        1);
    t.b0 = counts[0];
    t.b2 = counts[1] - 1;
    const int64_t chi = eulerCharacteristic(grid, inside);
    t.b1 = int(int64_t(t.b0) + t.b2 - chi);
    return t;
}

} // namespace k10

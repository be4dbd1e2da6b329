#include "k10/preprocess/skeleton/distance_transform.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "k10/preprocess/support/huge_pages.hpp"
#include "k10/util/parallel_for.hpp"
#include "lower_envelope.hpp"

namespace k10 {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBlock = 32; // columns gathered together so strided passes use whole cache lines
} // namespace

void lowerEnvelopeOfSites(const int* pos, const double* f, int count, double w2, int n, int* v,
                          double* z, int* best) {
    if (count == 0) {
        std::fill(best, best + n, -1);
        return;
    }
    detail::lowerEnvelope([pos](int i) { return pos[i]; }, f, count, w2, 0, n, v, z, best);
}

namespace {

// Lower envelope of the parabolas f[s] + ((u - s) * w)^2 over the sites s = 0 .. m-1 of a run of
// object voxels closed by two background sites (f[0] = f[m-1] = 0), evaluated at u = 1 .. m-2:
// best[u] = the minimising site. A site beyond a background voxel never wins (its f is >= 0 and it
// is farther), so each run is independent, and background voxels need no envelope at all.
// Scratch v and z hold m and m + 1 entries.
void runEnvelope(const double* f, int m, double w2, int* v, double* z, int* best) {
    detail::lowerEnvelope([](int i) { return i; }, f, m, w2, 1, m - 1, v, z, best);
}

// Per-thread scratch of runEnvelope for runs up to n voxels.
struct RunScratch {
    std::vector<double> f;
    std::vector<int> v, best;
    std::vector<double> z;
    explicit RunScratch(int n)
        : f(size_t(n) + 2), v(size_t(n) + 2), best(size_t(n) + 2), z(size_t(n) + 3) {}
};

float towardZero(double d) {
    float r = float(d);
    if (double(r) > d)
        r = std::nextafter(r, 0.0f);
    return r;
}

// Offsets to the nearest background voxel found by the x and y passes, two per voxel, packed in
// one word P (0 on background: an object voxel is at least one voxel from the background).
// With 16-bit halves the words live in the output floats themselves and the z pass overwrites
// them in place (5 bytes per voxel in all); otherwise a separate 64-bit buffer holds them.
template <class P> struct OffsetStore;
template <> struct OffsetStore<uint32_t> {
    float* cells;
    static constexpr int kShift = 16;
    uint32_t load(size_t i) const {
        uint32_t w;
        std::memcpy(&w, cells + i, sizeof w);
        return w;
    }
    void store(size_t i, uint32_t w) const { std::memcpy(cells + i, &w, sizeof w); }
};
template <> struct OffsetStore<uint64_t> {
    uint64_t* cells;
    static constexpr int kShift = 32;
    uint64_t load(size_t i) const { return cells[i]; }
    void store(size_t i, uint64_t w) const { cells[i] = w; }
};

template <class P> void separableEdt(const BinaryVolume& vol, OffsetStore<P> work, float* dt) {
    const auto& g = vol.grid;
    const int nx = int(g.dims[0]), ny = int(g.dims[1]), nz = int(g.dims[2]);
    const double sx = g.spacing[0], sy = g.spacing[1], sz = g.spacing[2];
    const size_t sliceSize = size_t(nx) * size_t(ny);
    constexpr int shift = OffsetStore<P>::kShift;
    constexpr P lowMask = (P(1) << shift) - 1;

    // Passes 1 and 2 fused per z-slice, so the x distances never leave the cache: the distance
    // along x to the nearest background voxel of the row, then the lower envelopes along y.
    parallelFor(
        size_t(nz),
        [&](size_t begin, size_t end) {
            std::vector<uint32_t> rowDist(sliceSize);
            RunScratch scratch(ny);
            for (size_t k = begin; k < end; ++k) {
                const uint8_t* in = vol.inside.data() + k * sliceSize;
                for (int j = 0; j < ny; ++j) {
                    const uint8_t* row = in + size_t(j) * size_t(nx);
                    uint32_t* d = rowDist.data() + size_t(j) * size_t(nx);
                    int last = -1; // virtual background just before the row
                    for (int i = 0; i < nx; ++i) {
                        if (!row[i])
                            last = i;
                        d[i] = uint32_t(i - last);
                    }
                    last = nx; // and just after it
                    for (int i = nx - 1; i >= 0; --i) {
                        if (!row[i])
                            last = i;
                        d[i] = row[i] ? std::min(d[i], uint32_t(last - i)) : 0;
                    }
                }
                const size_t base = k * sliceSize;
                for (int i = 0; i < nx; ++i) {
                    const uint32_t* col = rowDist.data() + i;
                    for (int a = 0; a < ny;) {
                        if (col[size_t(a) * size_t(nx)] == 0) {
                            ++a;
                            continue;
                        }
                        int b = a;
                        while (b < ny && col[size_t(b) * size_t(nx)] != 0)
                            ++b;
                        // Sites a-1 .. b: background (or the plane outside the grid) at both ends.
                        const int m = b - a + 2;
                        double* f = scratch.f.data();
                        f[0] = f[m - 1] = 0;
                        for (int u = 1; u < m - 1; ++u) {
                            const double p = double(col[size_t(a + u - 1) * size_t(nx)]) * sx;
                            f[u] = p * p;
                        }
                        runEnvelope(f, m, sy * sy, scratch.v.data(), scratch.z.data(),
                                    scratch.best.data());
                        for (int u = 1; u < m - 1; ++u) {
                            const int s = scratch.best[size_t(u)];
                            const P dx =
                                (s == 0 || s == m - 1) ? 0 : P(col[size_t(a + s - 1) * size_t(nx)]);
                            const P dy = P(u > s ? u - s : s - u);
                            work.store(base + size_t(a + u - 1) * size_t(nx) + size_t(i),
                                       dx | (dy << shift));
                        }
                        a = b;
                    }
                }
            }
        },
        1);

    // Pass 3, along z, on columns gathered in blocks of x so that each z step reads whole cache
    // lines. Values are exactly ((dx sx)^2 + (dy sy)^2) + (dz sz)^2, the brute-force expression.
    const int xBlocks = (nx + kBlock - 1) / kBlock;
    parallelFor(
        size_t(ny) * size_t(xBlocks),
        [&](size_t begin, size_t end) {
            std::vector<double> column(size_t(nz) * kBlock);
            RunScratch scratch(nz);
            for (size_t task = begin; task < end; ++task) {
                const int j = int(task / size_t(xBlocks));
                const int x0 = int(task % size_t(xBlocks)) * kBlock;
                const int bw = std::min(kBlock, nx - x0);
                const size_t base = size_t(j) * size_t(nx) + size_t(x0);
                for (int t = 0; t < nz; ++t)
                    for (int c = 0; c < bw; ++c) {
                        const P w = work.load(base + size_t(t) * sliceSize + size_t(c));
                        const double dx = double(w & lowMask) * sx, dy = double(w >> shift) * sy;
                        column[size_t(c) * size_t(nz) + size_t(t)] = dx * dx + dy * dy;
                    }
                for (int c = 0; c < bw; ++c) {
                    const double* col = column.data() + size_t(c) * size_t(nz);
                    float* out = dt + base + size_t(c);
                    for (int a = 0; a < nz;) {
                        if (col[a] == 0) {
                            out[size_t(a) * sliceSize] = 0.0f;
                            ++a;
                            continue;
                        }
                        int b = a;
                        while (b < nz && col[b] != 0)
                            ++b;
                        const int m = b - a + 2;
                        double* f = scratch.f.data();
                        f[0] = f[m - 1] = 0;
                        std::copy(col + a, col + b, f + 1);
                        runEnvelope(f, m, sz * sz, scratch.v.data(), scratch.z.data(),
                                    scratch.best.data());
                        for (int u = 1; u < m - 1; ++u) {
                            const int s = scratch.best[size_t(u)];
                            const double d = double(u - s) * sz;
                            out[size_t(a + u - 1) * sliceSize] = towardZero(f[s] + d * d);
                        }
                        a = b;
                    }
                }
            }
        },
        4);
}

} // namespace

std::vector<float> squaredDistanceTransform(const BinaryVolume& vol) {
    const auto& g = vol.grid;
    std::vector<float> dt = hugePageVector<float>(g.voxelCount());
    if (g.voxelCount() == 0)
        return dt;
    // Offsets along x and y are at most half the row (the grid's outside is background).
    const int64_t reach = std::max(g.dims[0], g.dims[1]) / 2 + 1;
    if (reach < (int64_t(1) << 16)) {
        separableEdt<uint32_t>(vol, OffsetStore<uint32_t>{dt.data()}, dt.data());
    } else {
        std::vector<uint64_t> wide = hugePageVector<uint64_t>(g.voxelCount());
        separableEdt<uint64_t>(vol, OffsetStore<uint64_t>{wide.data()}, dt.data());
    }
    return dt;
}

} // namespace k10

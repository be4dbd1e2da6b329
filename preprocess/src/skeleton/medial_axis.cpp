#include "k10/preprocess/skeleton/medial_axis.hpp"

#include <algorithm>
#include <bit>
#include <limits>

#include "k10/preprocess/skeleton/distance_transform.hpp"
#include "k10/preprocess/support/huge_pages.hpp"
#include "k10/util/parallel_for.hpp"

namespace k10 {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr int kBlock = 32; // columns gathered together so the z pass reads whole cache lines

// Per-thread scratch for the envelopes of one line of up to n voxels.
struct LineScratch {
    std::vector<int> pos, v, best;
    std::vector<double> f, z;
    std::vector<uint32_t> site;
    explicit LineScratch(int n)
        : pos(size_t(n)), v(size_t(n)), best(size_t(n)), f(size_t(n)), z(size_t(n) + 1),
          site(size_t(n)) {}
};

// One run of object voxels [0, n) of a line: sites (count of them, in scratch.pos / f / site) are
// the voxels holding a label; every voxel of the run gets the label of the site minimising
// f + (du w)^2 when that power is negative, else none. The run can be treated alone: a power is
// negative only inside a ball, and the balls hold no background voxel.
template <class Write> void labelRun(LineScratch& s, int count, int n, double w, Write&& write) {
    lowerEnvelopeOfSites(s.pos.data(), s.f.data(), count, w * w, n, s.v.data(), s.z.data(),
                         s.best.data());
    for (int u = 0; u < n; ++u) {
        const int b = s.best[size_t(u)];
        if (b < 0) {
            write(u, kNone);
            continue;
        }
        const double d = double(u - s.pos[size_t(b)]) * w;
        write(u, s.f[size_t(b)] + d * d < 0 ? s.site[size_t(b)] : kNone);
    }
}

} // namespace

MedialBalls reducedMedialAxis(const GridGeometry& g, const std::vector<float>& dt) {
    const int nx = int(g.dims[0]), ny = int(g.dims[1]), nz = int(g.dims[2]);
    const size_t count = g.voxelCount();
    const size_t sliceSize = size_t(nx) * size_t(ny);
    const double sx = g.spacing[0], sy = g.spacing[1], sz = g.spacing[2];
    // label[q] = voxel index of the site p minimising |q - p|^2 - DT(p) (the power labelling),
    // computed axis by axis; only the labels are stored, the powers are recomputed from them
    // (4 bytes per voxel instead of 8). Only object voxels (DT > 0) carry labels: every site is
    // one, and a power is negative only inside a ball, which holds no background voxel.
    std::vector<uint32_t> label = hugePageVector<uint32_t>(count, kNone);
    if (count == 0)
        return {};

    // Passes along x then y, fused per z-slice so the slice stays in cache.
    parallelFor(
        size_t(nz),
        [&](size_t begin, size_t end) {
            LineScratch s(std::max(nx, ny));
            for (size_t k = begin; k < end; ++k) {
                const size_t slice = k * sliceSize;
                // x: every object voxel is a site, with f = -DT.
                for (int j = 0; j < ny; ++j) {
                    const size_t row = slice + size_t(j) * size_t(nx);
                    for (int a = 0; a < nx;) {
                        if (!(dt[row + size_t(a)] > 0)) {
                            ++a;
                            continue;
                        }
                        int b = a;
                        while (b < nx && dt[row + size_t(b)] > 0)
                            ++b;
                        for (int t = a; t < b; ++t) {
                            s.pos[size_t(t - a)] = t - a;
                            s.f[size_t(t - a)] = -double(dt[row + size_t(t)]);
                            s.site[size_t(t - a)] = uint32_t(row + size_t(t));
                        }
                        labelRun(s, b - a, b - a, sx,
                                 [&](int u, uint32_t l) { label[row + size_t(a + u)] = l; });
                        a = b;
                    }
                }
                // y: sites are the labelled voxels, f = (dx sx)^2 - DT of their label.
                for (int i = 0; i < nx; ++i) {
                    const size_t col = slice + size_t(i);
                    auto at = [&](int t) { return col + size_t(t) * size_t(nx); };
                    for (int a = 0; a < ny;) {
                        if (!(dt[at(a)] > 0)) {
                            ++a;
                            continue;
                        }
                        int b = a, sites = 0;
                        for (; b < ny && dt[at(b)] > 0; ++b) {
                            const uint32_t p = label[at(b)];
                            if (p == kNone)
                                continue;
                            const double dx =
                                double(i - int(p - (slice + size_t(b) * size_t(nx)))) * sx;
                            s.pos[size_t(sites)] = b - a;
                            s.f[size_t(sites)] = -double(dt[p]) + dx * dx;
                            s.site[size_t(sites)] = p;
                            ++sites;
                        }
                        labelRun(s, sites, b - a, sy,
                                 [&](int u, uint32_t l) { label[at(a + u)] = l; });
                        a = b;
                    }
                }
            }
        },
        1);

    // Pass along z on blocks of x-neighbouring columns: f = ((dx sx)^2 - DT) + (dy sy)^2.
    const int xBlocks = (nx + kBlock - 1) / kBlock;
    parallelFor(
        size_t(ny) * size_t(xBlocks),
        [&](size_t begin, size_t end) {
            LineScratch s(nz);
            std::vector<uint32_t> column(size_t(nz) * kBlock);
            for (size_t task = begin; task < end; ++task) {
                const int j = int(task / size_t(xBlocks));
                const int x0 = int(task % size_t(xBlocks)) * kBlock;
                const int bw = std::min(kBlock, nx - x0);
                const size_t base = size_t(j) * size_t(nx) + size_t(x0);
                for (int t = 0; t < nz; ++t)
                    for (int c = 0; c < bw; ++c)
                        column[size_t(c) * size_t(nz) + size_t(t)] =
                            label[base + size_t(t) * sliceSize + size_t(c)];
                for (int c = 0; c < bw; ++c) {
                    const uint32_t* col = column.data() + size_t(c) * size_t(nz);
                    const size_t q0 = base + size_t(c);
                    const int x = x0 + c;
                    auto at = [&](int t) { return q0 + size_t(t) * sliceSize; };
                    for (int a = 0; a < nz;) {
                        if (!(dt[at(a)] > 0)) {
                            ++a;
                            continue;
                        }
                        int b = a, sites = 0;
                        for (; b < nz && dt[at(b)] > 0; ++b) {
                            const uint32_t p = col[b];
                            if (p == kNone)
                                continue;
                            const uint32_t inSlice = uint32_t(p - size_t(b) * sliceSize);
                            const uint32_t py = inSlice / uint32_t(nx),
                                           px = inSlice - py * uint32_t(nx);
                            const double dx = double(x - int(px)) * sx;
                            const double dy = double(j - int(py)) * sy;
                            s.pos[size_t(sites)] = b - a;
                            s.f[size_t(sites)] = (-double(dt[p]) + dx * dx) + dy * dy;
                            s.site[size_t(sites)] = p;
                            ++sites;
                        }
                        labelRun(s, sites, b - a, sz,
                                 [&](int u, uint32_t l) { label[at(a + u)] = l; });
                        a = b;
                    }
                }
            }
        },
        4);

    // The labels of object voxels are the reduced medial axis. Marking them in a bitmap gives
    // them sorted and free of duplicates without a sort; each site's rank in the bitmap then
    // indexes its power-cell count (the voxels it labels), which orders the minimality filter.
    const size_t words = (count + 63) / 64;
    std::vector<uint64_t> isSite(words, 0);
    for (size_t q = 0; q < count; ++q)
        if (label[q] != kNone)
            isSite[label[q] >> 6] |= uint64_t(1) << (label[q] & 63);
    std::vector<uint32_t> rankBefore(words);
    uint32_t sites = 0;
    for (size_t w = 0; w < words; ++w) {
        rankBefore[w] = sites;
        sites += uint32_t(std::popcount(isSite[w]));
    }
    MedialBalls balls;
    balls.centre.reserve(sites);
    balls.squaredRadius.reserve(sites);
    balls.cellVoxels.assign(sites, 0);
    for (size_t w = 0; w < words; ++w)
        for (uint64_t bits = isSite[w]; bits; bits &= bits - 1) {
            const size_t p = w * 64 + size_t(std::countr_zero(bits));
            balls.centre.push_back(uint32_t(p));
            balls.squaredRadius.push_back(dt[p]);
        }
    for (size_t q = 0; q < count; ++q) {
        const uint32_t p = label[q];
        if (p == kNone)
            continue;
        const uint64_t below = isSite[p >> 6] & ((uint64_t(1) << (p & 63)) - 1);
        ++balls.cellVoxels[rankBefore[p >> 6] + uint32_t(std::popcount(below))];
    }
    return balls;
}

} // namespace k10

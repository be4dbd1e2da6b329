#include "k10/preprocess/pyramid/potential_grid.hpp"

#include <algorithm>
#include <atomic>
#include <limits>

#include "k10/preprocess/skeleton/simple_point.hpp"
#include "k10/preprocess/voxel/ball_slabs.hpp"
#include "k10/util/parallel_for.hpp"

namespace k10 {

PotentialGrid::PotentialGrid(const BinaryVolume& object, double radiusFactor, double threshold)
    : object_(object), k_(radiusFactor), eps_(threshold), field_(object.grid.voxelCount(), 0.0f),
      surface_(object.grid.voxelCount(), 0) {
    for (int a = 0; a < 3; ++a)
        blockDims_[a] = (object.grid.dims[a] + kBlock - 1) / kBlock;
    // The field is 0 everywhere until build().
    const float inf = std::numeric_limits<float>::infinity();
    const bool zeroIn = 0.0f >= float(eps_);
    blockLowestIn_.assign(size_t(blockDims_[0] * blockDims_[1] * blockDims_[2]),
                          zeroIn ? 0.0f : inf);
    blockHighestOut_.assign(blockLowestIn_.size(), zeroIn ? -inf : 0.0f);
    recount();
}

void PotentialGrid::recount() {
    std::atomic<int64_t> tp{0}, fp{0}, fn{0};
    const size_t n = field_.size();
    parallelFor(
        n,
        [&](size_t b, size_t e) {
            int64_t t = 0, p = 0, f = 0;
            for (size_t v = b; v < e; ++v) {
                const bool in = surface_[v], obj = object_.inside[v];
                t += in && obj;
                p += in && !obj;
                f += !in && obj;
            }
            tp += t;
            fp += p;
            fn += f;
        },
        1 << 20);
    tp_ = tp;
    fp_ = fp;
    fn_ = fn;
    // Misclassified voxels per block, for errorsNear().
    const GridGeometry& g = object_.grid;
    blockErrors_.assign(blockLowestIn_.size(), 0);
    parallelFor(size_t(blockDims_[2]), [&](size_t b0, size_t b1) {
        for (int64_t k = int64_t(b0) * kBlock; k < std::min(g.dims[2], int64_t(b1) * kBlock); ++k)
            for (int64_t j = 0; j < g.dims[1]; ++j) {
                const size_t row = g.index(0, j, k);
                for (int64_t i = 0; i < g.dims[0]; ++i)
                    if (surface_[row + size_t(i)] != object_.inside[row + size_t(i)])
                        ++blockErrors_[blockOf(i, j, k)];
            }
    });
}

void PotentialGrid::build(const BallSet& balls) {
    const GridGeometry& g = object_.grid;
    std::fill(field_.begin(), field_.end(), 0.0f);
    const int64_t nz = g.dims[2];
    const int64_t slab = 4;
    const int64_t slabs = (nz + slab - 1) / slab;
    // Each ball is evaluated by the slabs its support crosses; threads own disjoint slabs.
    const std::vector<std::vector<uint32_t>> bySlab = ballsBySlab(g, balls, k_, slab);
    const size_t slice = size_t(g.dims[0] * g.dims[1]);
    parallelFor(size_t(slabs), [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
            const size_t lo = size_t(s) * slab * slice,
                         hi = std::min<size_t>(field_.size(), (size_t(s) + 1) * slab * slice);
            for (uint32_t b : bySlab[s])
                splatBall(kernelBallOf(balls, b), int64_t(s) * slab,
                          std::min<int64_t>(nz, (int64_t(s) + 1) * slab));
            for (size_t v = lo; v < hi; ++v)
                surface_[v] = field_[v] >= float(eps_);
        }
    });
    parallelFor(size_t(blockDims_[2]), [&](size_t b0, size_t b1) {
        for (size_t bk = b0; bk < b1; ++bk) {
            const int64_t lo[3] = {0, 0, int64_t(bk) * kBlock},
                          hi[3] = {g.dims[0] - 1, g.dims[1] - 1,
                                   std::min(g.dims[2], int64_t(bk + 1) * kBlock) - 1};
            refreshBlocks(lo, hi);
        }
    });
    recount();
}

void PotentialGrid::splatBall(const KernelBall& b, int64_t kLo, int64_t kHi) {
    // Adds the ball's kernel to the field on slices [kLo, kHi): float arithmetic, branch-free
    // over each row's span so the loop vectorises (build only; apply() has its own exact path).
    const GridGeometry& g = object_.grid;
    const double R = k_ * double(b.radius);
    if (!(R > 0))
        return;
    const double R2 = R * R;
    const double gx = (b.x - g.origin[0]) / g.spacing[0], gy = (b.y - g.origin[1]) / g.spacing[1],
                 gz = (b.z - g.origin[2]) / g.spacing[2];
    const float inv = float(1.0 / R2), s = b.strength, sx = float(g.spacing[0]);
    const int64_t k0 = std::max<int64_t>(kLo, int64_t(std::ceil(gz - R / g.spacing[2])));
    const int64_t k1 = std::min<int64_t>(kHi - 1, int64_t(std::floor(gz + R / g.spacing[2])));
    for (int64_t k = k0; k <= k1; ++k) {
        const double dz = (double(k) - gz) * g.spacing[2];
        const double remZ = R2 - dz * dz;
        if (remZ <= 0)
            continue;
        const double ry = std::sqrt(remZ) / g.spacing[1];
        const int64_t j0 = std::max<int64_t>(0, int64_t(std::ceil(gy - ry)));
        const int64_t j1 = std::min<int64_t>(g.dims[1] - 1, int64_t(std::floor(gy + ry)));
        for (int64_t j = j0; j <= j1; ++j) {
            const double dy = (double(j) - gy) * g.spacing[1];
            const double remY = remZ - dy * dy;
            if (remY <= 0)
                continue;
            const double rx = std::sqrt(remY) / g.spacing[0];
            const int64_t i0 = std::max<int64_t>(0, int64_t(std::ceil(gx - rx)));
            const int64_t i1 = std::min<int64_t>(g.dims[0] - 1, int64_t(std::floor(gx + rx)));
            float* row = field_.data() + g.index(0, j, k);
            const float dyz = float(dy * dy + dz * dz), cx = float(gx);
            // 32-bit index: int-to-float conversion vectorises on SSE2, 64-bit does not.
            for (int32_t i = int32_t(i0); i <= int32_t(i1); ++i) {
                const float dx = (float(i) - cx) * sx;
                const float u = std::max(0.0f, 1.0f - (dx * dx + dyz) * inv);
                row[i] += s * u * u;
            }
        }
    }
}

BinaryVolume PotentialGrid::surfaceVolume() const {
    BinaryVolume out(object_.grid);
    out.inside = surface_;
    return out;
}

namespace {

// Per-voxel change of the field when `from` is replaced by `to` (either may be null), row by row
// over the voxels of a block; both evaluate() and apply() use it, so a flip predicted from the
// change is exactly the flip the update makes.
struct BallChange {
    bool present = false;
    double gx = 0, gy = 0, gz = 0, R2 = 0, inv = 0, strength = 0;
    void set(const KernelBall* b, const GridGeometry& g, double k) {
        present = b && b->radius > 0;
        if (!present)
            return;
        const double R = k * double(b->radius);
        R2 = R * R;
        inv = 1.0 / R2;
        strength = b->strength;
        gx = (b->x - g.origin[0]) / g.spacing[0];
        gy = (b->y - g.origin[1]) / g.spacing[1];
        gz = (b->z - g.origin[2]) / g.spacing[2];
    }
    // Smallest and largest kernel value over the voxel box [lo, hi] (grid indices, inclusive):
    // at the box's farthest and nearest points from the centre (0, 0 when absent).
    void range(const GridGeometry& g, const int64_t lo[3], const int64_t hi[3], double& fMin,
               double& fMax) const {
        fMin = fMax = 0;
        if (!present)
            return;
        const double c[3] = {gx, gy, gz};
        double nearD2 = 0, farD2 = 0;
        for (int a = 0; a < 3; ++a) {
            const double below = double(lo[a]) - c[a], above = c[a] - double(hi[a]);
            const double nearest = std::max({0.0, below, above}) * g.spacing[a];
            const double farthest = std::max(std::fabs(below), std::fabs(above)) * g.spacing[a];
            nearD2 += nearest * nearest;
            farD2 += farthest * farthest;
        }
        auto kernel = [&](double d2) {
            if (d2 >= R2)
                return 0.0;
            const double u = 1.0 - d2 * inv;
            return strength * u * u;
        };
        fMax = kernel(nearD2);
        fMin = kernel(farD2);
        if (fMin > fMax) // negative strength
            std::swap(fMin, fMax);
    }
    // Grid-index box of the support (inclusive), clipped to the grid; false if empty.
    bool box(const GridGeometry& g, int64_t lo[3], int64_t hi[3]) const {
        if (!present)
            return false;
        const double c[3] = {gx, gy, gz}, R = std::sqrt(R2);
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::max<int64_t>(0, int64_t(std::ceil(c[a] - R / g.spacing[a])));
            hi[a] = std::min<int64_t>(g.dims[a] - 1, int64_t(std::floor(c[a] + R / g.spacing[a])));
            if (lo[a] > hi[a])
                return false;
        }
        return true;
    }
};

} // namespace

bool PotentialGrid::supportBox(const KernelBall* from, const KernelBall* to, int64_t lo[3],
                               int64_t hi[3]) const {
    const GridGeometry& g = object_.grid;
    BallChange cf, ct;
    cf.set(from, g, k_);
    ct.set(to, g, k_);
    int64_t lo2[3], hi2[3];
    const bool hasF = cf.box(g, lo, hi), hasT = ct.box(g, lo2, hi2);
    if (!hasF && !hasT)
        return false;
    if (!hasF)
        for (int a = 0; a < 3; ++a) {
            lo[a] = lo2[a];
            hi[a] = hi2[a];
        }
    else if (hasT)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], lo2[a]);
            hi[a] = std::max(hi[a], hi2[a]);
        }
    return true;
}

template <class Fn>
void PotentialGrid::forEachChangedSpan(const KernelBall* from, const KernelBall* to,
                                       bool activeOnly, int64_t bkFirst, int64_t bkLast,
                                       Fn&& fn) const {
    const GridGeometry& g = object_.grid;
    BallChange cf, ct;
    cf.set(from, g, k_);
    ct.set(to, g, k_);
    int64_t lo[3], hi[3];
    if (!supportBox(from, to, lo, hi))
        return;
    // Blocks where no voxel can change side are skipped: with the lowest field value `in` of the
    // block's voxels on the surface (field >= eps) and the highest `out` of the others, and the
    // range [cLo, cHi] of the change over the block (from each kernel's value at the block's
    // nearest and farthest points), a voxel can leave the surface only if in + cLo < eps, and
    // enter it only if out + cHi >= eps. A small margin covers rounding. Most of a large ball's
    // support lies where the other balls keep the field high, or where its own kernel is too
    // weak to move the voxels near the surface across it.
    const double eps = eps_, margin = 1e-4;
    const double sx = g.spacing[0], sy = g.spacing[1], sz = g.spacing[2];
    const float cxF = float(cf.gx), cxT = float(ct.gx), fsx = float(sx);
    const float invF = float(cf.inv), invT = float(ct.inv);
    // The x-span of a row inside either support does not depend on the block: it is computed
    // once per row of a band of blocks (same j, k block), when the band's first block needs it.
    struct RowSpan {
        int64_t a, e; // unclipped union of the supports' spans (a > e: no support)
        float yzF, yzT, sF, sT;
        bool rowF, rowT;
    };
    RowSpan spans[kBlock * kBlock];
    for (int64_t bk = std::max(bkFirst, lo[2] / kBlock); bk <= std::min(bkLast, hi[2] / kBlock);
         ++bk) {
        const int64_t k0 = std::max(lo[2], bk * kBlock),
                      k1 = std::min(hi[2], bk * kBlock + kBlock - 1);
        for (int64_t bj = lo[1] / kBlock; bj <= hi[1] / kBlock; ++bj) {
            const int64_t j0 = std::max(lo[1], bj * kBlock),
                          j1 = std::min(hi[1], bj * kBlock + kBlock - 1);
            bool spansReady = false;
            auto computeSpans = [&] {
                for (int64_t k = k0; k <= k1; ++k) {
                    const double dzf = (double(k) - cf.gz) * sz, dzt = (double(k) - ct.gz) * sz;
                    for (int64_t j = j0; j <= j1; ++j) {
                        RowSpan& r = spans[(k - k0) * kBlock + (j - j0)];
                        const double dyf = (double(j) - cf.gy) * sy, dyt = (double(j) - ct.gy) * sy;
                        const double yzf = dyf * dyf + dzf * dzf, yzt = dyt * dyt + dzt * dzt;
                        r.rowF = cf.present && yzf < cf.R2;
                        r.rowT = ct.present && yzt < ct.R2;
                        r.a = std::numeric_limits<int64_t>::max();
                        r.e = std::numeric_limits<int64_t>::min();
                        if (r.rowF) {
                            const double rx = std::sqrt(cf.R2 - yzf) / sx;
                            r.a = std::min(r.a, int64_t(std::ceil(cf.gx - rx)));
                            r.e = std::max(r.e, int64_t(std::floor(cf.gx + rx)));
                        }
                        if (r.rowT) {
                            const double rx = std::sqrt(ct.R2 - yzt) / sx;
                            r.a = std::min(r.a, int64_t(std::ceil(ct.gx - rx)));
                            r.e = std::max(r.e, int64_t(std::floor(ct.gx + rx)));
                        }
                        r.yzF = float(yzf);
                        r.yzT = float(yzt);
                        r.sF = r.rowF ? float(cf.strength) : 0.0f;
                        r.sT = r.rowT ? float(ct.strength) : 0.0f;
                    }
                }
                spansReady = true;
            };
            for (int64_t bi = lo[0] / kBlock; bi <= hi[0] / kBlock; ++bi) {
                const size_t block = size_t(bi + blockDims_[0] * (bj + blockDims_[1] * bk));
                if (activeOnly) {
                    const int64_t blo[3] = {bi * kBlock, bj * kBlock, bk * kBlock};
                    const int64_t bhi[3] = {std::min(g.dims[0], blo[0] + kBlock) - 1,
                                            std::min(g.dims[1], blo[1] + kBlock) - 1,
                                            std::min(g.dims[2], blo[2] + kBlock) - 1};
                    double fMinF = 0, fMaxF = 0, fMinT = 0, fMaxT = 0;
                    cf.range(g, blo, bhi, fMinF, fMaxF);
                    ct.range(g, blo, bhi, fMinT, fMaxT);
                    const double in = blockLowestIn_[block], out = blockHighestOut_[block];
                    const double cLo = fMinT - fMaxF, cHi = fMaxT - fMinF;
                    const bool canLeave = in + cLo - margin < eps;
                    const bool canEnter = out + cHi + margin >= eps;
                    if (!canLeave && !canEnter)
                        continue;
                }
                if (!spansReady)
                    computeSpans();
                const int64_t i0 = std::max(lo[0], bi * kBlock),
                              i1 = std::min(hi[0], bi * kBlock + kBlock - 1);
                for (int64_t k = k0; k <= k1; ++k)
                    for (int64_t j = j0; j <= j1; ++j) {
                        const RowSpan& r = spans[(k - k0) * kBlock + (j - j0)];
                        if (!r.rowF && !r.rowT)
                            continue;
                        const int64_t a = std::max(r.a, i0), e = std::min(r.e, i1);
                        if (a > e)
                            continue;
                        const size_t row = g.index(0, j, k);
                        // Float, branch-free inside the span (the kernel clamps to 0 outside
                        // its support), the same expression for prediction and update.
                        const float yzF = r.yzF, yzT = r.yzT, sF = r.sF, sT = r.sT;
                        // A removal (or an addition) skips the absent kernel: 0 * u * u - x
                        // is exactly -x, so the change is bit-identical to the general one.
                        if (!r.rowT)
                            fn(block, row, int32_t(a), int32_t(e), [=](int32_t i) {
                                const float dxF = (float(i) - cxF) * fsx;
                                const float uF = std::max(0.0f, 1.0f - (dxF * dxF + yzF) * invF);
                                return -(sF * uF * uF);
                            });
                        else if (!r.rowF)
                            fn(block, row, int32_t(a), int32_t(e), [=](int32_t i) {
                                const float dxT = (float(i) - cxT) * fsx;
                                const float uT = std::max(0.0f, 1.0f - (dxT * dxT + yzT) * invT);
                                return sT * uT * uT;
                            });
                        else
                            fn(block, row, int32_t(a), int32_t(e), [=](int32_t i) {
                                const float dxF = (float(i) - cxF) * fsx,
                                            dxT = (float(i) - cxT) * fsx;
                                const float uF = std::max(0.0f, 1.0f - (dxF * dxF + yzF) * invF);
                                const float uT = std::max(0.0f, 1.0f - (dxT * dxT + yzT) * invT);
                                return sT * uT * uT - sF * uF * uF;
                            });
                    }
            }
        }
    }
}

int64_t PotentialGrid::evaluate(const KernelBall* from, const KernelBall* to) const {
    const float eps = float(eps_);
    int64_t delta = 0;
    forEachChangedSpan(from, to, true, 0, blockDims_[2],
                       [&](size_t, size_t row, int32_t a, int32_t e, auto&& change) {
                           const float* f = field_.data() + row;
                           const uint8_t* in = object_.inside.data() + row;
                           // Branch-free: side = +1 entering the surface, -1 leaving, 0 staying.
                           // Entering makes a background voxel an error and an object voxel
                           // right; leaving the reverse. Summed locally: the byte loads could
                           // alias a captured counter and force a store per voxel.
                           int32_t d = 0;
                           for (int32_t i = a; i <= e; ++i) {
                               const int side = int(f[i] + change(i) >= eps) - int(f[i] >= eps);
                               d += side * (1 - 2 * int(in[i]));
                           }
                           delta += d;
                       });
    return delta;
}

void PotentialGrid::refreshBlock(size_t block) {
    const GridGeometry& g = object_.grid;
    const int64_t bi = int64_t(block) % blockDims_[0],
                  bj = (int64_t(block) / blockDims_[0]) % blockDims_[1],
                  bk = int64_t(block) / (blockDims_[0] * blockDims_[1]);
    const float eps = float(eps_), inf = std::numeric_limits<float>::infinity();
    float lowestIn = inf, highestOut = -inf;
    const int64_t k1 = std::min(g.dims[2], bk * kBlock + kBlock),
                  j1 = std::min(g.dims[1], bj * kBlock + kBlock),
                  i1 = std::min(g.dims[0], bi * kBlock + kBlock);
    const int64_t i0 = bi * kBlock;
    if (i1 - i0 == kBlock) {
        // Whole rows of the block: per-lane bounds, so the loop vectorises (min and max are
        // exact, the lanes' order does not matter).
        float lo[kBlock], hi[kBlock];
        for (int64_t l = 0; l < kBlock; ++l) {
            lo[l] = inf;
            hi[l] = -inf;
        }
        for (int64_t k = bk * kBlock; k < k1; ++k)
            for (int64_t j = bj * kBlock; j < j1; ++j) {
                const float* f = field_.data() + g.index(i0, j, k);
                for (int64_t l = 0; l < kBlock; ++l) {
                    const bool in = f[l] >= eps; // the surface's own test
                    lo[l] = std::min(lo[l], in ? f[l] : inf);
                    hi[l] = std::max(hi[l], in ? -inf : f[l]);
                }
            }
        for (int64_t l = 0; l < kBlock; ++l) {
            lowestIn = std::min(lowestIn, lo[l]);
            highestOut = std::max(highestOut, hi[l]);
        }
    } else
        for (int64_t k = bk * kBlock; k < k1; ++k)
            for (int64_t j = bj * kBlock; j < j1; ++j) {
                const float* f = field_.data() + g.index(0, j, k);
                for (int64_t i = i0; i < i1; ++i) {
                    const bool in = f[i] >= eps;
                    lowestIn = std::min(lowestIn, in ? f[i] : inf);
                    highestOut = std::max(highestOut, in ? -inf : f[i]);
                }
            }
    blockLowestIn_[block] = lowestIn;
    blockHighestOut_[block] = highestOut;
}

void PotentialGrid::refreshBlocks(const int64_t lo[3], const int64_t hi[3]) {
    for (int64_t bk = lo[2] / kBlock; bk <= hi[2] / kBlock; ++bk)
        for (int64_t bj = lo[1] / kBlock; bj <= hi[1] / kBlock; ++bj)
            for (int64_t bi = lo[0] / kBlock; bi <= hi[0] / kBlock; ++bi)
                refreshBlock(size_t(bi + blockDims_[0] * (bj + blockDims_[1] * bk)));
}

uint32_t PotentialGrid::neighbourhood(int64_t i, int64_t j, int64_t k) const {
    const GridGeometry& g = object_.grid;
    uint32_t cube = 0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int64_t x = i + dx, y = j + dy, z = k + dz;
                if (!g.contains(x, y, z))
                    continue; // outside the grid is background
                if (surface_[g.index(x, y, z)])
                    cube |= 1u << ((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1));
            }
    return cube;
}

bool PotentialGrid::apply(const KernelBall* from, const KernelBall* to, bool guard,
                          int64_t* errorDelta) {
    return tryApply(from, to, guard, std::numeric_limits<int64_t>::max(), errorDelta) ==
           Outcome::applied;
}

int64_t PotentialGrid::collectFlips(const KernelBall* from, const KernelBall* to,
                                    std::vector<uint32_t>& flips, bool threaded) const {
    // The voxels that change side (only in blocks whose field bounds allows it), and the error
    // change they make, as evaluate() counts it.
    const float eps = float(eps_);
    flips.clear();
    int64_t predicted = 0;
    int64_t lo[3], hi[3];
    if (!supportBox(from, to, lo, hi))
        return 0; // nothing changes
    const int64_t bk0 = lo[2] / kBlock, bk1 = hi[2] / kBlock;
    // Large supports are split over threads by z-blocks; the flips are concatenated in block
    // order, the order the serial walk produces, so results do not depend on the thread count.
    const bool split =
        threaded && threadCount() > 1 &&
        (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) >= kParallelVoxels;
    auto detect = [&](int64_t first, int64_t last, std::vector<uint32_t>& out, int64_t& delta) {
        int64_t d = 0;
        forEachChangedSpan(from, to, true, first, last,
                           [&](size_t, size_t row, int32_t a, int32_t e, auto&& change) {
                               const float* f = field_.data() + row;
                               for (int32_t i = a; i <= e; ++i) {
                                   const bool before = f[i] >= eps, after = f[i] + change(i) >= eps;
                                   if (before != after) {
                                       const size_t v = row + size_t(i);
                                       out.push_back(uint32_t(v));
                                       d += (after != bool(object_.inside[v])) ? 1 : -1;
                                   }
                               }
                           });
        delta += d;
    };
    if (split) {
        const size_t slabs = size_t(bk1 - bk0 + 1);
        std::vector<std::vector<uint32_t>> flipsBySlab(slabs);
        std::vector<int64_t> deltaBySlab(slabs, 0);
        parallelFor(slabs, [&](size_t a, size_t b) {
            for (size_t t = a; t < b; ++t)
                detect(bk0 + int64_t(t), bk0 + int64_t(t), flipsBySlab[t], deltaBySlab[t]);
        });
        for (size_t t = 0; t < slabs; ++t) {
            flips.insert(flips.end(), flipsBySlab[t].begin(), flipsBySlab[t].end());
            predicted += deltaBySlab[t];
        }
    } else
        detect(bk0, bk1, flips, predicted);
    return predicted;
}

PotentialGrid::Outcome PotentialGrid::tryApply(const KernelBall* from, const KernelBall* to,
                                               bool guard, int64_t maxDelta, int64_t* errorDelta) {
    const int64_t predicted = collectFlips(from, to, flips_, true);
    if (errorDelta)
        *errorDelta = predicted;
    if (predicted > maxDelta)
        return Outcome::tooCostly;
    return applyFlips(from, to, guard, flips_, errorDelta);
}

PotentialGrid::Outcome PotentialGrid::applyFlips(const KernelBall* from, const KernelBall* to,
                                                 bool guard, const std::vector<uint32_t>& flips,
                                                 int64_t* errorDelta) {
    const Outcome outcome = flipSurface(guard, flips, errorDelta);
    if (outcome == Outcome::applied)
        updateField(from, to, true);
    return outcome;
}

PotentialGrid::Outcome PotentialGrid::flipSurface(bool guard, const std::vector<uint32_t>& flips,
                                                  int64_t* errorDelta) {
    if (errorDelta)
        *errorDelta = 0;
    const GridGeometry& g = object_.grid;
    const size_t nx = size_t(g.dims[0]), nxy = nx * size_t(g.dims[1]);
    if (guard && !flips.empty()) {
        // Flip simple voxels until none is left or no progress is made.
        std::vector<uint32_t> pending(flips), next;
        std::vector<uint32_t> flipped;
        while (!pending.empty()) {
            next.clear();
            for (uint32_t v : pending) {
                const int64_t i = int64_t(v % nx), j = int64_t((v / nx) % size_t(g.dims[1])),
                              k = int64_t(v / nxy);
                if (isSimplePoint(neighbourhood(i, j, k))) {
                    surface_[v] ^= 1;
                    flipped.push_back(v);
                } else
                    next.push_back(v);
            }
            if (next.size() == pending.size())
                break;
            pending.swap(next);
        }
        if (!pending.empty()) {
            for (uint32_t v : flipped)
                surface_[v] ^= 1;
            return Outcome::notSimple;
        }
    } else {
        for (uint32_t v : flips)
            surface_[v] ^= 1;
    }
    int64_t delta = 0;
    const size_t nxBlocks = size_t(blockDims_[0]), nyBlocks = size_t(blockDims_[1]);
    for (uint32_t v : flips) {
        const bool in = surface_[v], obj = object_.inside[v];
        const size_t block =
            (v % nx) / kBlock +
            nxBlocks * (((v / nx) % size_t(g.dims[1])) / kBlock + nyBlocks * ((v / nxy) / kBlock));
        blockErrors_[block] += in != obj ? 1 : -1;
        if (in && obj) {
            ++tp_;
            --fn_;
            delta -= 1;
        } else if (in && !obj) {
            ++fp_;
            delta += 1;
        } else if (!in && obj) {
            --tp_;
            ++fn_;
            delta += 1;
        } else {
            --fp_;
            delta -= 1;
        }
    }
    if (errorDelta)
        *errorDelta = delta;
    return Outcome::applied;
}

void PotentialGrid::updateField(const KernelBall* from, const KernelBall* to, bool threaded) {
    int64_t lo[3], hi[3];
    if (!supportBox(from, to, lo, hi))
        return; // nothing changes
    const int64_t bk0 = lo[2] / kBlock, bk1 = hi[2] / kBlock;
    const bool split =
        threaded && threadCount() > 1 &&
        (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) >= kParallelVoxels;
    // The field changes over the whole support, then the field bounds of the blocks where it
    // changed: only those the spans met, the others keep theirs.
    auto update = [&](int64_t first, int64_t last) {
        std::vector<uint32_t> touched;
        forEachChangedSpan(from, to, false, first, last,
                           [&](size_t block, size_t row, int32_t a, int32_t e, auto&& change) {
                               // A block's spans come one after the other.
                               if (touched.empty() || touched.back() != block)
                                   touched.push_back(uint32_t(block));
                               float* f = field_.data() + row;
                               for (int32_t i = a; i <= e; ++i)
                                   f[i] += change(i);
                           });
        for (uint32_t block : touched)
            refreshBlock(block);
    };
    if (split)
        parallelFor(size_t(bk1 - bk0 + 1),
                    [&](size_t a, size_t b) { update(bk0 + int64_t(a), bk0 + int64_t(b) - 1); });
    else
        update(bk0, bk1);
}

int64_t PotentialGrid::errorsNear(const KernelBall& b, int64_t* blocks) const {
    const GridGeometry& g = object_.grid;
    BallChange c;
    c.set(&b, g, k_);
    int64_t lo[3], hi[3], count = 0;
    if (blocks)
        *blocks = 0;
    if (!c.box(g, lo, hi))
        return 0;
    int64_t sum = 0;
    for (int64_t bk = lo[2] / kBlock; bk <= hi[2] / kBlock; ++bk)
        for (int64_t bj = lo[1] / kBlock; bj <= hi[1] / kBlock; ++bj)
            for (int64_t bi = lo[0] / kBlock; bi <= hi[0] / kBlock; ++bi) {
                const int64_t blo[3] = {bi * kBlock, bj * kBlock, bk * kBlock};
                const int64_t bhi[3] = {blo[0] + kBlock - 1, blo[1] + kBlock - 1,
                                        blo[2] + kBlock - 1};
                double fMin = 0, fMax = 0;
                c.range(g, blo, bhi, fMin, fMax);
                if (fMax > 0) { // the block meets the support
                    sum += blockErrors_[size_t(bi + blockDims_[0] * (bj + blockDims_[1] * bk))];
                    ++count;
                }
            }
    if (blocks)
        *blocks = count;
    return sum;
}

} // namespace k10

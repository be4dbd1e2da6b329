#include "k10/preprocess/skeleton/minimal_ball_cover.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <numeric>

#include "k10/preprocess/support/huge_pages.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"
#include <spdlog/spdlog.h>

namespace k10 {
namespace {

// The rows of a discrete ball with an integer centre depend only on its squared radius (and the
// spacing) and are symmetric in each axis, so they are computed once per distinct radius instead
// of once per ball and per use (the per-row square roots dominated the filter before). The row
// tests and the voxel test are forEachBallSpan's, expression for expression, so the voxel sets
// match it bit for bit.
struct BallRows {
    // For each dk >= 0 the rows dj = 0, 1, ... of the slice (they have no gaps) are
    // halfWidth[dkBegin[dk] + dj], meaning voxels with |dx| <= half-width are inside.
    std::vector<uint32_t> dkBegin{0};
    std::vector<int32_t> halfWidth;
    int32_t maxDk() const { return int32_t(dkBegin.size()) - 2; }
};

BallRows buildRows(const GridGeometry& g, double r2) {
    BallRows t;
    if (!(r2 > 0))
        return t;
    const double sx = g.spacing[0], sy = g.spacing[1], sz = g.spacing[2];
    // Everything is monotone in |dk|, |dj| and |dx|, so each test fails for good once it fails,
    // and the half-width only shrinks from one row to the next.
    const int32_t hwMax = int32_t(std::ceil(std::sqrt(r2) / sx)) + 1;
    for (int32_t dk = 0;; ++dk) {
        const double dz = double(dk) * sz;
        const double remZ = r2 - dz * dz;
        if (remZ <= 0)
            break;
        int32_t hw = hwMax;
        const size_t before = t.halfWidth.size();
        for (int32_t dj = 0;; ++dj) {
            const double dy = double(dj) * sy;
            if (remZ - dy * dy <= 0)
                break;
            for (; hw >= 0; --hw) {
                const double dx = double(hw) * sx;
                if ((dx * dx + dy * dy) + dz * dz < r2)
                    break;
            }
            if (hw < 0)
                break;
            t.halfWidth.push_back(hw);
        }
        if (t.halfWidth.size() == before)
            break;
        t.dkBegin.push_back(uint32_t(t.halfWidth.size()));
    }
    return t;
}

// Rows of every ball, shared among balls of the same squared radius.
class BallSpans {
  public:
    BallSpans(const GridGeometry& g, const MedialBalls& balls)
        : nx_(g.dims[0]), ny_(g.dims[1]), nz_(g.dims[2]) {
        std::vector<float> radii = balls.squaredRadius;
        std::sort(radii.begin(), radii.end());
        radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
        tables_.resize(radii.size());
        volume_.resize(radii.size());
        parallelFor(
            radii.size(),
            [&](size_t begin, size_t end) {
                for (size_t r = begin; r < end; ++r) {
                    const BallRows& t = tables_[r] = buildRows(g, double(radii[r]));
                    size_t v = 0;
                    for (size_t dk = 0; dk + 1 < t.dkBegin.size(); ++dk)
                        for (uint32_t i = t.dkBegin[dk]; i < t.dkBegin[dk + 1]; ++i)
                            v += size_t(2 * t.halfWidth[i] + 1) * (i > t.dkBegin[dk] ? 2 : 1) *
                                 (dk ? 2 : 1);
                    volume_[r] = v;
                }
            },
            16);
        tableOf_.resize(balls.centre.size());
        centre_.resize(balls.centre.size());
        for (size_t b = 0; b < balls.centre.size(); ++b) {
            tableOf_[b] =
                uint32_t(std::lower_bound(radii.begin(), radii.end(), balls.squaredRadius[b]) -
                         radii.begin());
            const uint64_t c = balls.centre[b];
            centre_[b] = {int32_t(c % uint64_t(nx_)), int32_t((c / uint64_t(nx_)) % uint64_t(ny_)),
                          int32_t(c / uint64_t(nx_ * ny_))};
        }
    }

    size_t distinctRadii() const { return tables_.size(); }
    // Whether ball b covers voxel (i, j, k): the same voxel set as each().
    bool covers(uint32_t b, int64_t i, int64_t j, int64_t k) const {
        const BallRows& t = tables_[tableOf_[b]];
        const auto [cx, cy, cz] = centre_[b];
        const int64_t dk = std::abs(k - cz), dj = std::abs(j - cy);
        if (dk > t.maxDk())
            return false;
        const uint32_t r0 = t.dkBegin[size_t(dk)], r1 = t.dkBegin[size_t(dk) + 1];
        // Rows of a slice are dj = 0, 1, 2, ... without gaps.
        return dj < int64_t(r1 - r0) && std::abs(i - cx) <= t.halfWidth[r0 + uint32_t(dj)];
    }
    // Bounding box of ball b, clipped to the grid: [lo, hi] per axis.
    void box(uint32_t b, std::array<int64_t, 3>& lo, std::array<int64_t, 3>& hi) const {
        const BallRows& t = tables_[tableOf_[b]];
        const std::array<int64_t, 3> reach{t.halfWidth.empty() ? 0 : t.halfWidth[0],
                                           int64_t(t.dkBegin.size() > 1 ? t.dkBegin[1] : 1) - 1,
                                           t.maxDk()};
        const std::array<int64_t, 3> dims{nx_, ny_, nz_};
        for (size_t a = 0; a < 3; ++a) {
            lo[a] = std::max<int64_t>(0, centre_[b][a] - reach[a]);
            hi[a] = std::min<int64_t>(dims[a] - 1, centre_[b][a] + reach[a]);
        }
    }
    // Voxels of ball b ignoring the grid's edges (an upper bound, to size work).
    size_t volume(uint32_t b) const { return volume_[tableOf_[b]]; }
    size_t rows(uint32_t b) const { return tables_[tableOf_[b]].halfWidth.size(); }
    // z extent of ball b: slices [cz - maxDk, cz + maxDk].
    int64_t centreZ(uint32_t b) const { return centre_[b][2]; }
    int32_t maxDk(uint32_t b) const { return tables_[tableOf_[b]].maxDk(); }

    // Calls span(k, j, i0, i1) for every row [i0, i1) of ball b inside the grid and slices
    // [kLo, kHi), in increasing k then j (increasing addresses, for the prefetchers); stops and
    // returns false when span does.
    template <class Span> bool each(uint32_t b, int64_t kLo, int64_t kHi, Span&& span) const {
        const BallRows& t = tables_[tableOf_[b]];
        // Named copies, not a structured binding: lambdas capture those only from C++20 compilers
        // newer than clang 14 (the sanitizer build).
        const auto cx = centre_[b][0], cy = centre_[b][1], cz = centre_[b][2];
        auto slice = [&](int64_t k, int32_t dk) {
            const uint32_t r0 = t.dkBegin[size_t(dk)], r1 = t.dkBegin[size_t(dk) + 1];
            auto row = [&](int64_t j, int32_t hw) {
                const int64_t i0 = std::max<int64_t>(0, int64_t(cx) - hw);
                const int64_t i1 = std::min<int64_t>(nx_, int64_t(cx) + hw + 1);
                return j < 0 || j >= ny_ || i0 >= i1 || span(k, j, i0, i1);
            };
            for (uint32_t r = r1; r-- > r0 + 1;)
                if (!row(int64_t(cy) - int64_t(r - r0), t.halfWidth[r]))
                    return false;
            for (uint32_t r = r0; r < r1; ++r)
                if (!row(int64_t(cy) + int64_t(r - r0), t.halfWidth[r]))
                    return false;
            return true;
        };
        // Only the slices inside [kLo, kHi): below the centre dk = cz - k, above dk = k - cz.
        const int64_t maxDk = t.maxDk();
        for (int64_t dk = std::min<int64_t>(maxDk, int64_t(cz) - kLo),
                     stop = std::max<int64_t>(1, int64_t(cz) - kHi + 1);
             dk >= stop; --dk)
            if (!slice(int64_t(cz) - dk, int32_t(dk)))
                return false;
        for (int64_t dk = std::max<int64_t>(0, kLo - int64_t(cz)),
                     stop = std::min<int64_t>(maxDk, kHi - 1 - int64_t(cz));
             dk <= stop; ++dk)
            if (!slice(int64_t(cz) + dk, int32_t(dk)))
                return false;
        return true;
    }

    // Asks the caches for the rows of ball b in slices [kLo, kHi): tables are visited in the
    // greedy order, not in memory order, so each ball would otherwise wait for its table.
    void prefetch(uint32_t b, int64_t kLo, int64_t kHi) const {
        const BallRows& t = tables_[tableOf_[b]];
        const int64_t cz = centre_[b][2], maxDk = t.maxDk();
        const int64_t k0 = std::max<int64_t>(kLo, cz - maxDk),
                      k1 = std::min<int64_t>(kHi, cz + maxDk + 1);
        if (k0 >= k1)
            return;
        // |k - cz| over [k0, k1) spans [dLo, dHi].
        const int64_t dLo =
            (k0 <= cz && cz < k1) ? 0 : std::min(std::abs(k0 - cz), std::abs(k1 - 1 - cz));
        const int64_t dHi = std::max(std::abs(k0 - cz), std::abs(k1 - 1 - cz));
        __builtin_prefetch(t.dkBegin.data() + dLo);
        const int32_t* first = t.halfWidth.data() + t.dkBegin[size_t(dLo)];
        const int32_t* last = t.halfWidth.data() + t.dkBegin[size_t(dHi) + 1];
        for (const int32_t* p = first; p < last; p += 16)
            __builtin_prefetch(p);
    }

    // Like each(), over whole groups of `group` rows (j / group equal) at a time: skip(k, g, i0,
    // i1) is asked first with the widest row of the group, and its rows are visited only if it
    // answers false.
    template <class Skip, class Span>
    void eachGrouped(uint32_t b, int64_t kLo, int64_t kHi, int64_t group, Skip&& skip,
                     Span&& span) const {
        const BallRows& t = tables_[tableOf_[b]];
        // Named copies, not a structured binding: lambdas capture those only from C++20 compilers
        // newer than clang 14 (the sanitizer build).
        const auto cx = centre_[b][0], cy = centre_[b][1], cz = centre_[b][2];
        const int64_t maxDk = t.maxDk();
        const int64_t d0 = std::max<int64_t>(kLo, int64_t(cz) - maxDk);
        const int64_t d1 = std::min<int64_t>(kHi, int64_t(cz) + maxDk + 1);
        for (int64_t k = d0; k < d1; ++k) {
            const int64_t dk = std::abs(k - int64_t(cz));
            const uint32_t r0 = t.dkBegin[size_t(dk)];
            const int64_t reach = int64_t(t.dkBegin[size_t(dk) + 1] - r0) - 1;
            const int64_t j0 = std::max<int64_t>(0, int64_t(cy) - reach);
            const int64_t j1 = std::min<int64_t>(ny_ - 1, int64_t(cy) + reach);
            auto half = [&](int64_t j) { return t.halfWidth[r0 + uint32_t(std::abs(j - cy))]; };
            for (int64_t ja = j0; ja <= j1;) {
                const int64_t g = ja / group, jb = std::min(j1, g * group + group - 1);
                const int64_t widest = std::clamp<int64_t>(int64_t(cy), ja, jb);
                const int64_t hw = half(widest);
                if (!skip(k, g, std::max<int64_t>(0, int64_t(cx) - hw),
                          std::min<int64_t>(nx_, int64_t(cx) + hw + 1)))
                    for (int64_t j = ja; j <= jb; ++j) {
                        const int64_t h = half(j);
                        span(k, j, std::max<int64_t>(0, int64_t(cx) - h),
                             std::min<int64_t>(nx_, int64_t(cx) + h + 1));
                    }
                ja = jb + 1;
            }
        }
    }

  private:
    int64_t nx_, ny_, nz_;
    std::vector<BallRows> tables_;
    std::vector<size_t> volume_;
    std::vector<uint32_t> tableOf_;
    std::vector<std::array<int32_t, 3>> centre_;
};

// Voxels as bits, rows padded to whole 64-bit words, so a ball row is scanned a word at a time.
class VoxelBits {
  public:
    static constexpr int64_t kGroup = 8; // rows summarised together

    // preset: when given (one byte per voxel), the voxels where it is 0 start set.
    VoxelBits(int64_t nx, int64_t ny, int64_t nz, const uint8_t* unsetWhere = nullptr)
        : words_((size_t(nx) + 63) / 64), ny_(ny), groups_((ny + kGroup - 1) / kGroup),
          bits_(words_ * size_t(ny) * size_t(nz), 0), full_(words_ * size_t(groups_ * nz), 0) {
        // The padding past nx counts as set, so that a row word is full exactly when all its
        // voxels are.
        if (nx % 64)
            for (size_t row = 0; row < size_t(ny) * size_t(nz); ++row)
                bits_[row * words_ + words_ - 1] = ~uint64_t(0) << (nx % 64);
        if (!unsetWhere)
            return;
        // Background voxels: no ball covers them, so a word is full once its object voxels are.
        parallelFor(size_t(nz), [&](size_t begin, size_t end) {
            for (size_t k = begin; k < end; ++k) {
                for (size_t j = 0; j < size_t(ny); ++j) {
                    const uint8_t* in = unsetWhere + (k * size_t(ny) + j) * size_t(nx);
                    uint64_t* row = bits_.data() + (k * size_t(ny) + j) * words_;
                    for (size_t i = 0; i < size_t(nx); ++i)
                        row[i >> 6] |= uint64_t(in[i] == 0) << (i & 63);
                }
                for (int64_t g = 0; g < groups_; ++g)
                    for (size_t w = 0; w < words_; ++w) {
                        bool full = true;
                        for (int64_t j = g * kGroup; j < std::min(ny_, g * kGroup + kGroup); ++j)
                            full = full && bits_[(size_t(j) + size_t(ny_) * k) * words_ + w] ==
                                               ~uint64_t(0);
                        full_[(k * size_t(groups_) + size_t(g)) * words_ + w] = full;
                    }
            }
        });
    }

    // Whether every voxel of rows [kGroup * group, + kGroup) of slice k is set in the words that
    // [i0, i1) meets: then a ball's rows of that group have nothing left to paint.
    bool groupFull(int64_t k, int64_t group, int64_t i0, int64_t i1) const {
        const uint8_t* f = full_.data() + (size_t(k) * size_t(groups_) + size_t(group)) * words_;
        for (size_t w = size_t(i0) >> 6; w <= size_t(i1 - 1) >> 6; ++w)
            if (!f[w])
                return false;
        return true;
    }

    // Calls f(i) for every voxel of row (k, j) in [i0, i1) whose bit is clear, after setting them
    // all: painting that reports what it newly covered, at the cost of the row's words.
    template <class F> void paintNew(int64_t k, int64_t j, int64_t i0, int64_t i1, F&& f) {
        paintTwice(nullptr, k, j, i0, i1, f, [](int64_t) {});
    }
    // The same with a second layer: voxels already set here and not yet in `again` are set there
    // and reported to g (second coverings), the others as above to f.
    template <class F, class G>
    void paintTwice(VoxelBits* again, int64_t k, int64_t j, int64_t i0, int64_t i1, F&& f, G&& g) {
        const size_t offset = (size_t(j) + size_t(ny_) * size_t(k)) * words_;
        uint64_t* row = bits_.data() + offset;
        uint64_t* row2 = again ? again->bits_.data() + offset : nullptr;
        const size_t w0 = size_t(i0) >> 6, w1 = size_t(i1 - 1) >> 6;
        for (size_t w = w0; w <= w1; ++w) {
            uint64_t mask = ~uint64_t(0);
            if (w == w0)
                mask &= ~uint64_t(0) << (i0 & 63);
            if (w == w1)
                mask &= ~uint64_t(0) >> (63 - ((i1 - 1) & 63));
            uint64_t fresh = mask & ~row[w];
            if (row2) {
                uint64_t twice = mask & row[w] & ~row2[w];
                row2[w] |= twice;
                for (; twice; twice &= twice - 1)
                    g(int64_t(w * 64) + std::countr_zero(twice));
            }
            row[w] |= mask;
            if (fresh && row[w] == ~uint64_t(0))
                noteFull(k, j, w);
            for (; fresh; fresh &= fresh - 1)
                f(int64_t(w * 64) + std::countr_zero(fresh));
        }
    }

  private:
    // Word w of row (k, j) just became full: the group is full there when all its rows are.
    void noteFull(int64_t k, int64_t j, size_t w) {
        const int64_t group = j / kGroup, j0 = group * kGroup, j1 = std::min(ny_, j0 + kGroup);
        for (int64_t r = j0; r < j1; ++r)
            if (bits_[(size_t(r) + size_t(ny_) * size_t(k)) * words_ + w] != ~uint64_t(0))
                return;
        full_[(size_t(k) * size_t(groups_) + size_t(group)) * words_ + w] = 1;
    }

    size_t words_;
    int64_t ny_, groups_;
    std::vector<uint64_t> bits_;
    std::vector<uint8_t> full_; // per slice, row group and word: all set
};

// Balls of `list` (in order) grouped by the z-slabs they reach, so that threads owning slabs
// paint them in that order without sharing a voxel.
constexpr int64_t kSlab = 4;
std::vector<std::vector<uint32_t>> bySlab(const BallSpans& spans, const std::vector<uint32_t>& list,
                                          int64_t nz) {
    std::vector<std::vector<uint32_t>> out(size_t((nz + kSlab - 1) / kSlab));
    for (uint32_t at = 0; at < list.size(); ++at) {
        const uint32_t b = list[at];
        const int64_t cz = spans.centreZ(b), reach = spans.maxDk(b);
        const int64_t s0 = std::clamp<int64_t>(cz - reach, 0, nz - 1) / kSlab;
        const int64_t s1 = std::clamp<int64_t>(cz + reach, 0, nz - 1) / kSlab;
        for (int64_t s = s0; s <= s1; ++s)
            out[size_t(s)].push_back(at);
    }
    return out;
}

// Phase 2, the minimality proper, over the candidates of phase 1 (in the phase-1 order). Each
// voxel keeps two witnesses: two distinct remaining candidates covering it, or one when only one
// covers it, which then owns the voxel. Candidates are visited from the last (smallest cells)
// to the first; one that owns a voxel stays, the others are removed. A removal only visits the
// voxels it witnesses and finds each a new witness among the remaining candidates near it (or
// makes the other witness an owner), instead of updating a count in every voxel of the ball.
// Witnesses start as the first two candidates covering a voxel, those visited last, so few
// removals hit them. Returns, per candidate, 1 if kept.
// T: the witness type, 16 bits when candidates allow (memory), else 32.
template <class T>
std::vector<uint8_t> greedyRemoval(const GridGeometry& g, const BallSpans& spans,
                                   const std::vector<uint32_t>& candidates) {
    constexpr T kNone = T(~T(0));
    const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    const size_t m = candidates.size();
    Timer timer;
    std::vector<T> first = hugePageVector<T>(g.voxelCount(), kNone);
    std::vector<T> second = hugePageVector<T>(g.voxelCount(), kNone);
    {
        VoxelBits one(nx, ny, nz), two(nx, ny, nz);
        const auto slabs = bySlab(spans, candidates, nz);
        parallelFor(slabs.size(), [&](size_t begin, size_t end) {
            for (size_t s = begin; s < end; ++s) {
                const int64_t kLo = int64_t(s) * kSlab, kHi = std::min(nz, kLo + kSlab);
                for (uint32_t c : slabs[s])
                    spans.each(candidates[c], kLo, kHi,
                               [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                                   const size_t row = g.index(0, j, k);
                                   one.paintTwice(
                                       &two, k, j, i0, i1,
                                       [&](int64_t i) { first[row + size_t(i)] = T(c); },
                                       [&](int64_t i) { second[row + size_t(i)] = T(c); });
                                   return true;
                               });
            }
        });
    }
    // The voxels each candidate witnesses (CSR), plus those it takes over later.
    std::vector<uint8_t> owner(m, 0), keep(m, 1);
    std::vector<uint32_t> listBegin(m + 1, 0);
    for (size_t q = 0; q < first.size(); ++q) {
        if (first[q] == kNone)
            continue;
        ++listBegin[first[q] + 1];
        if (second[q] == kNone)
            owner[first[q]] = 1;
        else
            ++listBegin[second[q] + 1];
    }
    for (size_t c = 0; c < m; ++c)
        listBegin[c + 1] += listBegin[c];
    std::vector<uint32_t> witnessed(listBegin[m]);
    {
        std::vector<uint32_t> fill(listBegin.begin(), listBegin.end() - 1);
        for (size_t q = 0; q < first.size(); ++q) {
            if (first[q] == kNone || second[q] == kNone)
                continue; // owned voxels never need a new witness
            witnessed[fill[first[q]]++] = uint32_t(q);
            witnessed[fill[second[q]]++] = uint32_t(q);
        }
    }
    std::vector<std::vector<uint32_t>> takenOver(m);
    // Candidates by block of kBlock^3 voxels whose bounding box meets the block, in order: where
    // to look for a new witness.
    constexpr int64_t kBlock = 16;
    const std::array<int64_t, 3> blocks{(nx + kBlock - 1) / kBlock, (ny + kBlock - 1) / kBlock,
                                        (nz + kBlock - 1) / kBlock};
    const size_t blockCount = size_t(blocks[0] * blocks[1] * blocks[2]);
    std::vector<uint32_t> blockBegin(blockCount + 1, 0);
    std::vector<uint32_t> blockBalls;
    {
        auto eachBlock = [&](uint32_t c, auto&& f) {
            std::array<int64_t, 3> lo, hi;
            spans.box(candidates[c], lo, hi);
            for (int64_t bz = lo[2] / kBlock; bz <= hi[2] / kBlock; ++bz)
                for (int64_t by = lo[1] / kBlock; by <= hi[1] / kBlock; ++by)
                    for (int64_t bx = lo[0] / kBlock; bx <= hi[0] / kBlock; ++bx)
                        f(size_t(bx + blocks[0] * (by + blocks[1] * bz)));
        };
        for (uint32_t c = 0; c < m; ++c)
            eachBlock(c, [&](size_t blk) { ++blockBegin[blk + 1]; });
        for (size_t b = 0; b < blockCount; ++b)
            blockBegin[b + 1] += blockBegin[b];
        blockBalls.resize(blockBegin[blockCount]);
        std::vector<uint32_t> fill(blockBegin.begin(), blockBegin.end() - 1);
        for (uint32_t c = 0; c < m; ++c)
            eachBlock(c, [&](size_t blk) { blockBalls[fill[blk]++] = c; });
    }
    spdlog::debug("minimality: witnesses, {} witness entries and {} block entries in {:.0f} ms",
                  witnessed.size(), blockBalls.size(), timer.elapsedMs());
    timer.reset();

    size_t removed = 0, searches = 0, tests = 0;
    std::vector<uint32_t> cursor(blockCount, 0);
    const size_t sliceSize = size_t(nx) * size_t(ny);
    auto replace = [&](uint32_t c, uint32_t q) {
        T& slot = first[q] == T(c) ? first[q] : second[q];
        if (slot != T(c))
            return; // not (or no longer) witnessed by c
        const T other = first[q] == T(c) ? second[q] : first[q];
        const int64_t k = int64_t(q / sliceSize), j = int64_t((q % sliceSize) / size_t(nx)),
                      i = int64_t(q % size_t(nx));
        const size_t blk = size_t(i / kBlock + blocks[0] * (j / kBlock + blocks[1] * (k / kBlock)));
        ++searches;
        // Scan the block's balls from where the last new witness of the block was found: a ball
        // that covers a voxel likely covers its neighbours too.
        const uint32_t b0 = blockBegin[blk], count = blockBegin[blk + 1] - b0;
        for (uint32_t step = 0, at = cursor[blk]; step < count;
             ++step, at = at + 1 == count ? 0 : at + 1) {
            const uint32_t r = blockBalls[b0 + at];
            if (!keep[r] || r == c || T(r) == other)
                continue;
            ++tests;
            if (spans.covers(candidates[r], i, j, k)) {
                cursor[blk] = at;
                slot = T(r);
                takenOver[r].push_back(q);
                return;
            }
        }
        // Only the other witness covers q now: it owns q, and q needs no witness any more.
        first[q] = other;
        second[q] = kNone;
        owner[other] = 1;
    };
    for (size_t c = m; c-- > 0;) {
        if (owner[c])
            continue;
        keep[c] = 0;
        ++removed;
        for (uint32_t at = listBegin[c]; at < listBegin[c + 1]; ++at)
            replace(uint32_t(c), witnessed[at]);
        for (size_t at = 0; at < takenOver[c].size(); ++at)
            replace(uint32_t(c), takenOver[c][at]);
        takenOver[c] = {};
    }
    spdlog::debug("minimality: {} greedy removals, {} new witnesses sought with {} ball tests, in "
                  "{:.0f} ms",
                  removed, searches, tests, timer.elapsedMs());
    return keep;
}

} // namespace

namespace {

std::vector<uint32_t> filter(const GridGeometry& g, const MedialBalls& balls,
                             const uint8_t* inside) {
    const size_t n = balls.centre.size();
    const int64_t nz = g.dims[2];
    Timer timer;
    const BallSpans spans(g, balls);
    spdlog::debug("minimality: rows of {} distinct radii in {:.0f} ms", spans.distinctRadii(),
                  timer.elapsedMs());
    timer.reset();

    // Phase 1, a cover: visit balls by decreasing power cell (ties: larger radius, then voxel
    // index) and keep a ball only when it reaches a voxel that no kept ball covers yet. A ball
    // rejected there lies in the union of kept balls before it, so a ball is kept exactly when
    // it is the first in the order to cover some voxel: threads owning z-slabs paint the balls in
    // order, each voxel only once, and keep every ball that painted a voxel.
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    const bool useCells = balls.cellVoxels.size() == n;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        if (useCells && balls.cellVoxels[a] != balls.cellVoxels[b])
            return balls.cellVoxels[a] > balls.cellVoxels[b];
        return balls.squaredRadius[a] > balls.squaredRadius[b];
    });
    std::vector<uint8_t> painted(n, 0);
    {
        VoxelBits covered(g.dims[0], g.dims[1], nz, inside);
        const auto slabs = bySlab(spans, order, nz);
        parallelFor(slabs.size(), [&](size_t begin, size_t end) {
            for (size_t s = begin; s < end; ++s) {
                const int64_t kLo = int64_t(s) * kSlab, kHi = std::min(nz, kLo + kSlab);
                const auto& list = slabs[s];
                for (size_t idx = 0; idx < list.size(); ++idx) {
                    const uint32_t at = list[idx];
                    if (idx + 1 < list.size())
                        spans.prefetch(order[list[idx + 1]], kLo, kHi);
                    bool any = false;
                    spans.eachGrouped(
                        order[at], kLo, kHi, VoxelBits::kGroup,
                        [&](int64_t k, int64_t grp, int64_t i0, int64_t i1) {
                            return covered.groupFull(k, grp, i0, i1);
                        },
                        [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                            covered.paintNew(k, j, i0, i1, [&](int64_t) { any = true; });
                        });
                    if (any)
                        std::atomic_ref<uint8_t>(painted[at]).store(1, std::memory_order_relaxed);
                }
            }
        });
    }
    std::vector<uint32_t> candidates;
    for (size_t at = 0; at < n; ++at)
        if (painted[at])
            candidates.push_back(order[at]);
    spdlog::debug("minimality: cover phase kept {} of {} balls in {:.0f} ms", candidates.size(), n,
                  timer.elapsedMs());
    timer.reset();

    const std::vector<uint8_t> keep = candidates.size() < 0xFFFF
                                          ? greedyRemoval<uint16_t>(g, spans, candidates)
                                          : greedyRemoval<uint32_t>(g, spans, candidates);
    std::vector<uint8_t> kept(n, 0);
    for (size_t c = 0; c < candidates.size(); ++c)
        kept[candidates[c]] = keep[c];
    std::vector<uint32_t> result;
    for (size_t b = 0; b < n; ++b)
        if (kept[b])
            result.push_back(uint32_t(b));
    return result;
}

} // namespace

std::vector<uint32_t> minimalBallCover(const GridGeometry& grid, const MedialBalls& balls) {
    return filter(grid, balls, nullptr);
}

std::vector<uint32_t> minimalBallCover(const BinaryVolume& object, const MedialBalls& balls) {
    return filter(object.grid, balls, object.inside.data());
}

} // namespace k10

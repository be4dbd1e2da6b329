#include "k10/preprocess/minimal_ball_cover.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <numeric>

#include "k10/huge_pages.hpp"
#include "k10/parallel_for.hpp"
#include "k10/preprocess/ball_rasterizer.hpp"
#include "k10/timer.hpp"
#include <spdlog/spdlog.h>

namespace k10 {
namespace {

// The rows of a discrete ball with an integer centre depend only on its squared radius (and the
// spacing) and are symmetric in each axis, so they are computed once per distinct radius instead
// of once per ball and per use (the per-row square roots dominated the filter before). The row
// tests and the voxel test are forEachBallSpan's, expression for expression, so the voxel sets
// match it bit for bit.
struct BallRows {
    // For each dk >= 0 the rows [dkBegin[dk], dkBegin[dk + 1]) of `rows`: (dj >= 0, half-width
    // hw), meaning voxels with |dx| <= hw are inside. dj increases within a slice.
    std::vector<uint32_t> dkBegin{0};
    std::vector<std::pair<int32_t, int32_t>> rows;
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
        const size_t before = t.rows.size();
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
            t.rows.push_back({dj, hw});
        }
        if (t.rows.size() == before)
            break;
        t.dkBegin.push_back(uint32_t(t.rows.size()));
    }
    return t;
}

// Rows of every ball, shared among balls of the same squared radius.
class BallSpans {
  public:
    BallSpans(const GridGeometry& g, const MedialBalls& balls) : nx_(g.dims[0]), ny_(g.dims[1]) {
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
                            v += size_t(2 * t.rows[i].second + 1) * (t.rows[i].first ? 2 : 1) *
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
    // Voxels of ball b ignoring the grid's edges (an upper bound, to size work).
    size_t volume(uint32_t b) const { return volume_[tableOf_[b]]; }
    // z extent of ball b: slices [cz - maxDk, cz + maxDk].
    int64_t centreZ(uint32_t b) const { return centre_[b][2]; }
    int32_t maxDk(uint32_t b) const { return tables_[tableOf_[b]].maxDk(); }

    // Calls span(k, j, i0, i1) for every row [i0, i1) of ball b inside the grid and slices
    // [kLo, kHi); stops and returns false when span does.
    // Calls span(k, j, i0, i1) for every row [i0, i1) of ball b inside the grid and slices
    // [kLo, kHi), in increasing k then j (increasing addresses, for the prefetchers); stops and
    // returns false when span does.
    template <class Span> bool each(uint32_t b, int64_t kLo, int64_t kHi, Span&& span) const {
        const BallRows& t = tables_[tableOf_[b]];
        const auto [cx, cy, cz] = centre_[b];
        auto slice = [&](int64_t k, int32_t dk) {
            const uint32_t r0 = t.dkBegin[size_t(dk)], r1 = t.dkBegin[size_t(dk) + 1];
            auto row = [&](int64_t j, int32_t hw) {
                const int64_t i0 = std::max<int64_t>(0, int64_t(cx) - hw);
                const int64_t i1 = std::min<int64_t>(nx_, int64_t(cx) + hw + 1);
                return j < 0 || j >= ny_ || i0 >= i1 || span(k, j, i0, i1);
            };
            for (uint32_t r = r1; r-- > r0;)
                if (t.rows[r].first > 0 && !row(int64_t(cy) - t.rows[r].first, t.rows[r].second))
                    return false;
            for (uint32_t r = r0; r < r1; ++r)
                if (!row(int64_t(cy) + t.rows[r].first, t.rows[r].second))
                    return false;
            return true;
        };
        const int32_t maxDk = t.maxDk();
        for (int32_t dk = maxDk; dk >= 1; --dk) {
            const int64_t k = int64_t(cz) - dk;
            if (k >= kLo && k < kHi && !slice(k, dk))
                return false;
        }
        for (int32_t dk = 0; dk <= maxDk; ++dk) {
            const int64_t k = int64_t(cz) + dk;
            if (k >= kLo && k < kHi && !slice(k, dk))
                return false;
        }
        return true;
    }

  private:
    int64_t nx_, ny_;
    std::vector<BallRows> tables_;
    std::vector<size_t> volume_;
    std::vector<uint32_t> tableOf_;
    std::vector<std::array<int32_t, 3>> centre_;
};

// Covered voxels as one bit each, rows padded to whole words: a ball row is tested or painted a
// word (64 voxels) at a time.
class CoverBits {
  public:
    CoverBits(int64_t nx, int64_t ny, int64_t nz)
        : words_((size_t(nx) + 63) / 64), ny_(ny), bits_(words_ * size_t(ny) * size_t(nz), 0) {}

    bool covers(int64_t k, int64_t j, int64_t i0, int64_t i1) const {
        const uint64_t* row = bits_.data() + (size_t(j) + size_t(ny_) * size_t(k)) * words_;
        const size_t w0 = size_t(i0) >> 6, w1 = size_t(i1 - 1) >> 6;
        const uint64_t m0 = ~uint64_t(0) << (i0 & 63), m1 = ~uint64_t(0) >> (63 - ((i1 - 1) & 63));
        if (w0 == w1)
            return (row[w0] & m0 & m1) == (m0 & m1);
        if ((row[w0] & m0) != m0 || (row[w1] & m1) != m1)
            return false;
        for (size_t w = w0 + 1; w < w1; ++w)
            if (row[w] != ~uint64_t(0))
                return false;
        return true;
    }
    void paint(int64_t k, int64_t j, int64_t i0, int64_t i1) {
        uint64_t* row = bits_.data() + (size_t(j) + size_t(ny_) * size_t(k)) * words_;
        const size_t w0 = size_t(i0) >> 6, w1 = size_t(i1 - 1) >> 6;
        const uint64_t m0 = ~uint64_t(0) << (i0 & 63), m1 = ~uint64_t(0) >> (63 - ((i1 - 1) & 63));
        if (w0 == w1) {
            row[w0] |= m0 & m1;
            return;
        }
        row[w0] |= m0;
        row[w1] |= m1;
        for (size_t w = w0 + 1; w < w1; ++w)
            row[w] = ~uint64_t(0);
    }

  private:
    size_t words_;
    int64_t ny_;
    std::vector<uint64_t> bits_;
};

// Phase 2 of the filter, the minimality proper, over the candidates of phase 1 (largest
// first). Each voxel holds one word W: the number of candidates covering it in the low S bits and
// the wrapping sum of their positions in `candidates` above, which names the owner where the count
// is 1; so adding or removing a ball is a single add per voxel. A count never exceeds the number
// of candidates, so S bits hold both fields when candidates < 2^S and 2S fits in W. Counts are
// built by adding a ball's word at the start of each row span and subtracting it just past the
// end, then prefix sums along rows: the cost of the balls' rows, not their volume. Threads own
// z-slabs. Returns, per candidate, 1 if kept.
// Removals of balls with at least this many voxels are split over the threads.
constexpr size_t kParallelRemoval = 40000;

// Subtracts word from n cells; true if some count fell to 1. Branch-free, so it vectorizes.
template <class W> bool subtractSpan(W* __restrict cells, int64_t n, W word, W countMask) {
    W hit = 0;
    for (int64_t i = 0; i < n; ++i) {
        const W v = cells[i] - word;
        cells[i] = v;
        hit |= W((v & countMask) == 1);
    }
    return hit != 0;
}

template <class W>
std::vector<uint8_t> greedyRemoval(const GridGeometry& g, const BallSpans& spans,
                                   const std::vector<uint32_t>& candidates) {
    const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    const int S = std::max(1, int(std::bit_width(candidates.size())));
    const W countMask = (W(1) << S) - 1;
    Timer timer;
    std::vector<W> cell = hugePageVector<W>(g.voxelCount(), 0);
    const int64_t slab = 4, slabs = (nz + slab - 1) / slab;
    std::vector<std::vector<uint32_t>> bySlab(static_cast<size_t>(slabs));
    for (uint32_t c = 0; c < candidates.size(); ++c) {
        const uint32_t b = candidates[c];
        const int64_t cz = spans.centreZ(b), reach = spans.maxDk(b);
        const int64_t s0 = std::clamp<int64_t>(cz - reach, 0, nz - 1) / slab;
        const int64_t s1 = std::clamp<int64_t>(cz + reach, 0, nz - 1) / slab;
        for (int64_t s = s0; s <= s1; ++s)
            bySlab[size_t(s)].push_back(c);
    }
    parallelFor(size_t(slabs), [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
            const int64_t kLo = int64_t(s) * slab, kHi = std::min(nz, kLo + slab);
            W* base = cell.data() + g.index(0, 0, kLo);
            for (uint32_t c : bySlab[s]) {
                const W word = W(1) + (W(c) << S);
                spans.each(
                    candidates[c], kLo, kHi, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                        W* row = base + size_t(nx) * (size_t(j) + size_t(ny) * size_t(k - kLo));
                        row[i0] += word;
                        if (i1 < nx)
                            row[i1] -= word;
                        return true;
                    });
            }
            for (size_t row = 0; row < size_t(kHi - kLo) * size_t(ny); ++row) {
                W* w = base + row * size_t(nx);
                for (int64_t i = 1; i < nx; ++i)
                    w[i] += w[i - 1];
            }
        }
    });
    // A ball owning a voxel covered once keeps it: counts only fall, and never below 1 while the
    // owner stays. The removals below keep the id sums up to date and mark the owner of every voxel
    // whose count falls to 1, so at its turn a candidate has a voxel covered once exactly when it
    // is marked: the greedy test needs no scan, only a removal pays for its ball's volume.
    std::vector<uint8_t> keep(candidates.size(), 1), owner(candidates.size(), 0);
    for (const W w : cell)
        if ((w & countMask) == 1)
            owner[size_t(w >> S)] = 1;
    spdlog::debug("minimality: counts and owners in {:.0f} ms", timer.elapsedMs());
    timer.reset();
    size_t removed = 0, removedVoxels = 0;
    // Smallest first, as the candidates were found largest first. The voxels of one removal are
    // distinct and owner marks are only ever set, so a large ball is removed by several threads
    // at once, each on its own slices; the order of the removals stays the greedy one.
    const int threads = threadCount();
    for (size_t c = candidates.size(); c-- > 0;) {
        if (owner[c])
            continue;
        keep[c] = 0;
        ++removed;
        const W word = W(1) + (W(c) << S);
        const uint32_t b = candidates[c];
        auto removeSlices = [&](int64_t kLo, int64_t kHi) {
            spans.each(b, kLo, kHi, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                W* w = cell.data() + g.index(0, j, k);
                if (subtractSpan(w + i0, i1 - i0, word, countMask))
                    for (int64_t i = i0; i < i1; ++i)
                        if ((w[i] & countMask) == 1)
                            std::atomic_ref<uint8_t>(owner[size_t(w[i] >> S)])
                                .store(1, std::memory_order_relaxed);
                return true;
            });
        };
        const int64_t k0 = std::max<int64_t>(0, spans.centreZ(b) - spans.maxDk(b));
        const int64_t k1 = std::min<int64_t>(nz, spans.centreZ(b) + spans.maxDk(b) + 1);
        const size_t volume = spans.volume(b);
        removedVoxels += volume;
        if (threads > 1 && volume >= kParallelRemoval && k1 - k0 >= 2 * threads) {
            const size_t per = size_t(k1 - k0 + threads - 1) / size_t(threads);
            parallelFor(
                size_t(k1 - k0),
                [&](size_t begin, size_t end) {
                    removeSlices(k0 + int64_t(begin), k0 + int64_t(end));
                },
                per);
        } else {
            removeSlices(k0, k1);
        }
    }
    spdlog::debug("minimality: {} greedy removals ({} voxels) in {:.0f} ms", removed, removedVoxels,
                  timer.elapsedMs());
    return keep;
}

} // namespace

std::vector<uint32_t> minimalBallCover(const GridGeometry& g, const MedialBalls& balls) {
    const size_t n = balls.centre.size();
    const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    Timer timer;
    const BallSpans spans(g, balls);
    spdlog::debug("minimality: rows of {} distinct radii in {:.0f} ms", spans.distinctRadii(),
                  timer.elapsedMs());
    timer.reset();

    // Phase 1, a cover: visit balls by decreasing power cell and keep a ball only when it reaches
    // a voxel that no kept ball covers yet. Covered voxels only accumulate, so a batch of balls is
    // first tested in parallel: a ball found covered is rejected for good; the others are
    // re-tested in order, and kept (and painted) when still uncovered.
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    const bool useCells = balls.cellVoxels.size() == n;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        if (useCells && balls.cellVoxels[a] != balls.cellVoxels[b])
            return balls.cellVoxels[a] > balls.cellVoxels[b];
        return balls.squaredRadius[a] > balls.squaredRadius[b];
    });
    std::vector<uint32_t> candidates;
    {
        CoverBits covered(nx, ny, nz);
        auto isCovered = [&](uint32_t b) {
            return spans.each(b, 0, nz, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                return covered.covers(k, j, i0, i1);
            });
        };
        std::vector<uint8_t> rejected;
        const size_t batch = 1024;
        for (size_t start = 0; start < n; start += batch) {
            const size_t count = std::min(batch, n - start);
            rejected.assign(count, 0);
            parallelFor(
                count,
                [&](size_t begin, size_t end) {
                    for (size_t t = begin; t < end; ++t)
                        rejected[t] = isCovered(order[start + t]);
                },
                16);
            for (size_t t = 0; t < count; ++t) {
                const uint32_t b = order[start + t];
                if (rejected[t] || isCovered(b))
                    continue;
                candidates.push_back(b);
                spans.each(b, 0, nz, [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                    covered.paint(k, j, i0, i1);
                    return true;
                });
            }
        }
    }
    spdlog::debug("minimality: cover phase kept {} of {} balls in {:.0f} ms", candidates.size(), n,
                  timer.elapsedMs());
    timer.reset();

    // Phase 2: a 32-bit word per voxel up to 2^16 candidates (half the memory traffic of the
    // removals), else 64 bits.
    const std::vector<uint8_t> keep = candidates.size() < (size_t(1) << 16)
                                          ? greedyRemoval<uint32_t>(g, spans, candidates)
                                          : greedyRemoval<uint64_t>(g, spans, candidates);
    std::vector<uint8_t> kept(n, 0);
    for (size_t c = 0; c < candidates.size(); ++c)
        kept[candidates[c]] = keep[c];
    std::vector<uint32_t> result;
    for (size_t b = 0; b < n; ++b)
        if (kept[b])
            result.push_back(uint32_t(b));
    return result;
}

} // namespace k10

#include "k10/preprocess/pyramid/decimation_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "k10/util/parallel_for.hpp"

namespace k10 {

DecimationPyramid::DecimationPyramid(BallSet balls, const std::vector<uint32_t>& edgeA,
                                     const std::vector<uint32_t>& edgeB)
    : balls_(std::move(balls)), adj_(balls_.size()), alive_(balls_.size(), 1),
      aliveCount_(balls_.size()) {
    for (size_t e = 0; e < edgeA.size(); ++e) {
        adj_[edgeA[e]].push_back(edgeB[e]);
        adj_[edgeB[e]].push_back(edgeA[e]);
    }
    for (auto& a : adj_)
        std::sort(a.begin(), a.end());
}

void DecimationPyramid::edges(std::vector<uint32_t>& a, std::vector<uint32_t>& b) const {
    a.clear();
    b.clear();
    for (uint32_t v = 0; v < adj_.size(); ++v)
        if (alive_[v])
            for (uint32_t w : adj_[v])
                if (w > v) {
                    a.push_back(v);
                    b.push_back(w);
                }
}

DecimationPyramid::Step DecimationPyramid::decimate(PotentialGrid& grid, size_t removals) {
    Step step;
    const size_t n = balls_.size();
    // Removal cost of every candidate on the current potential grid (read-only, threaded).
    std::vector<uint32_t> cand;
    for (uint32_t v = 0; v < n; ++v)
        if (alive_[v] && !adj_[v].empty())
            cand.push_back(v);
    std::vector<int64_t> cost(cand.size());
    parallelFor(
        cand.size(),
        [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t) {
                const KernelBall kb = kernelBallOf(balls_, cand[t]);
                cost[t] = grid.evaluate(&kb, nullptr);
            }
        },
        16);
    // Ties: the smaller ball first (it carries less of the shape), then the index.
    using Entry = std::tuple<int64_t, float, uint32_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for (size_t t = 0; t < cand.size(); ++t)
        queue.emplace(cost[t], balls_.radius[cand[t]], cand[t]);
    // 0 = undecided, 1 = removed this step, 2 = kept (neighbour of a removed ball, or refused).
    std::vector<uint8_t> state(n, 0);
    std::vector<uint32_t> tmp;
    // The queue is processed in order, but the costly parts of each try — measuring the flips
    // of a removal on the grid, and updating the field once it is made — run for a few entries
    // at the front at once, over the worker threads, when their support boxes share no block of
    // the grid: processing one then cannot change what was measured for another (their field
    // values differ only inside their own boxes), the decisions and surface flips still happen
    // one by one in queue order, and the deferred field updates write disjoint voxels and
    // blocks. Every decision, and the model, is the same as one by one.
    struct Ahead {
        Entry entry;
        bool measured = false;
        int64_t predicted = 0;
        std::vector<uint32_t> flips;
        int64_t lo[3], hi[3];
    };
    const size_t aheadMax = size_t(std::max(1, 2 * threadCount()));
    std::vector<Ahead> ahead(aheadMax);
    size_t aheadCount = 0, next = 0;
    auto disjoint = [&](const int64_t lo[3], const int64_t hi[3]) {
        for (size_t t = next; t < aheadCount; ++t) {
            const Ahead& o = ahead[t];
            if (!o.measured)
                continue;
            bool apart = false;
            for (int a = 0; a < 3; ++a)
                apart |= hi[a] < o.lo[a] || o.hi[a] < lo[a];
            if (!apart)
                return false;
        }
        return true;
    };
    // Refills the look-ahead from the front of the queue: entries still undecided are measured
    // when their boxes are apart from those already ahead (the first one always); the fill stops
    // at the first that is not, so the order is kept.
    auto refill = [&] {
        aheadCount = next = 0;
        while (!queue.empty() && aheadCount < aheadMax) {
            Ahead& h = ahead[aheadCount];
            const uint32_t v = std::get<2>(queue.top());
            h.measured = false;
            if (state[v] == 0) {
                const KernelBall kb = kernelBallOf(balls_, v);
                if (!grid.supportBox(&kb, nullptr, h.lo, h.hi)) {
                    h.lo[0] = h.lo[1] = h.lo[2] = 0;
                    h.hi[0] = h.hi[1] = h.hi[2] = -1; // empty: apart from everything
                } else {
                    const int64_t block = PotentialGrid::blockSize();
                    for (int a = 0; a < 3; ++a) { // whole blocks
                        h.lo[a] = h.lo[a] / block * block;
                        h.hi[a] = h.hi[a] / block * block + block - 1;
                    }
                }
                if (!disjoint(h.lo, h.hi))
                    break;
                h.measured = true;
            }
            h.entry = queue.top();
            queue.pop();
            ++aheadCount;
        }
        size_t toMeasure = 0;
        for (size_t t = 0; t < aheadCount; ++t)
            toMeasure += ahead[t].measured;
        parallelFor(aheadCount, [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t)
                if (ahead[t].measured) {
                    const KernelBall kb = kernelBallOf(balls_, std::get<2>(ahead[t].entry));
                    ahead[t].predicted =
                        grid.collectFlips(&kb, nullptr, ahead[t].flips, toMeasure == 1);
                }
        });
    };
    std::vector<KernelBall> removedAhead; // applied, field update pending
    auto updateFields = [&] {
        parallelFor(removedAhead.size(), [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t)
                grid.updateField(&removedAhead[t], nullptr, removedAhead.size() == 1);
        });
        removedAhead.clear();
    };
    while (step.removed.size() < removals) {
        if (next == aheadCount) {
            updateFields();
            refill();
            if (aheadCount == 0)
                break;
        }
        Ahead& h = ahead[next++];
        auto [c, r, v] = h.entry;
        if (state[v] != 0)
            continue;
        const KernelBall kb = kernelBallOf(balls_, v);
        // Parent: the neighbour it overlaps most whose contraction merges no edge.
        int64_t best = -1;
        double bestW = 1e300;
        for (uint32_t p : adj_[v]) {
            if (state[p] == 1)
                continue;
            tmp.clear();
            std::set_intersection(adj_[v].begin(), adj_[v].end(), adj_[p].begin(), adj_[p].end(),
                                  std::back_inserter(tmp));
            if (!tmp.empty())
                continue;
            const double dx = balls_.x[v] - balls_.x[p], dy = balls_.y[v] - balls_.y[p],
                         dz = balls_.z[v] - balls_.z[p];
            const double w = std::sqrt(dx * dx + dy * dy + dz * dz) /
                             (double(balls_.radius[v]) + balls_.radius[p]);
            if (w < bestW) {
                bestW = w;
                best = p;
            }
        }
        if (best < 0) {
            state[v] = 2;
            continue;
        }
        // Lazy greedy: the cost is re-measured on the current grid; if it is no longer the
        // infimum of the queue (the look-ahead entries included), the ball goes back with its
        // new cost.
        int64_t topCost = std::numeric_limits<int64_t>::max();
        if (next < aheadCount)
            topCost = std::get<0>(ahead[next].entry);
        if (!queue.empty())
            topCost = std::min(topCost, std::get<0>(queue.top()));
        const int64_t limit =
            topCost == std::numeric_limits<int64_t>::max() ? topCost : std::max(c, topCost);
        if (!h.measured) { // cannot happen: undecided entries are measured when taken ahead
            updateFields();
            h.predicted = grid.collectFlips(&kb, nullptr, h.flips, true);
            h.measured = true;
        }
        const int64_t delta0 = h.predicted;
        if (delta0 > limit) {
            queue.emplace(delta0, r, v);
            ++step.tries;
            continue;
        }
        ++step.tries;
        int64_t delta = 0;
        const PotentialGrid::Outcome outcome = grid.flipSurface(true, h.flips, &delta);
        if (outcome == PotentialGrid::Outcome::notSimple) {
            ++step.refused;
            state[v] = 2; // removing it would change the topology of the surface
            continue;
        }
        removedAhead.push_back(kb);
        const uint32_t p = uint32_t(best);
        state[v] = 1;
        for (uint32_t w : adj_[v])
            state[w] = std::max<uint8_t>(state[w], 2);
        // Contract v onto p.
        for (uint32_t w : adj_[v]) {
            auto& aw = adj_[w];
            aw.erase(std::lower_bound(aw.begin(), aw.end(), v));
            if (w == p)
                continue;
            aw.insert(std::lower_bound(aw.begin(), aw.end(), p), p);
            auto& ap = adj_[p];
            ap.insert(std::lower_bound(ap.begin(), ap.end(), w), w);
        }
        adj_[v].clear();
        alive_[v] = 0;
        --aliveCount_;
        step.removed.push_back(v);
        step.parent.push_back(p);
        step.errorDelta += delta;
    }
    updateFields();
    return step;
}

} // namespace k10

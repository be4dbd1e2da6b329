#include "k10/preprocess/graph/overlap_graph.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>

#include "k10/util/parallel_for.hpp"

namespace k10 {

int64_t OverlapGraph::findEdge(uint32_t a, uint32_t b) const {
    const auto begin = adjacency.begin() + offset[a], end = adjacency.begin() + offset[a + 1];
    const auto it = std::lower_bound(begin, end, b);
    if (it == end || *it != b)
        return -1;
    return int64_t(adjacencyEdge[size_t(it - adjacency.begin())]);
}

void buildAdjacency(OverlapGraph& g, size_t n) {
    g.offset.assign(n + 1, 0);
    for (size_t e = 0; e < g.edgeA.size(); ++e) {
        ++g.offset[g.edgeA[e] + 1];
        ++g.offset[g.edgeB[e] + 1];
    }
    for (size_t v = 0; v < n; ++v)
        g.offset[v + 1] += g.offset[v];
    g.adjacency.assign(g.offset[n], 0);
    g.adjacencyEdge.assign(g.offset[n], 0);
    std::vector<uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
    for (size_t e = 0; e < g.edgeA.size(); ++e) {
        const uint32_t a = g.edgeA[e], b = g.edgeB[e];
        g.adjacency[fill[a]] = b;
        g.adjacencyEdge[fill[a]++] = uint32_t(e);
        g.adjacency[fill[b]] = a;
        g.adjacencyEdge[fill[b]++] = uint32_t(e);
    }
    // Sort each neighbour list (with its edge ids) so findEdge can binary search.
    parallelFor(
        n,
        [&](size_t begin, size_t end) {
            std::vector<std::pair<uint32_t, uint32_t>> tmp;
            for (size_t v = begin; v < end; ++v) {
                tmp.clear();
                for (uint32_t s = g.offset[v]; s < g.offset[v + 1]; ++s)
                    tmp.emplace_back(g.adjacency[s], g.adjacencyEdge[s]);
                std::sort(tmp.begin(), tmp.end());
                for (uint32_t s = g.offset[v], t = 0; s < g.offset[v + 1]; ++s, ++t) {
                    g.adjacency[s] = tmp[t].first;
                    g.adjacencyEdge[s] = tmp[t].second;
                }
            }
        },
        1024);
}

OverlapGraph buildOverlapGraph(const BallSet& balls) {
    OverlapGraph g;
    const size_t n = balls.size();
    if (n == 0) {
        g.offset.assign(1, 0);
        return g;
    }
    // Cell size: twice the median radius, so a typical ball touches at most 8 cells while the
    // few large balls register in more.
    std::vector<float> radii(balls.radius);
    std::nth_element(radii.begin(), radii.begin() + long(n / 2), radii.end());
    const double cell = std::max(1e-6, 2.0 * double(radii[n / 2]));
    std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    const float* c[3] = {balls.x.data(), balls.y.data(), balls.z.data()};
    for (size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], double(c[a][i]) - balls.radius[i]);
            hi[a] = std::max(hi[a], double(c[a][i]) + balls.radius[i]);
        }
    std::array<int64_t, 3> dims{};
    for (int a = 0; a < 3; ++a)
        dims[a] = std::max<int64_t>(1, int64_t((hi[a] - lo[a]) / cell) + 1);
    auto cellOf = [&](int a, double v) {
        return std::clamp<int64_t>(int64_t((v - lo[a]) / cell), 0, dims[a] - 1);
    };
    const size_t cellCount = size_t(dims[0] * dims[1] * dims[2]);
    // Counting sort of (cell, ball) registrations.
    std::vector<uint32_t> cellStart(cellCount + 1, 0);
    auto forCells = [&](size_t i, auto&& fn) {
        int64_t c0[3], c1[3];
        for (int a = 0; a < 3; ++a) {
            c0[a] = cellOf(a, double(c[a][i]) - balls.radius[i]);
            c1[a] = cellOf(a, double(c[a][i]) + balls.radius[i]);
        }
        for (int64_t z = c0[2]; z <= c1[2]; ++z)
            for (int64_t y = c0[1]; y <= c1[1]; ++y)
                for (int64_t x = c0[0]; x <= c1[0]; ++x)
                    fn(size_t(x + dims[0] * (y + dims[1] * z)));
    };
    for (size_t i = 0; i < n; ++i)
        forCells(i, [&](size_t cc) { ++cellStart[cc + 1]; });
    for (size_t cc = 0; cc < cellCount; ++cc)
        cellStart[cc + 1] += cellStart[cc];
    std::vector<uint32_t> members(cellStart[cellCount]);
    {
        std::vector<uint32_t> fill(cellStart.begin(), cellStart.end() - 1);
        for (size_t i = 0; i < n; ++i)
            forCells(i, [&](size_t cc) { members[fill[cc]++] = uint32_t(i); });
    }
    // Each overlapping pair is reported once: by the cell holding the low corner of the
    // intersection of the two bounding boxes (a cell both balls are registered in).
    std::mutex mergeMutex;
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    std::vector<float> pairWeights;
    parallelFor(
        cellCount,
        [&](size_t begin, size_t end) {
            std::vector<std::pair<uint32_t, uint32_t>> local;
            std::vector<float> localW;
            for (size_t cc = begin; cc < end; ++cc) {
                const int64_t cx = int64_t(cc) % dims[0], cy = (int64_t(cc) / dims[0]) % dims[1],
                              cz = int64_t(cc) / (dims[0] * dims[1]);
                const int64_t cellXYZ[3] = {cx, cy, cz};
                for (uint32_t s = cellStart[cc]; s < cellStart[cc + 1]; ++s) {
                    const uint32_t i = members[s];
                    for (uint32_t t = s + 1; t < cellStart[cc + 1]; ++t) {
                        const uint32_t j = members[t];
                        const double dx = double(c[0][i]) - c[0][j], dy = double(c[1][i]) - c[1][j],
                                     dz = double(c[2][i]) - c[2][j];
                        const double rs = double(balls.radius[i]) + balls.radius[j];
                        const double d2 = dx * dx + dy * dy + dz * dz;
                        if (!(d2 < rs * rs))
                            continue;
                        bool owner = true;
                        for (int a = 0; a < 3 && owner; ++a) {
                            const double corner = std::max(double(c[a][i]) - balls.radius[i],
                                                           double(c[a][j]) - balls.radius[j]);
                            owner = cellOf(a, corner) == cellXYZ[a];
                        }
                        if (!owner)
                            continue;
                        local.emplace_back(std::min(i, j), std::max(i, j));
                        localW.push_back(float(std::sqrt(d2) / rs));
                    }
                }
            }
            std::lock_guard lock(mergeMutex);
            pairs.insert(pairs.end(), local.begin(), local.end());
            pairWeights.insert(pairWeights.end(), localW.begin(), localW.end());
        },
        64);
    // Deterministic order regardless of thread scheduling.
    std::vector<uint32_t> order(pairs.size());
    for (size_t e = 0; e < order.size(); ++e)
        order[e] = uint32_t(e);
    std::sort(order.begin(), order.end(),
              [&](uint32_t a, uint32_t b) { return pairs[a] < pairs[b]; });
    g.edgeA.resize(order.size());
    g.edgeB.resize(order.size());
    g.weight.resize(order.size());
    for (size_t e = 0; e < order.size(); ++e) {
        g.edgeA[e] = pairs[order[e]].first;
        g.edgeB[e] = pairs[order[e]].second;
        g.weight[e] = pairWeights[order[e]];
    }
    buildAdjacency(g, n);
    return g;
}

} // namespace k10

#include "k10/preprocess/graph/spanning_graph.hpp"

#include <algorithm>
#include <numeric>

#include "k10/preprocess/graph/hole_loops.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/timer.hpp"

namespace k10 {
namespace {

struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    }
    bool unite(uint32_t a, uint32_t b) {
        a = find(a);
        b = find(b);
        if (a == b)
            return false;
        parent[std::max(a, b)] = std::min(a, b);
        return true;
    }
};

} // namespace

SpanningGraph buildSpanningGraph(const BallSet& balls, int expectedHoles, bool examineNerve) {
    SpanningGraph sg;
    sg.nodes = balls.size();
    Timer timer;
    const OverlapGraph g = buildOverlapGraph(balls);
    sg.overlapEdges = g.edgeCount();
    const double overlapMs = timer.elapsedMs();
    timer.reset();
    // Kruskal on the relative centre distance.
    std::vector<uint32_t> order(g.edgeCount());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return g.weight[a] < g.weight[b]; });
    UnionFind uf(balls.size());
    std::vector<uint8_t> inTree(g.edgeCount(), 0);
    size_t treeEdges = 0;
    for (uint32_t e : order)
        if (uf.unite(g.edgeA[e], g.edgeB[e])) {
            inTree[e] = 1;
            ++treeEdges;
        }
    sg.components = int(balls.size() - treeEdges);
    const double treeMs = timer.elapsedMs();
    timer.reset();
    // With b1 = 0 the forest alone has the right cycle rank (0) and no loop may be added, so
    // the nerve reduction (the costly part: every non-tree edge against its common neighbours)
    // has nothing to decide.
    if (expectedHoles == 0 && !examineNerve) {
        sg.nerveHoles = -1;
        for (size_t e = 0; e < g.edgeCount(); ++e)
            if (inTree[e]) {
                sg.edgeA.push_back(g.edgeA[e]);
                sg.edgeB.push_back(g.edgeB[e]);
            }
        spdlog::debug("spanning graph: {} nodes, {} overlap edges ({:.0f} ms), forest {:.0f} ms, "
                      "b1 = 0: no loop search",
                      balls.size(), g.edgeCount(), overlapMs, treeMs);
        return sg;
    }
    const HoleLoops loops = findHoleLoops(balls, g, inTree);
    sg.nerveHoles = int(loops.edges.size());
    size_t keep = loops.edges.size();
    if (expectedHoles >= 0 && int(keep) != expectedHoles)
        spdlog::warn("spanning graph: the nerve of the balls has {} independent loops, the object "
                     "has b1 = {}",
                     keep, expectedHoles);
    if (expectedHoles >= 0)
        keep = std::min(keep, size_t(expectedHoles));
    for (size_t t = 0; t < keep; ++t)
        inTree[loops.edges[t]] = 1;
    for (size_t e = 0; e < g.edgeCount(); ++e)
        if (inTree[e]) {
            sg.edgeA.push_back(g.edgeA[e]);
            sg.edgeB.push_back(g.edgeB[e]);
        }
    spdlog::debug("spanning graph: {} nodes, {} overlap edges ({:.0f} ms), forest {:.0f} ms, {} "
                  "nerve triangles, {} loops ({:.0f} ms)",
                  balls.size(), g.edgeCount(), overlapMs, treeMs, loops.triangles, keep,
                  timer.elapsedMs());
    return sg;
}

} // namespace k10

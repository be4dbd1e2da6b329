#pragma once
// The spanning graph SG = G0 of the pyramid (paper §3): a minimum spanning forest of the overlap
// graph plus exactly one loop per hole of the union of balls (hole_loops.hpp).
//
// MST weight: |c_a - c_b| / (r_a + r_b), the centre distance relative to the sum of the radii.
// It is small for balls that overlap deeply compared with their size, so the tree follows the
// solid core of the shape (the medial axis) instead of grazing contacts, and being scale-free it
// treats the small balls of thin parts like the large ones of the body.
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/graph/overlap_graph.hpp"

namespace k10 {

struct SpanningGraph {
    std::vector<uint32_t> edgeA, edgeB; // a < b, sorted
    size_t overlapEdges = 0;            // edges of the full overlap graph
    int components = 0;
    int nerveHoles = 0; // independent loops found in the nerve of the balls (-1: not examined)
    int64_t cycleRank() const {
        return int64_t(edgeA.size()) - int64_t(nodes) + int64_t(components);
    }
    size_t nodes = 0;
};

// expectedHoles: b1 of the object. When the nerve shows more loops (balls bridging a gap of less
// than a voxel) only the expectedHoles most deeply overlapping loops are kept; fewer are all kept.
// With expectedHoles == 0 the forest is the answer and the nerve is only examined (to report
// nerveHoles) when examineNerve is set.
SpanningGraph buildSpanningGraph(const BallSet& balls, int expectedHoles,
                                 bool examineNerve = false);

} // namespace k10

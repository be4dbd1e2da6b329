#pragma once
// The loops of the spanning graph (paper §3: one independent cycle per hole of the object).
//
// Method: by the nerve theorem the union of the balls is homotopy-equivalent to the nerve of the
// balls (a vertex per ball, an edge per overlapping pair, a triangle per triple with a common
// point), and the first homology of the nerve only depends on its 2-skeleton. With a spanning
// forest T of the overlap graph, every non-tree edge closes one fundamental cycle; H1 is spanned by
// these cycles modulo the boundaries of the triangles. We reduce the triangle boundaries over
// GF(2) (column reduction, pivot = the least preferred edge) and keep the non-tree edges that are
// never a pivot: their cycles are independent and none of them bounds a patch of solid matter, so
// each one goes around a real tunnel of the union of balls.
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/graph/overlap_graph.hpp"

namespace k10 {

// True when the three open balls have a common point (exact test: the minimiser of the largest
// power distance is a centre, a radical-plane foot point or the radical-axis foot point).
bool ballsShareAPoint(const BallSet& balls, uint32_t a, uint32_t b, uint32_t c);

struct HoleLoops {
    std::vector<uint32_t> edges; // ids (into the overlap graph) of the edges closing the holes
    size_t triangles = 0;        // triangles of the nerve that were reduced
};

// inTree[e] marks the spanning-forest edges. Candidates are preferred in increasing weight order.
HoleLoops findHoleLoops(const BallSet& balls, const OverlapGraph& graph,
                        const std::vector<uint8_t>& inTree);

} // namespace k10

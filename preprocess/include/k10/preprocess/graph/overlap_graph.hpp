#pragma once
// Overlap graph of a set of balls (paper §3): two balls are adjacent when their open interiors
// intersect, |c_i - c_j| < r_i + r_j. Built with a uniform grid of cells (each ball registered
// in the cells its bounding box touches), so the cost follows the number of overlapping pairs
// rather than all pairs.
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"

namespace k10 {

struct OverlapGraph {
    // Undirected edges, a < b, sorted by (a, b).
    std::vector<uint32_t> edgeA, edgeB;
    // weight = |c_a - c_b| / (r_a + r_b) in [0, 1): small means a deep relative overlap.
    std::vector<float> weight;
    // Compressed adjacency: neighbours of v are adjacency[offset[v] .. offset[v+1]), sorted, with
    // the id of the matching edge in adjacencyEdge.
    std::vector<uint32_t> offset, adjacency, adjacencyEdge;

    size_t nodeCount() const { return offset.empty() ? 0 : offset.size() - 1; }
    size_t edgeCount() const { return edgeA.size(); }
    // Edge id of (a, b) or -1 (binary search in the adjacency of a).
    int64_t findEdge(uint32_t a, uint32_t b) const;
};

OverlapGraph buildOverlapGraph(const BallSet& balls);

// Builds the compressed adjacency of `g` from its edge lists (used for any edge set).
void buildAdjacency(OverlapGraph& g, size_t nodeCount);

} // namespace k10

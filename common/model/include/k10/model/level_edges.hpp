#pragma once
// The overlap-graph edges of a level follow from the previous level's: removing a ball contracts
// it onto its parent (paper §3), so the edges of level l are those of level l-1 with every ball
// removed at l replaced by its parent, loops dropped and duplicates merged. The model file
// therefore stores, for levels >= 1, only how a level's edges differ from that contraction
// (nothing, for the pyramid's decimation), instead of a copy of every level's edge list.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace k10 {

// Edges as (smaller, larger) index pairs, sorted: the canonical form levels >= 1 are kept in.
struct EdgeList {
    std::vector<uint32_t> a, b;
    size_t size() const { return a.size(); }
    bool operator==(const EdgeList&) const = default;
};

// Orients every pair as (min, max), sorts, and drops loops and duplicates.
EdgeList canonicalEdges(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b);

// The previous level's edges with each ball removed at `level` (removedAtLevel[i] == level)
// replaced by parent[i], in canonical form. Indices must be < removedAtLevel.size().
EdgeList contractEdges(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                       const std::vector<uint16_t>& removedAtLevel,
                       const std::vector<uint32_t>& parent, int level);

// Set differences of canonical lists: the edges of `to` missing from `from` (added) and the
// edges of `from` missing from `to` (dropped).
void edgeDifference(const EdgeList& from, const EdgeList& to, EdgeList& added, EdgeList& dropped);

// `from` with `dropped` removed and `added` merged in (both canonical), in canonical form.
EdgeList applyEdgeDifference(const EdgeList& from, const EdgeList& added, const EdgeList& dropped);

} // namespace k10

#pragma once
// The decimation pyramid G0, G1, ... (paper §3-4). Each level is one decimation step on the
// current graph G_l, combining the paper's two operators:
//  - removal of low-potential primitives: every ball is ranked by its contribution on the discrete
//    potential grid, i.e. the exact change in misclassified voxels of the revoxelized blend surface
//    if it were removed (lazy greedy: the cost is re-measured on the current grid when a ball
//    reaches the front of the queue); `removals` balls are removed per step;
//  - structuring decimation: an erosion of the weighted graph — a ball is removed only when it is
//    the infimum of the costs in its neighbourhood among the still undecided balls, so the removed
//    balls of one step form an independent set of G_l and each keeps a surviving neighbour (the
//    constraint of §3). It is linked to the adjacent survivor it overlaps most.
// Contraction onto the parent must not merge two edges (that would close a loop of the graph),
// and the surface change must only flip simple voxels (PotentialGrid guard), so every level keeps
// the cycle rank of G0 and the topology (b0, b1, b2) of level 0's surface.
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"

namespace k10 {

class DecimationPyramid {
  public:
    // balls: current values (relaxed values are written back by the caller via values()).
    DecimationPyramid(BallSet balls, const std::vector<uint32_t>& edgeA,
                      const std::vector<uint32_t>& edgeB);

    struct Step {
        std::vector<uint32_t> removed, parent;
        int64_t errorDelta = 0;
        size_t tries = 0, refused = 0; // changes measured on the grid; refused by topology
    };
    // Removes up to `removals` balls from the grid and the graph.
    Step decimate(PotentialGrid& grid, size_t removals);

    BallSet& values() { return balls_; }
    const std::vector<uint8_t>& alive() const { return alive_; }
    size_t aliveCount() const { return aliveCount_; }
    // Edges (a < b, sorted) of the current graph.
    void edges(std::vector<uint32_t>& a, std::vector<uint32_t>& b) const;

  private:
    BallSet balls_;
    std::vector<std::vector<uint32_t>> adj_; // sorted neighbour lists of alive balls
    std::vector<uint8_t> alive_;
    size_t aliveCount_ = 0;
};

} // namespace k10

#pragma once
// Relaxation of one level (paper §5): optimise the centres, radii and strengths of its balls so
// that the revoxelized blend surface follows the object better.
//
// Optimiser: a per-ball pattern search (coordinate moves of the strength, the radius and the
// centre along x, y, z, with steps shrinking when no move helps) on the exact objective — the
// number of misclassified voxels — evaluated incrementally on the potential grid (only the
// voxels of the changed supports are visited). Why not a GA or gradient steps: the objective is
// discrete (IoU of a revoxelized surface) and each move can be scored exactly and cheaply, so a
// move is accepted only when it strictly lowers the error and flips only simple voxels. IoU can
// therefore never go down and the topology can never change, which a smooth surrogate or a
// population method could not guarantee. Balls are visited worst first (most misclassified
// voxels in their support) so a cap on the number of changed balls spends it where it matters.
#include <cstdint>
#include <vector>

#include "k10/ball_set.hpp"
#include "k10/preprocess/potential_grid.hpp"

namespace k10 {

struct RelaxOptions {
    int sweeps = 2;
    size_t maxChangedBalls = SIZE_MAX;
    // Cap on the work (voxels of the support boxes of the scored moves; <= 0: none). Balls are
    // visited worst first, so stopping early keeps the most useful moves; every accepted move is
    // complete and exact, so a cut never leaves a level half-updated. Work rather than time keeps
    // the result independent of the machine.
    double workBudget = 0;
};

struct RelaxResult {
    std::vector<uint32_t> changed; // balls whose values changed (indices into `balls`)
    int64_t errorDelta = 0;        // change in misclassified voxels (<= 0)
    size_t moves = 0;
    double work = 0; // spent, in the units of RelaxOptions::workBudget
};

// Relaxes the balls with alive[i] != 0, in place in `balls` and on `grid`.
RelaxResult relaxLevel(PotentialGrid& grid, BallSet& balls, const std::vector<uint8_t>& alive,
                       const RelaxOptions& options);

} // namespace k10

#pragma once
// Relaxation of one level (paper §5): optimise the centres, radii and strengths of its balls so
// that the revoxelized blend surface follows the object better.
//
// Optimiser: per ball, first a line search along the descent direction of a smooth surrogate
// (a hinge on the field at the misclassified and barely classified voxels of its support, with
// the kernel's analytic derivatives), then, when that finds nothing, a pattern search
// (coordinate moves of the strength, the radius and the centre along x, y, z, with steps
// shrinking when no move helps). Every candidate is scored on the exact objective — the number
// of misclassified voxels — evaluated incrementally on the potential grid (only the voxels of the
// changed supports are visited). The surrogate only proposes: a move is accepted only when it
// strictly lowers the exact error and flips only simple voxels, so IoU never goes down and the
// topology never changes, which a gradient method on the surrogate alone or a GA could not
// guarantee; the direction saves most of the coordinate trials. Balls are visited worst first
// (most misclassified voxels near their support) so a cap on the number of changed balls spends
// it where it matters.
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"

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

#include "k10/preprocess/relaxation.hpp"

#include <algorithm>
#include <cmath>

#include "k10/parallel_for.hpp"

namespace k10 {

RelaxResult relaxLevel(PotentialGrid& grid, BallSet& balls, const std::vector<uint8_t>& alive,
                       const RelaxOptions& options) {
    RelaxResult res;
    // Work, not wall-clock time, bounds the search, so a build gives the same model on any
    // machine: each scored move counts the voxels of its support's box.
    auto outOfTime = [&] { return options.workBudget > 0 && res.work >= options.workBudget; };
    std::vector<uint32_t> order;
    for (uint32_t i = 0; i < balls.size(); ++i)
        if (alive[i])
            order.push_back(i);
    const GridGeometry& g = grid.grid();
    const double voxel = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
    std::vector<uint8_t> changed(balls.size(), 0);
    size_t changedCount = 0;
    for (int sweep = 0; sweep < options.sweeps && !outOfTime(); ++sweep) {
        // Worst first: misclassified voxels per block near each support (read-only).
        std::vector<int64_t> bad(order.size());
        parallelFor(
            order.size(),
            [&](size_t b, size_t e) {
                for (size_t t = b; t < e; ++t) {
                    int64_t blocks = 0;
                    const int64_t errors = grid.errorsNear(kernelBallOf(balls, order[t]), &blocks);
                    // Errors per block: small balls in badly fitted places first (their moves
                    // are cheap to score), rather than the large balls that merely touch more.
                    bad[t] = blocks > 0 ? errors * 1024 / blocks : 0;
                }
            },
            16);
        std::vector<uint32_t> rank(order.size());
        for (size_t t = 0; t < rank.size(); ++t)
            rank[t] = uint32_t(t);
        std::stable_sort(rank.begin(), rank.end(),
                         [&](uint32_t a, uint32_t b) { return bad[a] > bad[b]; });
        size_t improvedThisSweep = 0, tried = 0;
        for (uint32_t t : rank) {
            if (bad[t] == 0)
                break;
            // A few failed tries per allowed change, so a small allowance stays cheap.
            if (tried >= 2 * options.maxChangedBalls + 16 || outOfTime())
                break;
            ++tried;
            const uint32_t i = order[t];
            if (!changed[i] && changedCount >= options.maxChangedBalls)
                continue;
            KernelBall cur = kernelBallOf(balls, i);
            double step = 0.5; // relative: strength x(1 +- 0.25 step), radius, centre +- step r/2
            bool any = false;
            // The budget is checked per pattern step too: one large ball's search can cost more
            // than a coarse level's whole share.
            for (int iter = 0; iter < 8 && step > 0.1 && !outOfTime(); ++iter) {
                KernelBall bestB = cur;
                int64_t bestD = 0;
                const double dr = std::max(0.25 * voxel, 0.25 * step * cur.radius);
                KernelBall trial[8];
                for (auto& tb : trial)
                    tb = cur;
                trial[0].strength = float(cur.strength * (1 + 0.3 * step));
                trial[1].strength = float(cur.strength / (1 + 0.3 * step));
                trial[2].radius = float(cur.radius + dr);
                trial[3].radius = float(std::max(0.5 * voxel, cur.radius - dr));
                trial[4].x = float(cur.x + dr);
                trial[5].x = float(cur.x - dr);
                trial[6].y = float(cur.y + dr);
                trial[7].y = float(cur.y - dr);
                KernelBall tz[2] = {cur, cur};
                tz[0].z = float(cur.z + dr);
                tz[1].z = float(cur.z - dr);
                auto consider = [&](const KernelBall& tb) {
                    const double side =
                        2.0 * grid.radiusFactor() * std::max(cur.radius, tb.radius) / voxel + 1.0;
                    res.work += side * side * side;
                    const int64_t d = grid.evaluate(&cur, &tb);
                    if (d < bestD) {
                        bestD = d;
                        bestB = tb;
                    }
                };
                for (const auto& tb : trial)
                    consider(tb);
                for (const auto& tb : tz)
                    consider(tb);
                int64_t applied = 0;
                if (bestD < 0 && grid.apply(&cur, &bestB, true, &applied)) {
                    cur = bestB;
                    res.errorDelta += applied;
                    ++res.moves;
                    any = true;
                } else {
                    step *= 0.5;
                }
            }
            if (any) {
                balls.x[i] = cur.x;
                balls.y[i] = cur.y;
                balls.z[i] = cur.z;
                balls.radius[i] = cur.radius;
                balls.strength[i] = cur.strength;
                if (!changed[i]) {
                    changed[i] = 1;
                    ++changedCount;
                }
                ++improvedThisSweep;
            }
        }
        if (improvedThisSweep == 0 || outOfTime())
            break;
    }
    for (uint32_t i = 0; i < balls.size(); ++i)
        if (changed[i])
            res.changed.push_back(i);
    return res;
}

} // namespace k10

#include "k10/preprocess/pyramid/relaxation.hpp"

#include <algorithm>
#include <cmath>

#include "k10/util/parallel_for.hpp"

namespace k10 {
namespace {

// Descent direction for ball b in normalised parameters (x, y, z, radius in units of the ball's
// radius; strength relative): the gradient of the hinge surrogate sum_v max(0, m - y_v (f(v) -
// eps)) over the voxels of its support, y_v = +1 inside the object and -1 outside. It points the
// way the misclassified voxels (and the correct ones barely on their side) want the kernel to
// go, so one exact line search along it replaces most of the coordinate trials. Returns false
// when no voxel asks for a change. `work` gets the voxels visited.
bool descentDirection(const PotentialGrid& grid, const KernelBall& b, double dir[5], double& work) {
    int64_t lo[3], hi[3];
    for (int a = 0; a < 5; ++a)
        dir[a] = 0;
    if (!grid.supportBox(&b, nullptr, lo, hi))
        return false;
    const GridGeometry& g = grid.grid();
    const std::vector<float>& field = grid.field();
    const std::vector<uint8_t>& inside = grid.object().inside;
    const double eps = grid.threshold(), margin = 0.5 * eps;
    const double R = grid.radiusFactor() * double(b.radius), invR2 = 1.0 / (R * R);
    const double s = b.strength;
    double gx = 0, gy = 0, gz = 0, gr = 0, gs = 0;
    work += double(hi[0] - lo[0] + 1) * double(hi[1] - lo[1] + 1) * double(hi[2] - lo[2] + 1);
    for (int64_t k = lo[2]; k <= hi[2]; ++k) {
        const double dz = g.origin[2] + double(k) * g.spacing[2] - b.z;
        for (int64_t j = lo[1]; j <= hi[1]; ++j) {
            const double dy = g.origin[1] + double(j) * g.spacing[1] - b.y;
            const size_t row = g.index(0, j, k);
            for (int64_t i = lo[0]; i <= hi[0]; ++i) {
                const double dx = g.origin[0] + double(i) * g.spacing[0] - b.x;
                const double d2 = dx * dx + dy * dy + dz * dz;
                const double u = 1.0 - d2 * invR2;
                if (u <= 0)
                    continue;
                const size_t v = row + size_t(i);
                const double y = inside[v] ? 1.0 : -1.0;
                if (y * (double(field[v]) - eps) >= margin)
                    continue;
                // y times the kernel's partial derivatives at this voxel.
                const double c = y * 4.0 * s * u * invR2;
                gx += c * dx;
                gy += c * dy;
                gz += c * dz;
                gr += c * d2 / R;
                gs += y * u * u;
            }
        }
    }
    // To normalised parameters: lengths in units of r (dR/dr = k), strength relative to s.
    const double r = b.radius;
    dir[0] = gx * r;
    dir[1] = gy * r;
    dir[2] = gz * r;
    dir[3] = gr * grid.radiusFactor() * r;
    dir[4] = gs * s;
    const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2] +
                                 dir[3] * dir[3] + dir[4] * dir[4]);
    if (!(len > 0))
        return false;
    for (int a = 0; a < 5; ++a)
        dir[a] /= len;
    return true;
}

// b moved by `length` (in units of its radius) along the normalised direction.
KernelBall moved(const KernelBall& b, const double dir[5], double length, double minRadius) {
    KernelBall t = b;
    const double r = b.radius;
    t.x = float(b.x + length * dir[0] * r);
    t.y = float(b.y + length * dir[1] * r);
    t.z = float(b.z + length * dir[2] * r);
    t.radius = float(std::max(minRadius, r * (1.0 + length * dir[3])));
    t.strength = float(b.strength * std::max(0.1, 1.0 + length * dir[4]));
    return t;
}

} // namespace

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
                // Scores a set of trials (read-only, so over the worker threads) and keeps the
                // first with the lowest error change: the same pick as scoring them in turn.
                auto consider = [&](const KernelBall* trials, size_t count) {
                    int64_t d[16];
                    for (size_t t = 0; t < count; ++t) {
                        const double side = 2.0 * grid.radiusFactor() *
                                                std::max(cur.radius, trials[t].radius) / voxel +
                                            1.0;
                        res.work += side * side * side;
                    }
                    parallelFor(count, [&](size_t b, size_t e) {
                        for (size_t t = b; t < e; ++t)
                            d[t] = grid.evaluate(&cur, &trials[t]);
                    });
                    for (size_t t = 0; t < count; ++t)
                        if (d[t] < bestD) {
                            bestD = d[t];
                            bestB = trials[t];
                        }
                };
                // First a line search along the surrogate's descent direction; the coordinate
                // trials below only when it finds nothing.
                double dir[5];
                if (descentDirection(grid, cur, dir, res.work)) {
                    const double length = std::max(0.25 * step, 0.5 * voxel / cur.radius);
                    const KernelBall line[3] = {moved(cur, dir, length, 0.5 * voxel),
                                                moved(cur, dir, 0.5 * length, 0.5 * voxel),
                                                moved(cur, dir, 0.25 * length, 0.5 * voxel)};
                    consider(line, 3);
                }
                int64_t applied = 0;
                if (bestD < 0 && grid.apply(&cur, &bestB, true, &applied)) {
                    cur = bestB;
                    res.errorDelta += applied;
                    ++res.moves;
                    any = true;
                    continue;
                }
                bestB = cur;
                bestD = 0;
                const double dr = std::max(0.25 * voxel, 0.25 * step * cur.radius);
                KernelBall trial[10];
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
                trial[8].z = float(cur.z + dr);
                trial[9].z = float(cur.z - dr);
                consider(trial, 10);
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

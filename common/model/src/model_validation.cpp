#include "k10/model/model_validation.hpp"

#include <cmath>
#include <fmt/format.h>

#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

struct Bounds {
    double lo[3], hi[3], maxRadius;
};

void checkBall(const std::string& path, const Bounds& b, const char* what, size_t index, float x,
               float y, float z, float radius, float strength) {
    const float c[3] = {x, y, z};
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(c[a]) || c[a] < b.lo[a] || c[a] > b.hi[a])
            throw InputError(path, fmt::format("{} {}: centre ({}, {}, {}) is not finite or lies "
                                               "far outside the grid",
                                               what, index, x, y, z));
    if (!std::isfinite(radius) || !(radius > 0) || radius > b.maxRadius)
        throw InputError(path, fmt::format("{} {}: radius {} is not in (0, {:.6g}] (the grid "
                                           "diagonal)",
                                           what, index, radius, b.maxRadius));
    if (!std::isfinite(strength) || !(strength > 0))
        throw InputError(path, fmt::format("{} {}: strength {} is not finite and positive", what,
                                           index, strength));
}

} // namespace

void validateModel(const Model& m, const std::string& path) {
    const GridGeometry& g = m.grid;
    for (int a = 0; a < 3; ++a) {
        if (g.dims[a] < 1)
            throw InputError(path, fmt::format("grid dimension {} is {}", a, g.dims[a]));
        if (!std::isfinite(g.spacing[a]) || !(g.spacing[a] > 0))
            throw InputError(path, fmt::format("grid spacing {} is {}", a, g.spacing[a]));
        if (!std::isfinite(g.origin[a]))
            throw InputError(path, fmt::format("grid origin {} is {}", a, g.origin[a]));
    }
    const double diagonal = g.diagonal();
    if (!std::isfinite(diagonal) || diagonal > 1e30)
        throw InputError(path, "the grid's extent is not finite");
    if (!std::isfinite(m.kernel.radiusFactor) || !(m.kernel.radiusFactor > 0))
        throw InputError(path, fmt::format("kernel radius factor {} is not finite and positive",
                                           m.kernel.radiusFactor));
    if (!std::isfinite(m.kernel.threshold) || !(m.kernel.threshold > 0))
        throw InputError(path, fmt::format("kernel threshold {} is not finite and positive",
                                           m.kernel.threshold));
    for (size_t l = 0; l < m.levels.size(); ++l) {
        const std::vector<double>& k = m.levels[l].kernel;
        if (k.empty())
            continue;
        if (k.size() != 2 || !std::isfinite(k[0]) || !(k[0] > 0) || !std::isfinite(k[1]) ||
            !(k[1] > 0))
            throw InputError(path, fmt::format("level {}: its kernel is not a finite positive "
                                               "(k, eps)",
                                               l));
    }
    for (size_t l = 0; l < m.levels.size(); ++l) {
        const std::vector<float>& s = m.levels[l].strengths;
        if (s.empty())
            continue;
        size_t alive = 0;
        for (uint16_t r : m.removedAtLevel)
            alive += r > l;
        if (s.size() != alive)
            throw InputError(path, fmt::format("level {}: {} own strengths for its {} balls", l,
                                               s.size(), alive));
        for (float v : s)
            if (!std::isfinite(v) || !(v > 0))
                throw InputError(path, fmt::format("level {}: own strength {} is not finite and "
                                                   "positive",
                                                   l, v));
    }
    Bounds b{};
    const Vec3 lo = g.boundsMin(), hi = g.boundsMax();
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = lo[a] - diagonal;
        b.hi[a] = hi[a] + diagonal;
    }
    b.maxRadius = diagonal;
    const size_t n = m.balls.size();
    for (size_t i = 0; i < n; ++i)
        checkBall(path, b, "ball", i, m.balls.x[i], m.balls.y[i], m.balls.z[i], m.balls.radius[i],
                  m.balls.strength[i]);
    // A removed ball maps to a neighbour that survives it; so following parents always ends,
    // at a ball of the coarsest level.
    for (size_t i = 0; i < n; ++i) {
        const uint32_t p = m.parent[i];
        if (p >= n)
            throw InputError(path, fmt::format("ball {}: parent {} out of range", i, p));
        if (p != i && m.removedAtLevel[p] <= m.removedAtLevel[i])
            throw InputError(path, fmt::format("ball {} (removed at level {}): its parent {} is "
                                               "removed at level {}, not after it",
                                               i, m.removedAtLevel[i], p, m.removedAtLevel[p]));
    }
    for (size_t l = 0; l < m.levels.size(); ++l)
        for (const ChangedBall& c : m.levels[l].changed) {
            if (c.index >= n)
                throw InputError(path,
                                 fmt::format("level {}: changed ball {} out of range", l, c.index));
            checkBall(path, b, "relaxed ball", c.index, c.x, c.y, c.z, c.radius, c.strength);
        }
}

} // namespace k10

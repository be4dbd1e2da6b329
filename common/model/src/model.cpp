#include "k10/model/model.hpp"

namespace k10 {

BallSet Model::levelBalls(int level, std::vector<uint32_t>* indices) const {
    BallSet out;
    if (indices)
        indices->clear();
    if (level < 0 || level >= levelCount())
        return out;
    std::vector<int64_t> slot(balls.size(), -1);
    for (size_t i = 0; i < balls.size(); ++i) {
        if (removedAtLevel[i] <= level)
            continue;
        slot[i] = int64_t(out.size());
        out.push(balls.x[i], balls.y[i], balls.z[i], balls.radius[i], balls.strength[i]);
        if (indices)
            indices->push_back(uint32_t(i));
    }
    // Relaxed values: a level inherits the latest change made at it or any finer level.
    for (int l = 0; l <= level; ++l) {
        for (const ChangedBall& c : levels[size_t(l)].changed) {
            if (c.index >= slot.size() || slot[c.index] < 0)
                continue;
            size_t s = size_t(slot[c.index]);
            out.x[s] = c.x;
            out.y[s] = c.y;
            out.z[s] = c.z;
            out.radius[s] = c.radius;
            out.strength[s] = c.strength;
        }
    }
    const std::vector<float>& own = levels[size_t(level)].strengths;
    if (!own.empty() && own.size() == out.size())
        out.strength = own;
    return out;
}

BlendKernel Model::levelKernel(int level) const {
    if (level < 0 || level >= levelCount() || levels[size_t(level)].kernel.size() != 2)
        return kernel;
    const std::vector<double>& k = levels[size_t(level)].kernel;
    return BlendKernel{k[0], k[1], true};
}

Model Model::singleLevel(std::string source, const GridGeometry& grid, BallSet balls) {
    Model m;
    m.source = std::move(source);
    m.grid = grid;
    const size_t n = balls.size();
    if (balls.strength.size() != n)
        balls.strength.assign(n, 1.0f);
    m.balls = std::move(balls);
    m.removedAtLevel.assign(n, 1);
    m.parent.resize(n);
    for (size_t i = 0; i < n; ++i)
        m.parent[i] = uint32_t(i);
    m.levels.resize(1);
    m.levels[0].stats.primitives = uint32_t(n);
    return m;
}

} // namespace k10

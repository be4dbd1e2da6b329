#include "k10/preprocess/potential_grid.hpp"

#include <algorithm>
#include <atomic>

#include "k10/parallel_for.hpp"
#include "k10/preprocess/simple_point.hpp"

namespace k10 {

PotentialGrid::PotentialGrid(const BinaryVolume& object, double radiusFactor, double threshold)
    : object_(object), k_(radiusFactor), eps_(threshold), field_(object.grid.voxelCount(), 0.0f),
      surface_(object.grid.voxelCount(), 0) {
    recount();
}

void PotentialGrid::recount() {
    std::atomic<int64_t> tp{0}, fp{0}, fn{0};
    const size_t n = field_.size();
    parallelFor(
        n,
        [&](size_t b, size_t e) {
            int64_t t = 0, p = 0, f = 0;
            for (size_t v = b; v < e; ++v) {
                const bool in = surface_[v], obj = object_.inside[v];
                t += in && obj;
                p += in && !obj;
                f += !in && obj;
            }
            tp += t;
            fp += p;
            fn += f;
        },
        1 << 20);
    tp_ = tp;
    fp_ = fp;
    fn_ = fn;
}

void PotentialGrid::build(const BallSet& balls) {
    const GridGeometry& g = object_.grid;
    std::fill(field_.begin(), field_.end(), 0.0f);
    const int64_t nz = g.dims[2];
    const int64_t slab = 4;
    const int64_t slabs = (nz + slab - 1) / slab;
    // Each ball is evaluated by the slabs its support crosses; threads own disjoint slabs.
    std::vector<std::vector<uint32_t>> bySlab(size_t(std::max<int64_t>(slabs, 0)));
    for (size_t b = 0; b < balls.size(); ++b) {
        const double gz = (balls.z[b] - g.origin[2]) / g.spacing[2];
        const double rz = k_ * balls.radius[b] / g.spacing[2];
        const int64_t s0 = std::clamp<int64_t>(int64_t(std::floor(gz - rz)), 0, nz - 1) / slab;
        const int64_t s1 = std::clamp<int64_t>(int64_t(std::ceil(gz + rz)), 0, nz - 1) / slab;
        for (int64_t s = s0; s <= s1; ++s)
            bySlab[size_t(s)].push_back(uint32_t(b));
    }
    const size_t slice = size_t(g.dims[0] * g.dims[1]);
    parallelFor(size_t(slabs), [&](size_t begin, size_t end) {
        for (size_t s = begin; s < end; ++s) {
            const size_t lo = size_t(s) * slab * slice,
                         hi = std::min<size_t>(field_.size(), (size_t(s) + 1) * slab * slice);
            for (uint32_t b : bySlab[s])
                forEachSupportVoxel(kernelBallOf(balls, b), int64_t(s) * slab,
                                    std::min<int64_t>(nz, (int64_t(s) + 1) * slab),
                                    [&](size_t v, float f) { field_[v] += f; });
            for (size_t v = lo; v < hi; ++v)
                surface_[v] = field_[v] >= float(eps_);
        }
    });
    recount();
}

BinaryVolume PotentialGrid::surfaceVolume() const {
    BinaryVolume out(object_.grid);
    out.inside = surface_;
    return out;
}

int64_t PotentialGrid::evaluate(const KernelBall* from, const KernelBall* to) const {
    // Sum of signed kernel changes per voxel: visit `from` (negative) then `to` (positive) with a
    // small sparse accumulator only when both exist.
    const float eps = float(eps_);
    int64_t delta = 0;
    auto score = [&](size_t v, float before, float after) {
        const bool a = before >= eps, b = after >= eps;
        if (a == b)
            return;
        const bool obj = object_.inside[v];
        // Becoming inside: a background voxel is a new error, an object voxel one less.
        delta += (b != obj) ? 1 : -1;
    };
    if (from && !to) {
        forEachSupportVoxel(*from, [&](size_t v, float f) { score(v, field_[v], field_[v] - f); });
        return delta;
    }
    if (!from && to) {
        forEachSupportVoxel(*to, [&](size_t v, float f) { score(v, field_[v], field_[v] + f); });
        return delta;
    }
    if (!from)
        return 0;
    // Replacement: walk the box holding both supports once, with both kernels evaluated per
    // voxel (the box is at most twice the ball volume, and no voxel is visited twice).
    const GridGeometry& g = object_.grid;
    const double Rf = k_ * double(from->radius), Rt = k_ * double(to->radius);
    const double Rf2 = Rf * Rf, Rt2 = Rt * Rt;
    int64_t lo[3], hi[3];
    const double cf[3] = {from->x, from->y, from->z}, ct[3] = {to->x, to->y, to->z};
    for (int a = 0; a < 3; ++a) {
        const double l = std::min(cf[a] - Rf, ct[a] - Rt), h = std::max(cf[a] + Rf, ct[a] + Rt);
        lo[a] = std::max<int64_t>(0, int64_t(std::ceil((l - g.origin[a]) / g.spacing[a])));
        hi[a] =
            std::min<int64_t>(g.dims[a] - 1, int64_t(std::floor((h - g.origin[a]) / g.spacing[a])));
    }
    for (int64_t k = lo[2]; k <= hi[2]; ++k) {
        const double z = g.origin[2] + double(k) * g.spacing[2];
        const double dzf = z - cf[2], dzt = z - ct[2];
        for (int64_t j = lo[1]; j <= hi[1]; ++j) {
            const double y = g.origin[1] + double(j) * g.spacing[1];
            const double yzf = (y - cf[1]) * (y - cf[1]) + dzf * dzf,
                         yzt = (y - ct[1]) * (y - ct[1]) + dzt * dzt;
            if (yzf >= Rf2 && yzt >= Rt2)
                continue;
            const size_t row = g.index(0, j, k);
            for (int64_t i = lo[0]; i <= hi[0]; ++i) {
                const double x = g.origin[0] + double(i) * g.spacing[0];
                const double df = (x - cf[0]) * (x - cf[0]) + yzf,
                             dt = (x - ct[0]) * (x - ct[0]) + yzt;
                double change = 0;
                if (df < Rf2) {
                    const double u = 1.0 - df / Rf2;
                    change -= from->strength * u * u;
                }
                if (dt < Rt2) {
                    const double u = 1.0 - dt / Rt2;
                    change += to->strength * u * u;
                }
                if (change == 0)
                    continue;
                const size_t v = row + size_t(i);
                score(v, field_[v], field_[v] + float(change));
            }
        }
    }
    return delta;
}

uint32_t PotentialGrid::neighbourhood(int64_t i, int64_t j, int64_t k) const {
    const GridGeometry& g = object_.grid;
    uint32_t cube = 0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int64_t x = i + dx, y = j + dy, z = k + dz;
                if (!g.contains(x, y, z))
                    continue; // outside the grid is background
                if (surface_[g.index(x, y, z)])
                    cube |= 1u << ((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1));
            }
    return cube;
}

bool PotentialGrid::apply(const KernelBall* from, const KernelBall* to, bool guard,
                          int64_t* errorDelta) {
    // Gather the per-voxel change of the field.
    touched_.clear();
    deltas_.clear();
    if (from)
        forEachSupportVoxel(*from, [&](size_t v, float f) {
            touched_.push_back(uint32_t(v));
            deltas_.push_back(-f);
        });
    if (to)
        forEachSupportVoxel(*to, [&](size_t v, float f) {
            touched_.push_back(uint32_t(v));
            deltas_.push_back(f);
        });
    // Merge the two lists by voxel (both come in increasing voxel order).
    if (from && to) {
        std::vector<uint32_t> order(touched_.size());
        for (size_t t = 0; t < order.size(); ++t)
            order[t] = uint32_t(t);
        std::stable_sort(order.begin(), order.end(),
                         [&](uint32_t a, uint32_t b) { return touched_[a] < touched_[b]; });
        std::vector<uint32_t> tv;
        std::vector<float> dv;
        for (uint32_t t : order) {
            if (!tv.empty() && tv.back() == touched_[t])
                dv.back() += deltas_[t];
            else {
                tv.push_back(touched_[t]);
                dv.push_back(deltas_[t]);
            }
        }
        touched_.swap(tv);
        deltas_.swap(dv);
    }
    const float eps = float(eps_);
    flips_.clear();
    for (size_t t = 0; t < touched_.size(); ++t) {
        const uint32_t v = touched_[t];
        const bool now = surface_[v], after = field_[v] + deltas_[t] >= eps;
        if (now != after)
            flips_.push_back(v);
    }
    const GridGeometry& g = object_.grid;
    const size_t nx = size_t(g.dims[0]), nxy = nx * size_t(g.dims[1]);
    size_t done = 0;
    if (guard && !flips_.empty()) {
        // Flip simple voxels until none is left or no progress is made.
        std::vector<uint32_t> pending(flips_), next;
        std::vector<uint32_t> flipped;
        while (!pending.empty()) {
            next.clear();
            for (uint32_t v : pending) {
                const int64_t i = int64_t(v % nx), j = int64_t((v / nx) % size_t(g.dims[1])),
                              k = int64_t(v / nxy);
                if (isSimplePoint(neighbourhood(i, j, k))) {
                    surface_[v] ^= 1;
                    flipped.push_back(v);
                } else
                    next.push_back(v);
            }
            if (next.size() == pending.size())
                break;
            pending.swap(next);
        }
        if (!pending.empty()) {
            for (uint32_t v : flipped)
                surface_[v] ^= 1;
            return false;
        }
        done = flipped.size();
    } else {
        for (uint32_t v : flips_)
            surface_[v] ^= 1;
        done = flips_.size();
    }
    (void)done;
    int64_t delta = 0;
    for (uint32_t v : flips_) {
        const bool in = surface_[v], obj = object_.inside[v];
        if (in && obj) {
            ++tp_;
            --fn_;
            delta -= 1;
        } else if (in && !obj) {
            ++fp_;
            delta += 1;
        } else if (!in && obj) {
            --tp_;
            ++fn_;
            delta += 1;
        } else {
            --fp_;
            delta -= 1;
        }
    }
    for (size_t t = 0; t < touched_.size(); ++t)
        field_[touched_[t]] += deltas_[t];
    if (errorDelta)
        *errorDelta = delta;
    return true;
}

} // namespace k10

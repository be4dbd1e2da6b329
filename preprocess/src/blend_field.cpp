#include "k10/preprocess/blend_field.hpp"

#include <algorithm>
#include <cmath>

#include "k10/blob_kernel.hpp"

namespace k10 {

BlendField::BlendField(const BallSet& balls, double radiusFactor, double threshold)
    : eps_(threshold) {
    const size_t n = balls.size();
    cx_.resize(n);
    cy_.resize(n);
    cz_.resize(n);
    r2_.resize(n);
    s_.resize(n);
    std::vector<float> support(n);
    lo_ = {1e300, 1e300, 1e300};
    hi_ = {-1e300, -1e300, -1e300};
    for (size_t i = 0; i < n; ++i) {
        cx_[i] = balls.x[i];
        cy_[i] = balls.y[i];
        cz_[i] = balls.z[i];
        const double R = radiusFactor * double(balls.radius[i]);
        r2_[i] = R * R;
        s_[i] = balls.strength.empty() ? 1.0 : double(balls.strength[i]);
        // The hierarchy's spheres are padded slightly so float rounding never loses a support.
        support[i] = float(R * (1 + 1e-6));
        lo_ = vmin(lo_, Vec3{cx_[i] - R, cy_[i] - R, cz_[i] - R});
        hi_ = vmax(hi_, Vec3{cx_[i] + R, cy_[i] + R, cz_[i] + R});
    }
    if (n > 0)
        bvh_ = buildBallBvh(balls.x.data(), balls.y.data(), balls.z.data(), support.data(), n);
}

double BlendField::term(size_t i, const Vec3& p) const {
    const double dx = p.x - cx_[i], dy = p.y - cy_[i], dz = p.z - cz_[i];
    return blobKernel(dx * dx + dy * dy + dz * dz, r2_[i], s_[i]);
}

void BlendField::sampleSlice(double z, double x0, double y0, double sx, double sy, int64_t nx,
                             int64_t ny, double* out) const {
    for (size_t b = 0; b < cx_.size(); ++b) {
        const double dz = z - cz_[b];
        const double rem = r2_[b] - dz * dz;
        if (!(rem > 0))
            continue;
        const double rho = std::sqrt(rem);
        // Index ranges with one sample of slack; the kernel itself is 0 outside the support.
        const int64_t j0 = std::max<int64_t>(0, int64_t(std::floor((cy_[b] - rho - y0) / sy)) - 1);
        const int64_t j1 =
            std::min<int64_t>(ny - 1, int64_t(std::ceil((cy_[b] + rho - y0) / sy)) + 1);
        const int64_t i0 = std::max<int64_t>(0, int64_t(std::floor((cx_[b] - rho - x0) / sx)) - 1);
        const int64_t i1 =
            std::min<int64_t>(nx - 1, int64_t(std::ceil((cx_[b] + rho - x0) / sx)) + 1);
        for (int64_t j = j0; j <= j1; ++j) {
            const double py = y0 + double(j) * sy;
            double* row = out + j * nx;
            for (int64_t i = i0; i <= i1; ++i) {
                const double px = x0 + double(i) * sx;
                const double v = term(b, {px, py, z});
                if (v != 0)
                    row[i] += v;
            }
        }
    }
}

void BlendField::ballsNear(const Vec3& lo, const Vec3& hi, std::vector<uint32_t>& ids) const {
    ids.clear();
    if (bvh_.nodes.empty())
        return;
    // Depth-first; the stack is per thread and grows with the tree's depth.
    thread_local std::vector<uint32_t> stack;
    stack.assign(1, 0);
    while (!stack.empty()) {
        const BvhNode& n = bvh_.nodes[stack.back()];
        stack.pop_back();
        if (n.lo[0] > hi.x || n.hi[0] < lo.x || n.lo[1] > hi.y || n.hi[1] < lo.y ||
            n.lo[2] > hi.z || n.hi[2] < lo.z)
            continue;
        if (n.count > 0) {
            for (uint32_t s = n.first; s < n.first + n.count; ++s)
                ids.push_back(bvh_.order[s]);
        } else {
            stack.push_back(n.first);
            stack.push_back(n.first + 1);
        }
    }
    std::sort(ids.begin(), ids.end());
}

double BlendField::valueOf(const Vec3& p, const std::vector<uint32_t>& ids) const {
    double f = 0;
    for (uint32_t i : ids) {
        const double v = term(i, p);
        if (v != 0)
            f += v;
    }
    return f;
}

Vec3 BlendField::gradientOf(const Vec3& p, const std::vector<uint32_t>& ids) const {
    Vec3 g;
    for (uint32_t i : ids) {
        const Vec3 d{p.x - cx_[i], p.y - cy_[i], p.z - cz_[i]};
        const double d2 = dot(d, d);
        if (d2 >= r2_[i])
            continue;
        const double u = 1.0 - d2 / r2_[i];
        g += d * (-4.0 * s_[i] * u / r2_[i]); // d/dp of s u^2
    }
    return g;
}

double BlendField::value(const Vec3& p) const {
    std::vector<uint32_t> ids;
    ballsNear(p, p, ids);
    return valueOf(p, ids);
}

Vec3 BlendField::gradient(const Vec3& p) const {
    std::vector<uint32_t> ids;
    ballsNear(p, p, ids);
    return gradientOf(p, ids);
}

} // namespace k10

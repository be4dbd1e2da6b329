#include "k10/model/reference_distance.hpp"

#include <algorithm>
#include <cmath>

namespace k10 {

double ReferenceDistance::absDistance(double x, double y, double z) const {
    const double p[3] = {x, y, z};
    int64_t i0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        const double u = std::clamp((p[a] - origin[size_t(a)]) / spacing[size_t(a)], 0.0,
                                    double(dims[size_t(a)] - 1));
        const double fl =
            std::min(std::floor(u), double(std::max<uint32_t>(dims[size_t(a)], 2) - 2));
        i0[a] = int64_t(std::max(fl, 0.0));
        f[a] = dims[size_t(a)] > 1 ? u - double(i0[a]) : 0.0;
    }
    const int64_t nx = dims[0], ny = dims[1];
    auto code = [&](int dx, int dy, int dz) {
        const int64_t ix = std::min<int64_t>(i0[0] + dx, int64_t(dims[0]) - 1);
        const int64_t iy = std::min<int64_t>(i0[1] + dy, int64_t(dims[1]) - 1);
        const int64_t iz = std::min<int64_t>(i0[2] + dz, int64_t(dims[2]) - 1);
        return double(codes[size_t((iz * ny + iy) * nx + ix)]);
    };
    double c = 0;
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
                c += (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]) *
                     code(dx, dy, dz);
    return std::fabs(c) * step;
}

const char* referenceDistanceProblem(const ReferenceDistance& r) {
    if (r.empty())
        return r.codes.empty() && r.origin.empty() && r.spacing.empty() ? "" : "no dims";
    if (r.dims.size() != 3 || r.origin.size() != 3 || r.spacing.size() != 3)
        return "needs 3 dims, origins and spacings";
    uint64_t count = 1;
    for (int a = 0; a < 3; ++a) {
        if (r.dims[size_t(a)] < 1 || r.dims[size_t(a)] > 4096)
            return "a dimension is outside 1..4096";
        if (!std::isfinite(r.origin[size_t(a)]) || !(r.spacing[size_t(a)] > 0) ||
            !std::isfinite(r.spacing[size_t(a)]))
            return "an origin or spacing is not finite and positive";
        count *= r.dims[size_t(a)];
    }
    if (!(r.step > 0) || !std::isfinite(r.step))
        return "its step is not finite and positive";
    if (r.codes.size() != count)
        return "its code count does not match its dims";
    return "";
}

} // namespace k10

// Built-in shapes, defined by exact inside tests evaluated at voxel centres (grid units, spacing
// 1, origin 0). Sizes are fractions of the resolution N = voxels along the longest side, chosen
// so that every wall, hole and gap stays several voxels wide from N = 16 on.
#include "k10/preprocess/io/synth_shapes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/vec3.hpp"

namespace k10 {

namespace {

constexpr int kMargin = 2;

// A grid holding a shape of the given extents (voxels), centred; returns the centre.
BinaryVolume gridFor(const Vec3& extent, Vec3& centre) {
    GridGeometry g;
    for (int a = 0; a < 3; ++a) {
        // Inside voxel centres span at most `extent`, i.e. ceil(extent) + 1 centres.
        g.dims[a] = int64_t(std::ceil(extent[a] - 1e-9)) + 1 + 2 * kMargin;
    }
    centre = {0.5 * double(g.dims[0] - 1), 0.5 * double(g.dims[1] - 1),
              0.5 * double(g.dims[2] - 1)};
    return BinaryVolume(g);
}

// Sets every voxel whose centre (relative to `centre`) passes `inside`, one z-slice per task.
template <class Inside> void fill(BinaryVolume& vol, const Vec3& centre, const Inside& inside) {
    const auto& g = vol.grid;
    parallelFor(
        size_t(g.dims[2]),
        [&](size_t k0, size_t k1) {
            for (size_t k = k0; k < k1; ++k)
                for (int64_t j = 0; j < g.dims[1]; ++j) {
                    uint8_t* row = vol.inside.data() + g.index(0, j, int64_t(k));
                    const double y = double(j) - centre.y, z = double(k) - centre.z;
                    for (int64_t i = 0; i < g.dims[0]; ++i)
                        row[i] = inside(double(i) - centre.x, y, z) ? 1 : 0;
                }
        },
        1);
}

BinaryVolume sphere(double n) {
    const double r = 0.5 * n;
    Vec3 c;
    BinaryVolume vol = gridFor({n, n, n}, c);
    fill(vol, c,
         [r2 = r * r](double x, double y, double z) { return x * x + y * y + z * z <= r2; });
    return vol;
}

BinaryVolume hollow(double n) {
    const double r = 0.5 * n, cavity = 0.25 * n;
    Vec3 c;
    BinaryVolume vol = gridFor({n, n, n}, c);
    fill(vol, c, [r2 = r * r, c2 = cavity * cavity](double x, double y, double z) {
        const double d2 = x * x + y * y + z * z;
        return d2 <= r2 && d2 > c2;
    });
    return vol;
}

BinaryVolume torus(double n) {
    const double major = 0.375 * n, minor = 0.125 * n;
    Vec3 c;
    BinaryVolume vol = gridFor({n, n, 2 * minor}, c);
    fill(vol, c, [=](double x, double y, double z) {
        const double q = std::sqrt(x * x + y * y) - major;
        return q * q + z * z <= minor * minor;
    });
    return vol;
}

// A slab whose outline is two overlapping disks, pierced by one hole in each disk.
BinaryVolume genus2(double n) {
    const double outer = 0.3 * n, half = 0.2 * n, hole = 0.14 * n, thick = 0.12 * n;
    Vec3 c;
    BinaryVolume vol = gridFor({n, 2 * outer, 2 * thick}, c);
    fill(vol, c, [=](double x, double y, double z) {
        if (std::fabs(z) > thick)
            return false;
        const double d1 = (x + half) * (x + half) + y * y, d2 = (x - half) * (x - half) + y * y;
        return std::min(d1, d2) <= outer * outer && d1 > hole * hole && d2 > hole * hole;
    });
    return vol;
}

// Trefoil (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t) swept by a ball. Strands of this curve come
// no closer than about 1.21, so a tube radius of 0.4 leaves gaps of 0.4 (2 voxels at N = 32).
BinaryVolume tubeKnot(double n) {
    constexpr double kRadius = 0.4;
    auto curve = [](double t) {
        return Vec3(std::sin(t) + 2 * std::sin(2 * t), std::cos(t) - 2 * std::cos(2 * t),
                    -std::sin(3 * t));
    };
    // Extent from a dense sampling, then a polyline fine enough that its sagitta is negligible.
    Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
    const int dense = 20000;
    double len = 0;
    for (int i = 0; i < dense; ++i) {
        const Vec3 p = curve(2 * std::numbers::pi * i / dense);
        lo = vmin(lo, p);
        hi = vmax(hi, p);
        len += length(curve(2 * std::numbers::pi * (i + 1) / dense) - p);
    }
    const Vec3 ext = hi - lo + Vec3(2 * kRadius, 2 * kRadius, 2 * kRadius);
    const double scale = n / std::max({ext.x, ext.y, ext.z});
    const double r = kRadius * scale;
    // Segments of about r/4 voxels: the chord error stays a small fraction of a voxel.
    const int segments = std::max(256, int(std::ceil(len * scale / std::max(1.0, r / 4))));
    Vec3 c;
    BinaryVolume vol = gridFor(ext * scale, c);
    const Vec3 mid = (lo + hi) * 0.5;
    std::vector<Vec3> pts(size_t(segments) + 1);
    for (int i = 0; i <= segments; ++i)
        pts[size_t(i)] = c + (curve(2 * std::numbers::pi * i / segments) - mid) * scale;
    const auto& g = vol.grid;
    parallelFor(
        size_t(g.dims[2]),
        [&](size_t k0, size_t k1) {
            for (size_t k = k0; k < k1; ++k) {
                const double z = double(k);
                for (int s = 0; s < segments; ++s) {
                    const Vec3 a = pts[size_t(s)], b = pts[size_t(s) + 1];
                    if (z < std::min(a.z, b.z) - r || z > std::max(a.z, b.z) + r)
                        continue;
                    const Vec3 e = b - a;
                    const double l2 = dot(e, e);
                    const int64_t i0 =
                        std::max<int64_t>(0, int64_t(std::ceil(std::min(a.x, b.x) - r)));
                    const int64_t i1 = std::min<int64_t>(
                        g.dims[0] - 1, int64_t(std::floor(std::max(a.x, b.x) + r)));
                    const int64_t j0 =
                        std::max<int64_t>(0, int64_t(std::ceil(std::min(a.y, b.y) - r)));
                    const int64_t j1 = std::min<int64_t>(
                        g.dims[1] - 1, int64_t(std::floor(std::max(a.y, b.y) + r)));
                    for (int64_t j = j0; j <= j1; ++j)
                        for (int64_t i = i0; i <= i1; ++i) {
                            const Vec3 p(double(i), double(j), z);
                            const double t =
                                l2 > 0 ? std::clamp(dot(p - a, e) / l2, 0.0, 1.0) : 0.0;
                            const Vec3 q = a + e * t - p;
                            if (dot(q, q) <= r * r)
                                vol.inside[g.index(i, j, int64_t(k))] = 1;
                        }
                }
            }
        },
        1);
    return vol;
}

} // namespace

const std::vector<std::string>& synthShapeNames() {
    static const std::vector<std::string> names = {"sphere", "torus", "genus2", "hollow",
                                                   "tube-knot"};
    return names;
}

bool isSynthName(const std::string& input) {
    return input.rfind("synth:", 0) == 0;
}

BinaryVolume makeSynthShape(const std::string& input, int resolution) {
    const std::string name = isSynthName(input) ? input.substr(6) : input;
    const auto& names = synthShapeNames();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string valid;
        for (const auto& n : names)
            valid += (valid.empty() ? "synth:" : ", synth:") + n;
        throw InputError(input, "unknown synthetic shape '" + name + "' (valid: " + valid + ")");
    }
    if (resolution < kSynthMinResolution || resolution > 2048)
        throw InputError(input, "resolution " + std::to_string(resolution) + " is out of range (" +
                                    std::to_string(kSynthMinResolution) + " to 2048)");
    const double n = double(resolution);
    if (name == "sphere")
        return sphere(n);
    if (name == "torus")
        return torus(n);
    if (name == "genus2")
        return genus2(n);
    if (name == "hollow")
        return hollow(n);
    return tubeKnot(n);
}

} // namespace k10

#include "k10/preprocess/export/blend_mesh.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <unistd.h>

#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

// Bytes per triangle while meshing: three edge keys per chunk and their merged copy, the sorted
// vertex keys, the triangle's indices and about half a vertex (position and normal).
constexpr double kBytesPerTriangle = 3 * 8 * 2 + 12 + 0.5 * (8 + 48);

// The point where f = eps on the segment in (f >= eps) -> out (f < eps): Illinois regula falsi on
// the exact field, bracket kept, until |f - eps| is within 1e-10 of the field's change along the
// edge (or the bracket within 1e-12 of the edge); the best point seen otherwise.
Vec3 edgeRoot(const BlendField& f, const std::vector<uint32_t>& ids, const Vec3& in,
              const Vec3& out) {
    const double eps = f.threshold();
    double a = 0, b = 1;
    double ga = f.valueOf(in, ids) - eps, gb = f.valueOf(out, ids) - eps;
    // The lattice's signs come from the same sums; guard anyway against a lying bracket.
    if (!(ga >= 0))
        return in;
    if (!(gb < 0))
        return out;
    const double tol = 1e-10 * (ga - gb);
    double bestT = ga <= -gb ? 0.0 : 1.0, bestG = std::min(ga, -gb);
    double wa = ga, wb = gb; // Illinois weights: the kept end's value, halved when it sticks
    int side = 0;
    for (int it = 0; it < 100 && bestG > tol && b - a > 1e-12; ++it) {
        double t = a + (b - a) * wa / (wa - wb);
        if (!(t > a && t < b))
            t = 0.5 * (a + b);
        const double g = f.valueOf(in + (out - in) * t, ids) - eps;
        if (std::fabs(g) < bestG) {
            bestG = std::fabs(g);
            bestT = t;
        }
        if (g >= 0) {
            a = t;
            wa = g;
            if (side == 1)
                wb *= 0.5;
            side = 1;
        } else {
            b = t;
            wb = g;
            if (side == -1)
                wa *= 0.5;
            side = -1;
        }
    }
    return in + (out - in) * bestT;
}

} // namespace

size_t defaultMeshMemory() {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    size_t kb = 0;
    while (meminfo >> key) {
        if (key == "MemAvailable:") {
            meminfo >> kb;
            break;
        }
        meminfo.ignore(1 << 10, '\n');
    }
    size_t bytes = kb * 1024;
    if (bytes == 0)
        bytes = size_t(sysconf(_SC_PHYS_PAGES)) * size_t(sysconf(_SC_PAGESIZE));
    return bytes / 2;
}

namespace {

// A lattice on the voxel centres (or on multiples of the step from the grid's origin) that covers
// every support with one sample to spare, so its boundary lies outside the surface (steps per
// axis).
SampleLattice latticeFor(const BlendField& field, const GridGeometry& grid,
                         const std::array<double, 3>& steps, const std::string& what) {
    SampleLattice L;
    const Vec3 lo = field.supportMin(), hi = field.supportMax();
    double lattice0[3];
    for (int a = 0; a < 3; ++a) {
        const double step = steps[size_t(a)];
        L.step[size_t(a)] = step;
        const double o = grid.origin[size_t(a)];
        const double first = std::floor((lo[a] - o) / step) - 1;
        const double last = std::ceil((hi[a] - o) / step) + 1;
        const double count = last - first + 1;
        if (!(count <= 1e8))
            throw InputError(what, fmt::format("mesh resolution {:g} needs {:.3g} samples along "
                                               "an axis, more than the memory allowed",
                                               step, count));
        L.dims[size_t(a)] = int64_t(count);
        lattice0[a] = o + first * step;
    }
    L.origin = {lattice0[0], lattice0[1], lattice0[2]};
    return L;
}

SurfaceMesh extractBlend(const BlendField& field, const SampleLattice& L, size_t maxTriangles) {
    IsoSurfaceSource src;
    src.sample = [&](int64_t k, double* g) {
        thread_local std::vector<uint8_t> core;
        core.resize(size_t(L.dims[0] * L.dims[1]));
        field.sampleSliceSigns(L.origin.z + double(k) * L.step[2], L.origin.x, L.origin.y,
                               L.step[0], L.step[1], L.dims[0], L.dims[1], g, core.data());
    };
    const Vec3 cell{L.step[0], L.step[1], L.step[2]};
    static std::atomic<uint64_t> calls{0};
    const uint64_t call = ++calls;
    src.place = [&](const Vec3& in, const Vec3& out, Vec3& position, Vec3& normal) {
        // Vertices come in lattice-edge order, and the (up to 7) edges of a lattice point lie
        // in the cell above it: one query of the hierarchy serves them all.
        // The cache is per thread and per call (a later mesh may have the same lattice points).
        thread_local std::vector<uint32_t> ids;
        thread_local Vec3 queried;
        thread_local uint64_t queriedCall = 0;
        const Vec3 low = vmin(in, out);
        if (queriedCall != call ||
            !(low.x == queried.x && low.y == queried.y && low.z == queried.z)) {
            field.ballsNear(low, low + cell, ids);
            queried = low;
            queriedCall = call;
        }
        thread_local std::vector<uint32_t> edgeIds;
        field.keepNear(ids, low, vmax(in, out), edgeIds);
        position = edgeRoot(field, edgeIds, in, out);
        const Vec3 g = field.gradientOf(position, edgeIds);
        normal = length(g) > 0 ? normalize(-g) : normalize(out - in);
    };
    return extractIsoSurface(L, src, maxTriangles);
}

} // namespace

SurfaceMesh meshBlendSurface(const BlendField& field, const GridGeometry& grid,
                             const BlendMeshOptions& options, const std::string& what) {
    if (!(options.step >= 0) || !std::isfinite(options.step))
        throw InputError(
            what, fmt::format("mesh resolution {:g} is not a positive length", options.step));
    if (!(field.threshold() > 0))
        throw InputError(what, "the kernel's threshold must be positive to bound the surface");
    if (field.size() == 0)
        return {};
    const size_t budget = options.maxBytes > 0 ? options.maxBytes : defaultMeshMemory();
    const std::array<double, 3> steps =
        options.step > 0 ? std::array<double, 3>{options.step, options.step, options.step}
                         : grid.spacing;
    const SampleLattice L = latticeFor(field, grid, steps, what);
    // Two slices per worker, up to 8 workers.
    const double sliceBytes = double(L.dims[0]) * double(L.dims[1]) * 8.0 * 2.0 * 8.0;
    auto tooLarge = [&](const std::string& why) {
        return InputError(what, fmt::format("mesh resolution {:g}: {}, more than the {:.0f} MB "
                                            "allowed",
                                            L.step[0], why, double(budget) / 1e6));
    };
    if (sliceBytes > 0.5 * double(budget))
        throw tooLarge(fmt::format("the lattice slices need {:.0f} MB", sliceBytes / 1e6));
    const size_t maxTriangles = size_t((double(budget) - sliceBytes) / kBytesPerTriangle);
    // A large lattice is first meshed coarsely (about 2 million samples): triangle counts grow
    // as the inverse square of the step, so a resolution that cannot fit is refused at once
    // instead of after most of the work.
    const double samples = double(L.dims[0]) * double(L.dims[1]) * double(L.dims[2]);
    if (samples > 16e6) {
        const double scale = std::cbrt(samples / 2e6);
        const std::array<double, 3> coarse{L.step[0] * scale, L.step[1] * scale, L.step[2] * scale};
        size_t coarseTriangles = 0;
        try {
            coarseTriangles =
                extractBlend(field, latticeFor(field, grid, coarse, what), maxTriangles)
                    .triangles.size();
        } catch (const MeshTooLarge& e) {
            throw tooLarge(e.what());
        }
        const double forecast = double(coarseTriangles) * scale * scale;
        if (forecast > double(maxTriangles))
            throw tooLarge(fmt::format("about {:.3g} triangles would need {:.0f} MB", forecast,
                                       forecast * kBytesPerTriangle / 1e6));
    }
    try {
        return extractBlend(field, L, maxTriangles);
    } catch (const MeshTooLarge& e) {
        throw tooLarge(e.what());
    }
}

SurfaceMesh meshBlendLevel(const Model& model, int level, const BlendMeshOptions& options) {
    const BlendKernel kernel = model.levelKernel(level);
    const BlendField field(model.levelBalls(level), kernel.radiusFactor, kernel.threshold);
    return meshBlendSurface(field, model.grid, options,
                            fmt::format("{} level {}", model.source, level));
}

} // namespace k10

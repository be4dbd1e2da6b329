#include "k10/preprocess/pyramid/surface_measures.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "k10/preprocess/export/blend_mesh.hpp"
#include "k10/preprocess/pyramid/surface_probes.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

namespace k10 {

namespace {

// The mean and 95th percentile of the sampled normal deviations (degrees), and their count.
void setAngleFigures(std::vector<double>& angle, SurfaceFigures& out) {
    const size_t n = angle.size();
    double sum = 0;
    for (double a : angle)
        sum += a;
    out.ndevMean = sum / double(n);
    const size_t rank = std::min(n - 1, size_t(std::ceil(0.95 * double(n))) - 1);
    std::nth_element(angle.begin(), angle.begin() + std::ptrdiff_t(rank), angle.end());
    out.ndevP95 = angle[rank];
    out.samples = n;
}

// normalAt(p, triangle, ids) = the unit normal of the measured surface at sample p.
using NormalAt = std::function<Vec3(const Vec3&, size_t, std::vector<uint32_t>&)>;

SurfaceFigures measure(const SurfaceMesh& mesh, const NormalAt& normalAt,
                       const ReferenceSurface& reference, size_t samples) {
    SurfaceFigures out;
    if (mesh.triangles.empty() || reference.triangleCount() == 0)
        return out;
    std::vector<double> cumulative(mesh.triangles.size());
    double area = 0;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tr = mesh.triangles[t];
        area += 0.5 * length(cross(mesh.vertices[tr[1]] - mesh.vertices[tr[0]],
                                   mesh.vertices[tr[2]] - mesh.vertices[tr[0]]));
        cumulative[t] = area;
    }
    out.areaRatio = area / reference.area();
    const size_t n = std::max<size_t>(1, std::min(samples, mesh.triangles.size()));
    std::vector<double> angle(n);
    parallelFor(
        n,
        [&](size_t b, size_t e) {
            std::vector<uint32_t> ids;
            for (size_t s = b; s < e; ++s) {
                const double at = (double(s) + 0.5) / double(n) * area;
                const size_t t = std::min<size_t>(
                    size_t(std::lower_bound(cumulative.begin(), cumulative.end(), at) -
                           cumulative.begin()),
                    mesh.triangles.size() - 1);
                const auto& tr = mesh.triangles[t];
                const Vec3 p =
                    (mesh.vertices[tr[0]] + mesh.vertices[tr[1]] + mesh.vertices[tr[2]]) / 3.0;
                const Vec3 nb = normalAt(p, t, ids);
                const Vec3 nr = reference.normal(reference.nearest(p).triangle);
                const double c = std::min(1.0, std::fabs(dot(nb, nr)));
                angle[s] = std::acos(c) * 180.0 / std::numbers::pi;
            }
        },
        64);
    setAngleFigures(angle, out);
    return out;
}

} // namespace

SurfaceFigures measureSurface(const SurfaceMesh& mesh, const BlendField& field,
                              const ReferenceSurface& reference, size_t samples) {
    return measure(
        mesh,
        [&](const Vec3& p, size_t t, std::vector<uint32_t>& ids) {
            field.ballsNear(p, p, ids);
            Vec3 g = field.gradientOf(p, ids);
            if (!(length(g) > 0)) {
                const auto& tr = mesh.triangles[t];
                g = -(mesh.normals[tr[0]] + mesh.normals[tr[1]] + mesh.normals[tr[2]]);
            }
            return normalize(-g);
        },
        reference, samples);
}

SurfaceFigures measureMesh(const SurfaceMesh& mesh, const ReferenceSurface& reference,
                           size_t samples) {
    return measure(
        mesh,
        [&](const Vec3&, size_t t, std::vector<uint32_t>&) {
            const auto& tr = mesh.triangles[t];
            return normalize(cross(mesh.vertices[tr[1]] - mesh.vertices[tr[0]],
                                   mesh.vertices[tr[2]] - mesh.vertices[tr[0]]));
        },
        reference, samples);
}

SurfaceFigures measureSurface(const BlendField& field, const GridGeometry& grid,
                              const ReferenceSurface& reference, size_t samples,
                              double stepFactor) {
    GridGeometry g = grid;
    for (double& s : g.spacing)
        s *= stepFactor;
    const SurfaceMesh mesh = meshBlendSurface(field, g, {}, "surface measures");
    return measureSurface(mesh, field, reference, samples);
}

SurfaceFigures measureSurfaceByProbes(const BlendField& field, const ReferenceSurface& reference,
                                      size_t samples, unsigned seed) {
    SurfaceFigures out;
    if (field.size() == 0 || reference.triangleCount() == 0)
        return out;
    // Lines for the reference's area, but never more than about 16,384 a family over the
    // blend's box (a reference far smaller than the blend would otherwise ask for a dense
    // lattice of lines: memory would grow as the square of the ratio).
    const double diagonal = length(field.supportMax() - field.supportMin());
    const double area = std::max(reference.area(), diagonal * diagonal * 2.0 * double(samples) /
                                                       (double(kProbeFamilies) * 16384.0));
    const ProbeLines lines = ProbeLines::forArea(area, samples, kProbeFamilies, seed);
    Timer timer;
    const std::vector<SurfaceSample> points = probeBlendSurface(field, lines);
    const double probeMs = timer.elapsedMs();
    timer.reset();
    out.areaRatio = lines.areaOf(points.size()) / reference.area();
    const size_t n = points.size();
    if (n == 0)
        return out;
    // Nearest reference points in Morton order of the samples, each search bounded by the
    // previous answer (the same answers, found faster).
    Vec3 lo = points[0].point, hi = lo;
    for (const SurfaceSample& p : points) {
        lo = vmin(lo, p.point);
        hi = vmax(hi, p.point);
    }
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-300});
    auto spread = [](uint64_t v) { // 21 bits to every third bit
        v &= 0x1fffff;
        v = (v | v << 32) & 0x1f00000000ffffull;
        v = (v | v << 16) & 0x1f0000ff0000ffull;
        v = (v | v << 8) & 0x100f00f00f00f00full;
        v = (v | v << 4) & 0x10c30c30c30c30c3ull;
        v = (v | v << 2) & 0x1249249249249249ull;
        return v;
    };
    std::vector<std::pair<uint64_t, uint32_t>> order(n);
    for (size_t s = 0; s < n; ++s) {
        const Vec3 q = (points[s].point - lo) * (1023.0 / extent);
        order[s] = {spread(uint64_t(q.x)) | spread(uint64_t(q.y)) << 1 | spread(uint64_t(q.z)) << 2,
                    uint32_t(s)};
    }
    std::sort(order.begin(), order.end());
    std::vector<double> angle(n);
    parallelFor((n + 255) / 256,
                [&](size_t c0, size_t c1) {
                    uint32_t hint = UINT32_MAX;
                    for (size_t o = c0 * 256; o < std::min(n, c1 * 256); ++o) {
                        const size_t s = order[o].second;
                        hint = reference.nearest(points[s].point, hint).triangle;
                        const Vec3 nr = reference.normal(hint);
                        const double c = std::min(1.0, std::fabs(dot(points[s].normal, nr)));
                        angle[s] = std::acos(c) * 180.0 / std::numbers::pi;
                    }
                },
                1);
    setAngleFigures(angle, out);
    spdlog::debug("surface figures: {} crossings of {} probe lines in {:.0f} ms, nearest "
                  "reference points {:.0f} ms",
                  n, lines.families(), probeMs, timer.elapsedMs());
    return out;
}

void measureLevelSurfaces(Model& model, const ReferenceSurface& reference) {
    for (int l = 0; l < model.levelCount(); ++l) {
        const BlendKernel kernel = model.levelKernel(l);
        const BlendField field(model.levelBalls(l), kernel.radiusFactor, kernel.threshold);
        const SurfaceFigures f = measureSurfaceByProbes(field, reference);
        LevelStats& s = model.levels[size_t(l)].stats;
        s.ndevMean = f.ndevMean;
        s.ndevP95 = f.ndevP95;
        s.areaRatio = f.areaRatio;
        s.surfaceMeasured = f.samples > 0;
    }
}

} // namespace k10

#include "k10/preprocess/pipeline/build_pipeline.hpp"

#include "k10/model/up_axis.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "k10/preprocess/export/reference_field.hpp"
#include "k10/preprocess/pyramid/level_figures.hpp"
#include "k10/preprocess/pyramid/level_kernel_fit.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"
#include "k10/preprocess/pyramid/surface_measures.hpp"
#include "k10/preprocess/skeleton/skeleton.hpp"
#include "k10/preprocess/skeleton/topology.hpp"
#include "k10/util/timer.hpp"

namespace k10 {

int64_t graphComponents(const Level& level, size_t nodes) {
    std::vector<uint32_t> parent(nodes);
    for (size_t i = 0; i < nodes; ++i)
        parent[i] = uint32_t(i);
    auto find = [&](uint32_t x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    };
    int64_t components = int64_t(nodes);
    for (size_t e = 0; e < level.edgeA.size(); ++e) {
        const uint32_t a = find(level.edgeA[e]), b = find(level.edgeB[e]);
        if (a != b) {
            parent[a] = b;
            --components;
        }
    }
    return components;
}

BuildOutcome buildModel(const BuildRequest& request) {
    BuildOutcome out;
    LoadedInput loaded = loadInput(request.input, request.inputOptions);
    out.timingsMs["load"] = loaded.loadMs;
    out.timingsMs["voxelize"] = loaded.voxelizeMs;
    out.inputKind = loaded.kind;
    const BinaryVolume& object = loaded.object;
    out.grid = object.grid;

    Timer t;
    out.topology = bettiNumbers(object);
    const double topologyMs = t.elapsedMs();
    spdlog::info("topology of the object: b0={} b1={} b2={} ({:.0f} ms)", out.topology.b0,
                 out.topology.b1, out.topology.b2, topologyMs);

    SkeletonResult skeleton = computeSkeleton(object, request.showProgress);
    out.timingsMs["edt"] = skeleton.edtMs;
    out.timingsMs["skeleton"] = skeleton.skeletonMs;
    out.timingsMs["minimality"] = skeleton.minimalityMs;
    out.timingsMs["reconstruction_check"] = skeleton.checkMs;
    out.timingsMs["topology"] = topologyMs;
    out.dtVoxels = skeleton.dtVoxels;
    out.cmb = skeleton.cmb;
    out.minimal = skeleton.minimal;
    out.reconstructionMismatchVoxels = skeleton.reconstructionMismatchVoxels;
    out.edtMs = skeleton.edtMs;
    out.skeletonMs = skeleton.skeletonMs;
    out.minimalityMs = skeleton.minimalityMs;

    out.model = Model::singleLevel(request.input, object.grid, std::move(skeleton.balls));
    out.model.topology = out.topology;
    out.model.voxelsInside = object.countInside();
    out.model.createdBy = request.createdBy;
    // Meshes (the bunny, the armadillo) are modelled y-up; volumes and synth: shapes are z-up.
    out.model.upAxis = uint8_t(loaded.kind == "mesh" ? UpAxis::Y : UpAxis::Z);

    const PyramidTimings pyramid = buildPyramid(out.model, object, out.topology, request.pyramid);
    out.timingsMs["graph"] = pyramid.graph;
    out.timingsMs["pyramid"] = pyramid.pyramid;
    out.timingsMs["relax"] = pyramid.relax;
    // Surface figures of every level against the reference (reported; the model's geometry and
    // content hash do not depend on them).
    t.reset();
    {
        const ReferenceSurface reference = loaded.kind == "mesh"
                                               ? ReferenceSurface::fromMesh(loaded.mesh)
                                               : ReferenceSurface::fromVolume(object);
        const double referenceMs = t.elapsedMs();
        if (request.pyramid.levelKernels) {
            Timer fitTimer;
            LevelKernelOptions ko;
            ko.quiet = request.pyramid.quiet;
            fitLevelKernels(out.model, object, reference, ko);
            out.timingsMs["level_kernels"] = fitTimer.elapsedMs();
        }
        measureLevelSurfaces(out.model, reference);
        if (!request.pyramid.quiet)
            spdlog::info("surface figures: reference surface of {} triangles in {:.0f} ms, {} "
                         "levels in {:.0f} ms",
                         reference.triangleCount(), referenceMs, out.model.levelCount(),
                         t.elapsedMs() - referenceMs);
    }
    out.timingsMs["surface"] = t.elapsedMs();
    // The object's distance field, for --colour-by level-error (in the content hash).
    t.reset();
    out.model.reference = referenceDistanceOf(object);
    out.timingsMs["reference_field"] = t.elapsedMs();
    if (!request.pyramid.quiet)
        for (int l = 0; l < out.model.levelCount(); ++l) {
            const LevelStats& s = out.model.levels[size_t(l)].stats;
            spdlog::info("level {}: {} balls, normal deviation {:.1f} deg mean, {:.1f} p95, area "
                         "ratio {:.3f}",
                         l, s.primitives, s.ndevMean, s.ndevP95, s.areaRatio);
        }
    out.graph.nodes = out.model.balls.size();
    out.graph.edges = out.model.levels[0].edgeA.size();
    out.graph.cycleRank = int64_t(out.graph.edges) - int64_t(out.graph.nodes) +
                          graphComponents(out.model.levels[0], out.graph.nodes);
    return out;
}

nlohmann::json buildReport(const BuildOutcome& o, const std::string& inputPath,
                           const std::string& modelPath, double peakRssMb) {
    const auto& g = o.grid;
    const Model& model = o.model;
    return {
        {"input",
         {{"path", inputPath},
          {"kind", o.inputKind},
          {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
          {"spacing", {g.spacing[0], g.spacing[1], g.spacing[2]}},
          {"origin", {g.origin[0], g.origin[1], g.origin[2]}},
          {"voxels_inside", model.voxelsInside}}},
        {"topology", {{"b0", o.topology.b0}, {"b1", o.topology.b1}, {"b2", o.topology.b2}}},
        {"skeleton",
         {{"dt_voxels", o.dtVoxels},
          {"cmb", o.cmb},
          {"minimal", o.minimal},
          {"reconstruction_mismatch_voxels", o.reconstructionMismatchVoxels}}},
        {"graph",
         {{"nodes", o.graph.nodes}, {"edges", o.graph.edges}, {"cycle_rank", o.graph.cycleRank}}},
        {"kernel",
         {{"type", "blob"},
          {"radius_factor", model.kernel.radiusFactor},
          {"threshold", model.kernel.threshold},
          {"fitted", model.kernel.fitted}}},
        {"levels", levelFigures(model)},
        {"model", {{"path", modelPath}, {"content_hash", model.contentHash}}},
        {"timings_ms", o.timingsMs},
        {"peak_rss_mb", peakRssMb}};
}

std::string buildSummary(const BuildOutcome& o, const std::string& inputPath,
                         const std::string& modelPath, double totalMs, double peakRssMb) {
    const auto& g = o.grid;
    const Model& model = o.model;
    return fmt::format(
        "{} -> {}\n  grid {}x{}x{}, {} voxels inside, b0={} b1={} b2={}\n"
        "  {} maximal balls -> {} minimal balls, reconstruction mismatch {} voxels\n"
        "  graph: {} nodes, {} edges, cycle rank {}; {} levels, kernel k={:.3f} eps={:.3f}\n"
        "  edt {:.0f} ms, skeleton {:.0f} ms, minimality {:.0f} ms, graph {:.0f} ms, pyramid "
        "{:.0f} ms, relaxation {:.0f} ms\n  total {:.0f} ms, peak {:.0f} MB\n",
        inputPath, modelPath, g.dims[0], g.dims[1], g.dims[2], model.voxelsInside, o.topology.b0,
        o.topology.b1, o.topology.b2, o.cmb, o.minimal, o.reconstructionMismatchVoxels,
        o.graph.nodes, o.graph.edges, o.graph.cycleRank, model.levelCount(),
        model.kernel.radiusFactor, model.kernel.threshold, o.edtMs, o.skeletonMs, o.minimalityMs,
        o.timingsMs.value("graph", 0.0), o.timingsMs.value("pyramid", 0.0),
        o.timingsMs.value("relax", 0.0), totalMs, peakRssMb);
}

} // namespace k10

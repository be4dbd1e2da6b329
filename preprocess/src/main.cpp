// k10-preprocess: the offline pipeline (build) and the tools around model files (info, export).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include "k10/atomic_file.hpp"
#include "k10/input_error.hpp"
#include "k10/logging.hpp"
#include "k10/model_io.hpp"
#include "k10/parallel_for.hpp"
#include "k10/preprocess/blend_mesh.hpp"
#include "k10/preprocess/error_plot.hpp"
#include "k10/preprocess/input_loader.hpp"
#include "k10/preprocess/level_figures.hpp"
#include "k10/preprocess/level_select.hpp"
#include "k10/preprocess/model_export.hpp"
#include "k10/preprocess/pov_export.hpp"
#include "k10/preprocess/pyramid_builder.hpp"
#include "k10/preprocess/reference_surface.hpp"
#include "k10/preprocess/skeleton.hpp"
#include "k10/preprocess/surface_measures.hpp"
#include "k10/preprocess/surface_mesh_io.hpp"
#include "k10/preprocess/topology.hpp"
#include "k10/timer.hpp"
#include "k10/view_parse.hpp"

using nlohmann::json;
using namespace k10;

namespace {

struct BuildArgs {
    std::string input, output, report;
    int resolution = 128;
    std::optional<double> label, threshold;
    std::string rawDims, rawType, rawSpacing;
    bool relax = true;
    bool quiet = false;
    int removalsPerStep = 0;
    double floorFraction = 0.01;
    double relaxWork = PyramidOptions{}.relaxWork;
};

double peakRssMb() {
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0; // ru_maxrss is in KiB on Linux
}

template <size_t N, class T> std::array<T, N> parseList(const std::string& text, const char* flag) {
    std::array<T, N> out{};
    std::stringstream in(text);
    std::string item;
    size_t n = 0;
    while (std::getline(in, item, ',')) {
        if (n >= N)
            break;
        try {
            size_t used = 0;
            if constexpr (std::is_integral_v<T>)
                out[n] = T(std::stoll(item, &used));
            else
                out[n] = T(std::stod(item, &used));
            if (used != item.size())
                throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw InputError(flag,
                             "'" + text + "' is not a list of " + std::to_string(N) + " numbers");
        }
        ++n;
    }
    if (n != N || std::getline(in, item))
        throw InputError(flag, "'" + text + "' is not a list of " + std::to_string(N) + " numbers");
    return out;
}

// Connected components of a level's graph (union-find over its edges).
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

int runBuild(const BuildArgs& a) {
    Timer total;
    json timings;
    InputOptions options;
    options.resolution = a.resolution;
    options.selection.label = a.label;
    options.selection.threshold = a.threshold;
    if (!a.rawDims.empty())
        options.raw.dims = parseList<3, int64_t>(a.rawDims, "--dims");
    if (!a.rawSpacing.empty())
        options.raw.spacing = parseList<3, double>(a.rawSpacing, "--spacing");
    options.raw.type = a.rawType;
    if (a.resolution <= 0 || a.resolution > 2048)
        throw InputError("--resolution",
                         fmt::format("{} is out of range (1 to 2048)", a.resolution));

    LoadedInput loaded = loadInput(a.input, options);
    timings["load"] = loaded.loadMs;
    timings["voxelize"] = loaded.voxelizeMs;
    const BinaryVolume& object = loaded.object;

    Timer t;
    const Topology topology = bettiNumbers(object);
    const double topologyMs = t.elapsedMs();
    spdlog::info("topology of the object: b0={} b1={} b2={} ({:.0f} ms)", topology.b0, topology.b1,
                 topology.b2, topologyMs);

    SkeletonResult skeleton = computeSkeleton(object, !a.quiet);
    timings["edt"] = skeleton.edtMs;
    timings["skeleton"] = skeleton.skeletonMs;
    timings["minimality"] = skeleton.minimalityMs;
    timings["reconstruction_check"] = skeleton.checkMs;
    timings["topology"] = topologyMs;

    Model model = Model::singleLevel(a.input, object.grid, std::move(skeleton.balls));
    model.topology = topology;
    model.voxelsInside = object.countInside();
    model.createdBy = "k10-preprocess " K10_VERSION;

    PyramidOptions pyramidOptions;
    pyramidOptions.relax = a.relax;
    pyramidOptions.quiet = a.quiet;
    pyramidOptions.removalsPerStep = a.removalsPerStep;
    pyramidOptions.floorFraction = a.floorFraction;
    pyramidOptions.relaxWork = a.relaxWork;
    const PyramidTimings pyramid = buildPyramid(model, object, topology, pyramidOptions);
    timings["graph"] = pyramid.graph;
    timings["pyramid"] = pyramid.pyramid;
    timings["relax"] = pyramid.relax;
    // Surface figures of every level against the reference (reported; the model's geometry and
    // content hash do not depend on them).
    t.reset();
    {
        const ReferenceSurface reference = loaded.kind == "mesh"
                                               ? ReferenceSurface::fromMesh(loaded.mesh)
                                               : ReferenceSurface::fromVolume(object);
        measureLevelSurfaces(model, reference);
    }
    timings["surface"] = t.elapsedMs();
    if (!a.quiet)
        for (int l = 0; l < model.levelCount(); ++l) {
            const LevelStats& s = model.levels[size_t(l)].stats;
            spdlog::info("level {}: {} balls, normal deviation {:.1f} deg mean, {:.1f} p95, area "
                         "ratio {:.3f}",
                         l, s.primitives, s.ndevMean, s.ndevP95, s.areaRatio);
        }
    const size_t graphNodes = model.balls.size();
    const size_t graphEdges = model.levels[0].edgeA.size();
    const int64_t cycleRank =
        int64_t(graphEdges) - int64_t(graphNodes) + graphComponents(model.levels[0], graphNodes);

    t.reset();
    writeModel(model, a.output);
    timings["write"] = t.elapsedMs();
    timings["total"] = total.elapsedMs();

    const auto& g = object.grid;
    json report = {
        {"input",
         {{"path", a.input},
          {"kind", loaded.kind},
          {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
          {"spacing", {g.spacing[0], g.spacing[1], g.spacing[2]}},
          {"origin", {g.origin[0], g.origin[1], g.origin[2]}},
          {"voxels_inside", model.voxelsInside}}},
        {"topology", {{"b0", topology.b0}, {"b1", topology.b1}, {"b2", topology.b2}}},
        {"skeleton",
         {{"dt_voxels", skeleton.dtVoxels},
          {"cmb", skeleton.cmb},
          {"minimal", skeleton.minimal},
          {"reconstruction_mismatch_voxels", skeleton.reconstructionMismatchVoxels}}},
        {"graph", {{"nodes", graphNodes}, {"edges", graphEdges}, {"cycle_rank", cycleRank}}},
        {"kernel",
         {{"type", "blob"},
          {"radius_factor", model.kernel.radiusFactor},
          {"threshold", model.kernel.threshold},
          {"fitted", model.kernel.fitted}}},
        {"levels", levelFigures(model)},
        {"model", {{"path", a.output}, {"content_hash", model.contentHash}}},
        {"timings_ms", timings},
        {"peak_rss_mb", peakRssMb()}};
    if (!a.report.empty()) {
        if (a.report == "-")
            std::cout << report.dump(2) << "\n";
        else
            writeFileAtomically(a.report,
                                [&](std::ostream& out) { out << report.dump(2) << "\n"; });
    }
    if (!a.quiet && a.report != "-") {
        std::cout << fmt::format(
            "{} -> {}\n  grid {}x{}x{}, {} voxels inside, b0={} b1={} b2={}\n"
            "  {} maximal balls -> {} minimal balls, reconstruction mismatch {} voxels\n"
            "  graph: {} nodes, {} edges, cycle rank {}; {} levels, kernel k={:.3f} eps={:.3f}\n"
            "  edt {:.0f} ms, skeleton {:.0f} ms, minimality {:.0f} ms, total {:.0f} ms, peak "
            "{:.0f} MB\n",
            a.input, a.output, g.dims[0], g.dims[1], g.dims[2], model.voxelsInside, topology.b0,
            topology.b1, topology.b2, skeleton.cmb, skeleton.minimal,
            skeleton.reconstructionMismatchVoxels, graphNodes, graphEdges, cycleRank,
            model.levelCount(), model.kernel.radiusFactor, model.kernel.threshold, skeleton.edtMs,
            skeleton.skeletonMs, skeleton.minimalityMs, total.elapsedMs(), peakRssMb());
    }
    return skeleton.reconstructionMismatchVoxels == 0 ? 0 : 1;
}

int runInfo(const std::string& path, bool asJson) {
    const Model m = readModel(path);
    const auto& g = m.grid;
    json info = {
        {"path", path},
        {"source", m.source},
        {"content_hash", m.contentHash},
        {"created_by", m.createdBy},
        {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
        {"spacing", {g.spacing[0], g.spacing[1], g.spacing[2]}},
        {"origin", {g.origin[0], g.origin[1], g.origin[2]}},
        {"voxels_inside", m.voxelsInside},
        {"topology", {{"b0", m.topology.b0}, {"b1", m.topology.b1}, {"b2", m.topology.b2}}},
        {"kernel",
         {{"type", "blob"},
          {"radius_factor", m.kernel.radiusFactor},
          {"threshold", m.kernel.threshold},
          {"fitted", m.kernel.fitted}}},
        {"balls", m.balls.size()},
        {"levels", levelFigures(m)}};
    if (asJson) {
        std::cout << info.dump(2) << "\n";
        return 0;
    }
    std::cout << fmt::format("{}\n  source {}\n  hash {}\n  grid {}x{}x{}, spacing {} {} {}\n"
                             "  object: {} voxels, b0={} b1={} b2={}\n"
                             "  kernel: blob, k={} eps={}{}\n  {} balls, {} level(s)\n",
                             path, m.source, m.contentHash, g.dims[0], g.dims[1], g.dims[2],
                             g.spacing[0], g.spacing[1], g.spacing[2], m.voxelsInside,
                             m.topology.b0, m.topology.b1, m.topology.b2, m.kernel.radiusFactor,
                             m.kernel.threshold, m.kernel.fitted ? " (fitted)" : "", m.balls.size(),
                             m.levelCount());
    for (int l = 0; l < m.levelCount(); ++l) {
        const LevelStats& s = m.levels[size_t(l)].stats;
        std::cout << fmt::format("  level {:3d}: {:7d} primitives", l, s.primitives);
        if (s.measured)
            std::cout << fmt::format("  iou {:.4f}  coverage {:.4f}  hausdorff {:.2f} vox "
                                     "({:.4f})  b0={} b1={}",
                                     s.iou, s.coverage, s.hausdorffVox, s.hausdorffRel, s.b0, s.b1);
        if (s.surfaceMeasured)
            std::cout << fmt::format("  ndev {:.1f}/{:.1f} deg  area {:.3f}", s.ndevMean, s.ndevP95,
                                     s.areaRatio);
        std::cout << "\n";
    }
    return 0;
}

struct ExportArgs {
    std::string model, format, output, size = "512x512", view = "30,20,3", surface = "blend";
    int level = 0;
    std::optional<double> meshResolution;
};

int runExport(const ExportArgs& a) {
    if (a.meshResolution && !(*a.meshResolution > 0 && std::isfinite(*a.meshResolution)))
        throw InputError("--mesh-resolution",
                         fmt::format("{} is not a positive length", *a.meshResolution));
    const Model m = readModel(a.model);
    if (a.level < 0 || a.level >= m.levelCount())
        throw InputError("--level", fmt::format("{} is out of range: {} has levels 0 to {}",
                                                a.level, a.model, m.levelCount() - 1));
    if (a.format == "balls-csv")
        exportBallsCsv(m, a.level, a.output);
    else if (a.format == "ply")
        exportBallsPly(m, a.level, a.output);
    else if (a.format == "nrrd" && a.surface == "union")
        exportUnionNrrd(m, a.level, a.output);
    else if (a.format == "nrrd")
        exportBlendNrrd(m, a.level, a.output);
    else if (a.format == "obj" || a.format == "stl" || a.format == "ply-mesh") {
        BlendMeshOptions options;
        options.step = a.meshResolution.value_or(0.0);
        Timer t;
        const SurfaceMesh mesh = meshBlendLevel(m, a.level, options);
        spdlog::info("level {}: {} vertices, {} triangles in {:.0f} ms", a.level,
                     mesh.vertices.size(), mesh.triangles.size(), t.elapsedMs());
        const std::string comment = fmt::format("K10 blend surface f = {:.9g} of level {} of {}",
                                                m.kernel.threshold, a.level, m.source);
        if (a.format == "obj")
            writeMeshObj(mesh, comment, a.output);
        else if (a.format == "stl")
            writeMeshStl(mesh, comment, a.output);
        else
            writeMeshPly(mesh, comment, a.output);
    } else if (a.format == "pov" || a.format == "pov-mask") {
        FrameSettings frame;
        parseSize(a.size, frame.width, frame.height);
        frame.view = parseView(a.view);
        frame.level = a.level;
        frame.mask = a.format == "pov-mask";
        writePovScene(m, a.level, frame, a.output);
    } else
        throw InputError("--format", "unknown format '" + a.format + "'");
    spdlog::info("wrote {} ({}, level {})", a.output, a.format, a.level);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"k10-preprocess: segmented volumes and meshes to multiresolution implicit "
                 "skeletal models"};
    app.require_subcommand(1);
    int threads = 0;
    bool quiet = false;
    app.add_option("--threads", threads, "worker threads (default: all cores)")
        ->check(CLI::Range(1, 256));

    BuildArgs build;
    auto* buildCmd =
        app.add_subcommand("build", "build a model file from a volume, a mesh or synth:NAME");
    buildCmd
        ->add_option("INPUT", build.input,
                     "volume (.nrrd .nhdr .nii[.gz] .inr[.gz] .mha .mhd .raw), mesh (.off .ply "
                     ".obj .stl) or synth:sphere|torus|genus2|hollow|tube-knot")
        ->required();
    buildCmd->add_option("-o,--output", build.output, "model file to write (MODEL.k10)")
        ->required();
    buildCmd
        ->add_option("--resolution", build.resolution,
                     "voxels along the longest side, for meshes and synth: shapes")
        ->capture_default_str();
    auto* labelOpt = buildCmd->add_option("--label", build.label, "object = voxels equal to V");
    buildCmd->add_option("--threshold", build.threshold, "object = voxels >= T")
        ->excludes(labelOpt);
    buildCmd->add_option("--dims", build.rawDims, "raw volumes: X,Y,Z");
    buildCmd->add_option("--type", build.rawType, "raw volumes: uint8|int16|uint16|float32");
    buildCmd->add_option("--spacing", build.rawSpacing, "raw volumes: SX,SY,SZ (default 1,1,1)");
    auto* relaxFlag = buildCmd->add_flag("--relax", build.relax,
                                         "optimise the primitives of each level (default)");
    buildCmd->add_flag("--no-relax{false}", build.relax, "skip relaxation")->excludes(relaxFlag);
    buildCmd
        ->add_option("--removals-per-step", build.removalsPerStep,
                     "primitives removed per decimation step (0 = 30 % of the level)")
        ->check(CLI::Range(0, 1 << 30))
        ->capture_default_str();
    buildCmd
        ->add_option("--floor", build.floorFraction,
                     "stop the pyramid at this share of level 0's primitives (0..1)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    buildCmd
        ->add_option("--relax-work", build.relaxWork,
                     "relaxation budget over all levels, in voxels of the scored moves' support "
                     "boxes (0 = unlimited; the same value gives the same model on any machine)")
        ->check(CLI::Range(0.0, 1e15))
        ->capture_default_str();
    buildCmd->add_option("--report", build.report, "write the build report as JSON ('-' = stdout)");
    buildCmd->add_flag("--quiet", quiet, "only warnings and errors");
    buildCmd->add_option("--threads", threads, "worker threads")->check(CLI::Range(1, 256));

    std::string infoPath;
    bool infoJson = false;
    auto* infoCmd = app.add_subcommand("info", "describe a model file and its levels");
    infoCmd->add_option("MODEL", infoPath, "model file")->required();
    infoCmd->add_flag("--json", infoJson, "print one JSON object");

    ExportArgs exp;
    auto* exportCmd = app.add_subcommand("export", "export one level of a model");
    exportCmd->add_option("MODEL", exp.model, "model file")->required();
    exportCmd->add_option("--level", exp.level, "level of detail")->capture_default_str();
    exportCmd
        ->add_option("--format", exp.format,
                     "balls-csv | ply (balls) | nrrd | pov | pov-mask | obj | stl | ply-mesh "
                     "(triangulated blend surface)")
        ->required()
        ->check(CLI::IsMember(
            {"balls-csv", "ply", "nrrd", "pov", "pov-mask", "obj", "stl", "ply-mesh"}));
    exportCmd
        ->add_option("--surface", exp.surface,
                     "nrrd: blend (f >= eps at voxel centres, as rendered) | union (of balls)")
        ->check(CLI::IsMember({"blend", "union"}))
        ->capture_default_str();
    exportCmd->add_option("--mesh-resolution", exp.meshResolution,
                          "obj, stl, ply-mesh: lattice step in model units (default: the "
                          "model's voxel size)");
    exportCmd->add_option("--size", exp.size, "image size WxH (pov, pov-mask)")
        ->capture_default_str();
    exportCmd->add_option("--view", exp.view, "AZ,EL,DIST as in k10-render (pov, pov-mask)")
        ->capture_default_str();
    exportCmd->add_option("-o,--output", exp.output, "file to write")->required();

    std::string selectPath;
    std::optional<double> minIou, maxHausdorffRel;
    auto* selectCmd = app.add_subcommand("select", "print the coarsest level that meets a bound");
    selectCmd->add_option("MODEL", selectPath, "model file")->required();
    selectCmd->add_option("--min-iou", minIou, "the level's IoU must be at least X (0..1)");
    selectCmd->add_option("--max-hausdorff-rel", maxHausdorffRel,
                          "the level's Hausdorff distance over the diagonal at most Y (0..1)");

    std::string plotPath, plotOut;
    auto* plotCmd = app.add_subcommand("plot", "plot IoU and Hausdorff against primitives");
    plotCmd->add_option("MODEL", plotPath, "model file")->required();
    plotCmd->add_option("-o,--output", plotOut, "errors.png or errors.svg")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "k10-preprocess: " << e.what() << "\n";
        return 2;
    }
    build.quiet = quiet;
    setupLogging("k10-preprocess", quiet);
    if (threads > 0)
        setThreadCount(threads);
    try {
        if (*buildCmd)
            return runBuild(build);
        if (*infoCmd)
            return runInfo(infoPath, infoJson);
        if (*exportCmd)
            return runExport(exp);
        if (*selectCmd) {
            const Model m = readModel(selectPath);
            const int level = selectLevel(m, minIou, maxHausdorffRel);
            if (level < 0) {
                std::cerr << "k10-preprocess: " << selectPath
                          << ": no level meets the bound (see k10-preprocess info)\n";
                return 2;
            }
            std::cout << level << "\n";
            return 0;
        }
        if (*plotCmd) {
            plotErrors(readModel(plotPath), plotOut);
            spdlog::info("wrote {}", plotOut);
            return 0;
        }
    } catch (const InputError& e) {
        std::cerr << "k10-preprocess: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "k10-preprocess: internal error: " << e.what() << "\n";
        return 1;
    }
    return 2;
}

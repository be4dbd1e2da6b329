// Benchmark of the multiresolution stage (graph, pyramid, errors, relaxation) on a real or synth
// input, against a naive baseline measured in the same run: at each level's primitive count, a
// greedy largest-ball-first cover of the same minimal balls, blend fitted the same way.
//   k10-bench-pyramid [INPUT=$K10_DATA/meshes/bunny00.off] [RESOLUTION=256] [--no-relax]
// It ends with the figures: the best levels with at most 3,000 and 1,000 primitives, and
// the level with at most 19 % of level 0's (the paper's mushroom figure).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <string>
#include <sys/resource.h>

#include "k10/cli/run_main.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/preprocess/io/input_loader.hpp"
#include "k10/preprocess/pyramid/blend_fit.hpp"
#include "k10/preprocess/pyramid/level_error.hpp"
#include "k10/preprocess/pyramid/level_kernel_fit.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"
#include "k10/preprocess/pyramid/pyramid_builder.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"
#include "k10/preprocess/pyramid/surface_measures.hpp"
#include "k10/preprocess/skeleton/skeleton.hpp"
#include "k10/preprocess/skeleton/topology.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

using namespace k10;

namespace {

// Largest ball first; a ball is taken when it covers at least one voxel not yet covered.
BallSet naiveCover(const GridGeometry& grid, const BallSet& balls, size_t count) {
    std::vector<uint32_t> order(balls.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return balls.radius[a] > balls.radius[b]; });
    std::vector<uint8_t> covered(grid.voxelCount(), 0);
    BallSet out;
    for (uint32_t b : order) {
        if (out.size() >= count)
            break;
        bool fresh = false;
        const double gx = (balls.x[b] - grid.origin[0]) / grid.spacing[0],
                     gy = (balls.y[b] - grid.origin[1]) / grid.spacing[1],
                     gz = (balls.z[b] - grid.origin[2]) / grid.spacing[2];
        forEachBallSpan(grid, gx, gy, gz, double(balls.radius[b]) * balls.radius[b], 0,
                        grid.dims[2], [&](int64_t k, int64_t j, int64_t i0, int64_t i1) {
                            for (int64_t i = i0; i < i1; ++i) {
                                uint8_t& c = covered[grid.index(i, j, k)];
                                fresh |= !c;
                                c = 1;
                            }
                            return true;
                        });
        if (fresh)
            out.push(balls.x[b], balls.y[b], balls.z[b], balls.radius[b]);
    }
    return out;
}

// CPU time (user + system, all threads) of this process so far, in ms: the machine is shared,
// so wall time alone is noisy.
double processCpuMs() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

} // namespace

int run(std::string input, int resolution, bool relax, double relaxWork, bool meshFigures);

int main(int argc, char** argv) {
    setupLogging("k10-bench-pyramid", false);
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    CLI::App app{"Multiresolution stage (graph, pyramid, errors, relaxation) against a naive "
                 "largest-ball-first cover"};
    app.set_version_flag("--version", std::string("k10-bench-pyramid ") + k10::k10Version());
    std::string input;
    int resolution = 256;
    bool noRelax = false;
    app.add_option("input", input, "mesh, volume or synth:NAME (default: the bunny of K10_DATA)");
    app.add_option("resolution", resolution, "voxels along the longest side of a mesh")
        ->capture_default_str();
    app.add_flag("--no-relax", noRelax, "skip the relaxation");
    double relaxWork = PyramidOptions{}.relaxWork;
    app.add_option("--relax-work", relaxWork, "relaxation budget (as k10-preprocess build)")
        ->capture_default_str();
    bool meshFigures = false;
    app.add_flag("--mesh-figures", meshFigures,
                 "also time the surface figures the old way (each level meshed at the voxel "
                 "size) and print both side by side");
    CLI11_PARSE(app, argc, argv);
    try {
        return run(input, resolution, !noRelax, relaxWork, meshFigures);
    } catch (const InputError& e) {
        std::fprintf(stderr, "k10-bench-pyramid: %s\n", e.what());
        return 2;
    }
}

int run(std::string input, int resolution, bool relax, double relaxWork, bool meshFigures) {
    if (input.empty()) {
        const char* env = std::getenv("K10_DATA");
        const std::string data = env ? env : K10_SOURCE_DIR "/../shared/data";
        input = data + "/meshes/bunny00.off";
        if (!std::filesystem::exists(input)) {
            std::printf("no input (%s missing); pass INPUT or set K10_DATA\n", input.c_str());
            return 0;
        }
    }
    InputOptions io;
    io.resolution = resolution;
    const LoadedInput in = loadInput(input, io);
    const BinaryVolume& object = in.object;
    const Topology topo = bettiNumbers(object);
    const SkeletonResult sk = computeSkeleton(object, false);
    std::printf("input %s at %d: dims %lld x %lld x %lld, %zu voxels inside, b0 %d b1 %d b2 %d\n",
                input.c_str(), resolution, (long long)object.grid.dims[0],
                (long long)object.grid.dims[1], (long long)object.grid.dims[2],
                object.countInside(), topo.b0, topo.b1, topo.b2);
    std::printf("skeleton: %llu CMB, %llu minimal balls, threads %d\n", (unsigned long long)sk.cmb,
                (unsigned long long)sk.minimal, threadCount());

    Model model = Model::singleLevel(input, object.grid, sk.balls);
    PyramidOptions po;
    po.relax = relax;
    po.relaxWork = relaxWork;
    po.quiet = false;
    Timer total;
    const double cpu0 = processCpuMs();
    const PyramidTimings t = buildPyramid(model, object, topo, po);
    // The surface figures of every level (as the build reports them), timed with the rest.
    Timer surfaceTimer;
    const double surfaceCpu0 = processCpuMs();
    const ReferenceSurface reference = in.kind == "mesh" ? ReferenceSurface::fromMesh(in.mesh)
                                                         : ReferenceSurface::fromVolume(object);
    measureLevelSurfaces(model, reference);
    const double surfaceMs = surfaceTimer.elapsedMs(), surfaceCpuMs = processCpuMs() - surfaceCpu0;
    const double totalMs = total.elapsedMs(), cpuMs = processCpuMs() - cpu0;
    const Level& l0 = model.levels[0];
    std::printf("graph: nodes %zu edges %zu cycle_rank %lld\n", model.balls.size(), l0.edgeA.size(),
                (long long)(int64_t(l0.edgeA.size()) - int64_t(model.balls.size()) + topo.b0));
    std::printf("kernel: k %.4f eps %.4f\n", model.kernel.radiusFactor, model.kernel.threshold);
    std::printf("time: graph %.0f ms, pyramid+errors %.0f ms, relax %.0f ms, surface figures "
                "%.0f ms (cpu %.0f ms), total %.0f ms, cpu %.0f ms\n",
                t.graph, t.pyramid, t.relax, surfaceMs, surfaceCpuMs, totalMs, cpuMs);

    // The per-level kernels (issue 14 item 2) on a copy, figures side by side with the single
    // kernel's: the same balls, the same pyramid, the same reference and sampling.
    Model fitted = model;
    Timer fitTimer;
    const double fitCpu0 = processCpuMs();
    fitLevelKernels(fitted, object, reference);
    measureLevelSurfaces(fitted, reference);
    const double fitMs = fitTimer.elapsedMs(), fitCpuMs = processCpuMs() - fitCpu0;
    std::printf("per-level kernels: fit and figures %.0f ms (cpu %.0f ms)\n", fitMs, fitCpuMs);
    std::printf("%5s %6s | %-45s | %-59s\n", "", "", "single kernel", "per-level kernel");
    std::printf("%5s %6s | %7s %6s %7s %7s %6s | %6s %6s %7s %6s %7s %7s %6s\n", "level", "prims",
                "iou", "hd%", "ndev", "p95", "area", "k", "eps", "iou", "hd%", "ndev", "p95",
                "area");
    for (int l = 0; l < model.levelCount(); ++l) {
        const LevelStats& a = model.levels[size_t(l)].stats;
        const LevelStats& b = fitted.levels[size_t(l)].stats;
        const BlendKernel kb = fitted.levelKernel(l);
        std::printf("%5d %6u | %7.4f %6.3f %7.2f %7.2f %6.3f | %6.3f %6.3f %7.4f %6.3f %7.2f "
                    "%7.2f %6.3f%s\n",
                    l, a.primitives, a.iou, 100 * a.hausdorffRel, a.ndevMean, a.ndevP95,
                    a.areaRatio, kb.radiusFactor, kb.threshold, b.iou, 100 * b.hausdorffRel,
                    b.ndevMean, b.ndevP95, b.areaRatio,
                    fitted.levels[size_t(l)].kernel.empty() ? "  (shared)" : "");
    }
    {
        const std::string path =
            (std::filesystem::temp_directory_path() / "k10_bench_fitted.k10").string();
        writeModel(fitted, path);
        std::printf("file with per-level kernels: %.0f bytes\n",
                    double(std::filesystem::file_size(path)));
        std::filesystem::remove(path);
    }

    // File sizes: all levels vs level 0 alone.
    const auto dir = std::filesystem::temp_directory_path();
    const std::string full = (dir / "k10_bench_full.k10").string(),
                      one = (dir / "k10_bench_l0.k10").string();
    writeModel(model, full);
    Model single = Model::singleLevel(input, object.grid, model.balls);
    single.kernel = model.kernel;
    single.levels[0] = model.levels[0];
    writeModel(single, one);
    const double fullBytes = double(std::filesystem::file_size(full)),
                 oneBytes = double(std::filesystem::file_size(one));
    std::printf("file: %.0f bytes all %d levels, %.0f bytes level 0 alone, ratio %.3f\n", fullBytes,
                model.levelCount(), oneBytes, fullBytes / oneBytes);
    std::filesystem::remove(full);
    std::filesystem::remove(one);

    const LevelErrorMeter meter(object);
    std::printf("%5s %7s %8s %8s %8s %8s %4s %4s | %8s %8s %8s\n", "level", "prims", "iou",
                "iou_pre", "hd_vox", "hd_rel", "b0", "b1", "naive_iou", "naive_hd", "naive_k");
    int wins = 0, compared = 0;
    for (int l = 0; l < model.levelCount(); ++l) {
        const LevelStats& s = model.levels[size_t(l)].stats;
        const BallSet naive = naiveCover(object.grid, model.balls, s.primitives);
        const BlendFit nf = fitBlend(object, naive);
        PotentialGrid ng(object, nf.kernel.radiusFactor, nf.kernel.threshold);
        ng.build(naive);
        const LevelStats ns = meter.measure(ng.surface(), false);
        const bool win = s.iou > ns.iou && s.hausdorffRel <= ns.hausdorffRel;
        wins += win;
        ++compared;
        std::printf("%5d %7u %8.4f %8.4f %8.2f %8.4f %4d %4d | %8.4f %8.4f %8.3f %s\n", l,
                    s.primitives, s.iou, s.iouBeforeRelax, s.hausdorffVox, s.hausdorffRel, s.b0,
                    s.b1, ns.iou, ns.hausdorffRel, nf.kernel.radiusFactor,
                    win ? "" : "(naive not beaten)");
    }
    std::printf("K10 beats the naive cover on both iou and hausdorff_rel at %d of %d counts\n",
                wins, compared);
    // Surface figures (DESIGN.md ndev_mean, ndev_p95, area_ratio) against the reference (the
    // input mesh, or the smoothed object's iso-surface), and the voxel baseline: the iso-surface
    // 0.5 of the object smoothed by a Gaussian of sigma = 1 voxel, measured the same way.
    std::printf("surface figures vs %s (%zu triangles, area %.6g), single fitted kernel k %.4f "
                "eps %.4f:\n",
                in.kind == "mesh" ? "the input mesh" : "the smoothed object's iso-surface",
                reference.triangleCount(), reference.area(), model.kernel.radiusFactor,
                model.kernel.threshold);
    std::vector<SurfaceFigures> meshed;
    double meshedMs = 0, meshedCpuMs = 0;
    if (meshFigures) {
        // The figures as the build took them before the probe lines: each level meshed at the
        // voxel size, 30,000 area-uniform triangle centroids.
        Timer mt;
        const double cpu0m = processCpuMs();
        for (int l = 0; l < model.levelCount(); ++l)
            meshed.push_back(measureSurface(
                BlendField(model.levelBalls(l), model.kernel.radiusFactor, model.kernel.threshold),
                model.grid, reference, 30000, 1.0));
        meshedMs = mt.elapsedMs();
        meshedCpuMs = processCpuMs() - cpu0m;
    }
    std::printf("%5s %7s %8s %8s %9s %9s %10s", "level", "prims", "iou", "hd_rel", "ndev_mean",
                "ndev_p95", "area_ratio");
    if (meshFigures)
        std::printf(" | %9s %9s %10s  (meshed at 1 voxel)", "ndev_mean", "ndev_p95", "area_ratio");
    std::printf("\n");
    for (int l = 0; l < model.levelCount(); ++l) {
        const LevelStats& s = model.levels[size_t(l)].stats;
        std::printf("%5d %7u %8.4f %8.4f %9.2f %9.2f %10.4f", l, s.primitives, s.iou,
                    s.hausdorffRel, s.ndevMean, s.ndevP95, s.areaRatio);
        if (meshFigures)
            std::printf(" | %9.2f %9.2f %10.4f", meshed[size_t(l)].ndevMean,
                        meshed[size_t(l)].ndevP95, meshed[size_t(l)].areaRatio);
        std::printf("\n");
    }
    if (meshFigures)
        std::printf("surface figures of all levels: probe lines %.0f ms (cpu %.0f ms, with the "
                    "reference's index), meshed at 1 voxel %.0f ms (cpu %.0f ms)\n",
                    surfaceMs, surfaceCpuMs, meshedMs, meshedCpuMs);
    // What a smoother single kernel would give at level 0 (the fit picks k by IoU alone): k
    // scanned, eps the best for IoU at that k, every figure measured the same way.
    std::printf("level 0 with other kernels (eps best for IoU at each k):\n");
    std::printf("%6s %7s %8s %8s %9s %9s %10s\n", "k", "eps", "iou", "hd_rel", "ndev_mean",
                "ndev_p95", "area_ratio");
    for (double k : {model.kernel.radiusFactor, 1.15, 1.3, 1.5}) {
        PotentialGrid pg(object, k, 0.5);
        pg.build(model.balls);
        double eps = 0.5;
        bestThreshold(object, pg.field(), &eps);
        PotentialGrid at(object, k, eps);
        at.build(model.balls);
        const LevelStats st = meter.measure(at.surface(), false);
        const SurfaceFigures sf =
            measureSurfaceByProbes(BlendField(model.balls, k, eps), reference);
        std::printf("%6.3f %7.4f %8.4f %8.4f %9.2f %9.2f %10.4f\n", k, eps, st.iou, st.hausdorffRel,
                    sf.ndevMean, sf.ndevP95, sf.areaRatio);
    }
    if (in.kind == "mesh") {
        const ReferenceSurface voxels = ReferenceSurface::fromVolume(object);
        SurfaceMesh vm;
        vm.vertices = voxels.mesh().vertices;
        vm.triangles = voxels.mesh().triangles;
        const SurfaceFigures vf = measureMesh(vm, reference);
        std::printf("%5s %7s %8s %8s %9.2f %9.2f %10.4f  (voxel baseline: smoothed object, "
                    "sigma 1 voxel)\n",
                    "-", "-", "-", "-", vf.ndevMean, vf.ndevP95, vf.areaRatio);
    }
    // The figures: the best level under a primitive count, and the first level at or
    // below 19 % of level 0.
    auto bestUnder = [&](double count) {
        int best = -1;
        for (int l = 0; l < model.levelCount(); ++l)
            if (model.levels[size_t(l)].stats.primitives <= count &&
                (best < 0 ||
                 model.levels[size_t(l)].stats.iou > model.levels[size_t(best)].stats.iou))
                best = l;
        return best;
    };
    auto report = [&](const char* what, int l) {
        if (l < 0) {
            std::printf("%s: no level\n", what);
            return;
        }
        const LevelStats& s = model.levels[size_t(l)].stats;
        std::printf("%s: level %d, %u primitives (%.1f %% of level 0), iou %.4f, hausdorff_rel "
                    "%.4f, b0 %d, b1 %d\n",
                    what, l, s.primitives,
                    100.0 * s.primitives / double(model.levels[0].stats.primitives), s.iou,
                    s.hausdorffRel, s.b0, s.b1);
    };
    report("best level with <= 3000 primitives", bestUnder(3000));
    report("best level with <= 1000 primitives", bestUnder(1000));
    int at19 = -1;
    for (int l = 0; l < model.levelCount() && at19 < 0; ++l)
        if (model.levels[size_t(l)].stats.primitives <= 0.19 * model.levels[0].stats.primitives)
            at19 = l;
    report("level with <= 19 % of level 0's primitives", at19);
    return 0;
}

// Benchmark of the surface figures (ndev_mean, ndev_p95, area_ratio): their cost per level and
// how they move with the step the blend is meshed at (1, 2 and 3 voxels), side by side.
//   k10-bench-surface MODEL.k10 [REFERENCE_MESH] [--levels 0,5,11]
// Without REFERENCE_MESH the reference is the smoothed iso-surface of the model's level 0 blend
// revoxelized on its grid (as the build does for volume inputs, from the object).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "k10/model/model_reader.hpp"
#include "k10/preprocess/export/model_export.hpp"
#include "k10/preprocess/io/mesh_reader.hpp"
#include "k10/preprocess/pyramid/surface_measures.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

using namespace k10;

int main(int argc, char** argv) {
    CLI::App app{"k10-bench-surface: surface figures vs the meshing step"};
    std::string modelPath, meshPath, levelList = "0";
    app.add_option("MODEL", modelPath, "model file")->required();
    app.add_option("REFERENCE_MESH", meshPath, "the input mesh the model was built from");
    app.add_option("--levels", levelList, "comma-separated levels")->capture_default_str();
    bool probesOnly = false;
    unsigned seeds = 5;
    app.add_flag("--probes-only", probesOnly, "skip the meshed figures (the old path)");
    app.add_option("--seeds", seeds, "sets of probe line offsets per level")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    setupLogging("k10-bench-surface", false, std::getenv("K10_VERBOSE") != nullptr);
    try {
        const Model m = readModel(modelPath);
        Timer t;
        const ReferenceSurface ref = meshPath.empty()
                                         ? ReferenceSurface::fromVolume(revoxelizeBlend(m, 0))
                                         : ReferenceSurface::fromMesh(readMesh(meshPath));
        std::printf("%s: reference %s, %zu triangles, %.0f ms; %d threads\n", modelPath.c_str(),
                    meshPath.empty() ? "level 0 revoxelized" : meshPath.c_str(),
                    ref.triangleCount(), t.elapsedMs(), threadCount());
        std::printf("%6s %7s %5s %9s %9s %10s %9s\n", "level", "balls", "step", "ndev_mean",
                    "ndev_p95", "area_ratio", "ms");
        std::stringstream levels(levelList);
        std::string item;
        while (std::getline(levels, item, ',')) {
            const int level = std::stoi(item);
            if (level < 0 || level >= m.levelCount())
                throw InputError("--levels", "no level " + item);
            const BlendField field(m.levelBalls(level), m.kernel.radiusFactor, m.kernel.threshold);
            for (double step : {1.0, 2.0, 3.0}) {
                if (probesOnly)
                    break;
                t.reset();
                const SurfaceFigures f = measureSurface(field, m.grid, ref, 30000, step);
                std::printf("%6d %7u %5s %9.2f %9.2f %10.4f %9.0f  mesh at %.0f voxel(s)\n", level,
                            m.levels[size_t(level)].stats.primitives, "mesh", f.ndevMean, f.ndevP95,
                            f.areaRatio, t.elapsedMs(), step);
            }
            // The probe lines (what the build uses), with five sets of line offsets: their
            // spread is the figures' sampling error.
            double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
            for (unsigned seed = 0; seed < seeds; ++seed) {
                t.reset();
                const SurfaceFigures f = measureSurfaceByProbes(field, ref, 30000, seed);
                std::printf("%6d %7u %5s %9.2f %9.2f %10.4f %9.0f  probe lines, seed %u, %zu "
                            "crossings\n",
                            level, m.levels[size_t(level)].stats.primitives, "lines", f.ndevMean,
                            f.ndevP95, f.areaRatio, t.elapsedMs(), seed, f.samples);
                const double v[3] = {f.ndevMean, f.ndevP95, f.areaRatio};
                for (int q = 0; q < 3; ++q) {
                    lo[q] = std::min(lo[q], v[q]);
                    hi[q] = std::max(hi[q], v[q]);
                }
            }
            std::printf("%6d spread over the seeds: ndev_mean %.3f, ndev_p95 %.3f deg, area_ratio "
                        "%.4f\n",
                        level, hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "k10-bench-surface: %s\n", e.what());
        return 2;
    }
    return 0;
}

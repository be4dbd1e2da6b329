// k10-bench-skeleton: times each stage of the exact skeleton on real data and compares the EDT
// with SciPy's distance_transform_edt in the same run. Usage:
//   k10-bench-skeleton [--data DIR] [--repeats N] [--no-scipy] [--case NAME-PREFIX]
// DIR defaults to $K10_DATA, else ../shared/data next to the source tree.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include "k10/logging.hpp"
#include "k10/parallel_for.hpp"
#include "k10/preprocess/ball_rasterizer.hpp"
#include "k10/preprocess/distance_transform.hpp"
#include "k10/preprocess/input_loader.hpp"
#include "k10/preprocess/medial_axis.hpp"
#include "k10/preprocess/minimal_ball_cover.hpp"
#include "k10/timer.hpp"

using namespace k10;

namespace {

std::string dataDir(int argc, char** argv) {
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == "--data")
            return argv[i + 1];
    if (const char* env = std::getenv("K10_DATA"))
        return env;
    return std::string(K10_SOURCE_DIR) + "/../shared/data";
}

double scipyEdtMs(const BinaryVolume& v, int repeats) {
    const std::string raw = "/tmp/k10-bench-edt-" + std::to_string(getpid()) + ".raw";
    {
        std::ofstream out(raw, std::ios::binary);
        out.write(reinterpret_cast<const char*>(v.inside.data()), std::streamsize(v.inside.size()));
    }
    const auto& g = v.grid;
    const std::string cmd =
        fmt::format("{} {}/tests/bench/scipy_edt.py {} {} {} {} {} {} {} {}",
                    // Debian's python3 has python3-scipy; a python3 earlier on PATH may not.
                    std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3",
                    K10_SOURCE_DIR, raw, g.dims[0], g.dims[1], g.dims[2], g.spacing[0],
                    g.spacing[1], g.spacing[2], repeats);
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string output;
    char buffer[512];
    while (pipe && fgets(buffer, sizeof buffer, pipe))
        output += buffer;
    if (pipe)
        pclose(pipe);
    std::remove(raw.c_str());
    try {
        return nlohmann::json::parse(output).at("scipy_edt_ms").get<double>();
    } catch (...) {
        return -1;
    }
}

} // namespace

int main(int argc, char** argv) {
    setupLogging("k10-bench-skeleton", true);
    int repeats = 3;
    bool scipy = true;
    std::string only; // --case PREFIX: run only the cases whose name starts with it
    for (int i = 1; i < argc; ++i) {
        if (std::string(argv[i]) == "--case" && i + 1 < argc)
            only = argv[i + 1];
        if (std::string(argv[i]) == "--repeats" && i + 1 < argc)
            repeats = std::atoi(argv[i + 1]);
        if (std::string(argv[i]) == "--no-scipy")
            scipy = false;
    }
    const std::string data = dataDir(argc, argv);
    struct Case {
        std::string name, input;
        int resolution;
        std::optional<double> label;
    };
    const std::vector<Case> cases = {
        {"bunny@128", data + "/meshes/bunny00.off", 128, {}},
        {"bunny@256", data + "/meshes/bunny00.off", 256, {}},
        {"bunny@384", data + "/meshes/bunny00.off", 384, {}},
        {"liver(255)", data + "/volumes/liver.inr.gz", 0, 255.0},
    };
    std::cout << fmt::format("threads: {}\n", threadCount());
    std::cout << fmt::format(
        "{:<11} {:>14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:>8} {:>7}\n", "case",
        "grid", "load ms", "vox ms", "edt ms", "Mvox/s", "rdma ms", "min ms", "balls", "scipy ms",
        "speedup", "B/vox");
    for (const Case& c : cases) {
        if (!only.empty() && c.name.rfind(only, 0) != 0)
            continue;
        if (!std::filesystem::exists(c.input)) {
            std::cout << fmt::format("{:<11} skipped: {} not found (set K10_DATA)\n", c.name,
                                     c.input);
            continue;
        }
        InputOptions opt;
        opt.resolution = c.resolution > 0 ? c.resolution : 128;
        opt.selection.label = c.label;
        const LoadedInput in = loadInput(c.input, opt);
        const auto& g = in.object.grid;
        double best = 1e300;
        std::vector<float> dt;
        for (int r = 0; r < repeats; ++r) {
            Timer t;
            dt = squaredDistanceTransform(in.object);
            best = std::min(best, t.elapsedMs());
        }
        Timer t;
        const MedialBalls m = reducedMedialAxis(g, dt);
        const double rdmaMs = t.elapsedMs();
        dt = {};
        t.reset();
        const auto kept = minimalBallCover(g, m);
        const double minMs = t.elapsedMs();
        struct rusage usage {};
        getrusage(RUSAGE_SELF, &usage);
        const double bytesPerVoxel = double(usage.ru_maxrss) * 1024.0 / double(g.voxelCount());
        const double scipyMs = scipy ? scipyEdtMs(in.object, repeats) : -1;
        std::cout << fmt::format("{:<11} {:>14} {:>9.0f} {:>9.0f} {:>9.1f} {:>9.0f} {:>9.1f} "
                                 "{:>9.1f} {:>8} {:>9.0f} {:>7.1f}x {:>7.1f}\n",
                                 c.name, fmt::format("{}x{}x{}", g.dims[0], g.dims[1], g.dims[2]),
                                 in.loadMs, in.voxelizeMs, best,
                                 double(g.voxelCount()) / best / 1e3, rdmaMs, minMs, kept.size(),
                                 scipyMs, scipyMs > 0 ? scipyMs / best : 0.0, bytesPerVoxel);
    }
    std::cout << "B/vox: peak RSS of this process so far over the grid's voxels (an upper bound; "
                 "the process holds earlier cases too)\n";
    return 0;
}

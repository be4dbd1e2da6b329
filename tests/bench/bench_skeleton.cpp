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

#include "k10/cli/run_main.hpp"
#include "k10/preprocess/io/input_loader.hpp"
#include "k10/preprocess/skeleton/distance_transform.hpp"
#include "k10/preprocess/skeleton/medial_axis.hpp"
#include "k10/preprocess/skeleton/minimal_ball_cover.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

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

// Resets the kernel's peak-RSS mark (VmHWM), so that later peaks belong to the stages measured.
void resetPeakMemory() {
    std::ofstream("/proc/self/clear_refs") << "5";
}

size_t peakMemoryBytes() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0)
            return size_t(std::stoull(line.substr(6))) * 1024;
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    return size_t(usage.ru_maxrss) * 1024;
}

double loadAverage() {
    double one = 0;
    std::ifstream("/proc/loadavg") >> one;
    return one;
}

} // namespace

int main(int argc, char** argv) {
    if (argc > 1 && std::string(argv[1]) == "--version") {
        std::printf("k10-bench-skeleton %s\n", k10::k10Version());
        return 0;
    }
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
    std::cout << fmt::format("{:<11} {:>12} {:>7} {:>8} {:>7} {:>9} {:>8} {:>8} {:>8} {:>8} {:>7} "
                             "{:>6} {:>6} {:>5}\n",
                             "case", "grid", "vox ms", "edt ms", "Mvox/s", "scipy ms", "speedup",
                             "rdma ms", "min ms", "skel ms", "cmb", "balls", "B/vox", "load");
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
        resetPeakMemory(); // the skeleton's own peak, with the object it works on held
        const size_t held = peakMemoryBytes();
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
        spdlog::debug("bench: peak {:.1f} B/voxel after the EDT and medial axis",
                      double(peakMemoryBytes()) / double(g.voxelCount()));
        dt = {};
        t.reset();
        const auto kept = minimalBallCover(in.object, m);
        const double minMs = t.elapsedMs();
        spdlog::debug("bench: {:.1f} B/voxel resident when the skeleton starts",
                      double(held) / double(g.voxelCount()));
        const double bytesPerVoxel = double(peakMemoryBytes()) / double(g.voxelCount());
        const double scipyMs = scipy ? scipyEdtMs(in.object, repeats) : -1;
        std::cout << fmt::format("{:<11} {:>12} {:>7.0f} {:>8.1f} {:>7.0f} {:>9.0f} {:>7.1f}x "
                                 "{:>8.1f} {:>8.1f} {:>8.1f} {:>7} {:>6} {:>6.1f} {:>5.2f}\n",
                                 c.name, fmt::format("{}x{}x{}", g.dims[0], g.dims[1], g.dims[2]),
                                 in.voxelizeMs, best, double(g.voxelCount()) / best / 1e3, scipyMs,
                                 scipyMs > 0 ? scipyMs / best : 0.0, rdmaMs, minMs,
                                 best + rdmaMs + minMs, m.centre.size(), kept.size(), bytesPerVoxel,
                                 loadAverage());
    }
    std::cout << "skel ms = edt + rdma + min (best EDT of the repeats). B/vox: peak resident "
                 "memory during the skeleton stages (object included) over the grid's voxels. "
                 "load: 1-minute load average after the case (other work on the machine inflates "
                 "wall times; compare with SciPy in the same row).\n";
    return 0;
}

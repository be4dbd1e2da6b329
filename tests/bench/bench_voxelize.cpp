// k10-bench-voxelize [K10_DATA]: times readMesh and voxelizeMesh on the bunny (bunny00.off, 75k
// faces) at resolutions 128, 256 and 384, plus the open meshes, and prints ms and voxels/s.
// Each figure is the best of a few runs, so a busy machine disturbs it less.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "k10/cli/run_main.hpp"
#include "k10/preprocess/io/mesh_reader.hpp"
#include "k10/preprocess/voxel/mesh_voxelizer.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

using namespace k10;

int main(int argc, char** argv) {
    if (argc > 1 && std::string(argv[1]) == "--version") {
        std::printf("k10-bench-voxelize %s\n", k10::k10Version());
        return 0;
    }
    setupLogging("k10-bench-voxelize", true);
    std::string data = argc > 1 ? argv[1]
                                : (std::getenv("K10_DATA") ? std::getenv("K10_DATA")
                                                           : K10_SOURCE_DIR "/../shared/data");
    const std::string dir = data + "/meshes";
    if (!std::filesystem::exists(dir + "/bunny00.off")) {
        std::fprintf(stderr,
                     "k10-bench-voxelize: %s/bunny00.off not found (pass the data directory)\n",
                     dir.c_str());
        return 2;
    }
    std::printf("threads: %d\n", threadCount());
    struct Case {
        const char* file;
        int resolution;
    };
    const Case cases[] = {{"bunny00.off", 128},
                          {"bunny00.off", 256},
                          {"bunny00.off", 384},
                          {"mushroom.off", 105},
                          {"double-torus-3-holes.off", 128}};
    std::printf("%-26s %5s %16s %10s %12s %12s %14s\n", "mesh", "res", "grid", "inside", "read_ms",
                "voxelize_ms", "Mvoxels/s");
    for (const Case& c : cases) {
        const std::string path = dir + "/" + c.file;
        double readMs = 1e300, voxMs = 1e300;
        TriangleMesh mesh;
        BinaryVolume vol;
        for (int rep = 0; rep < 3; ++rep) {
            Timer t;
            mesh = readMesh(path);
            readMs = std::min(readMs, t.elapsedMs());
            t.reset();
            vol = voxelizeMesh(mesh, c.resolution, path);
            voxMs = std::min(voxMs, t.elapsedMs());
        }
        const auto& d = vol.grid.dims;
        char grid[64];
        std::snprintf(grid, sizeof grid, "%ldx%ldx%ld", long(d[0]), long(d[1]), long(d[2]));
        std::printf("%-26s %5d %16s %10zu %12.1f %12.1f %14.1f\n", c.file, c.resolution, grid,
                    vol.countInside(), readMs, voxMs,
                    double(vol.grid.voxelCount()) / (voxMs * 1e3));
    }
    return 0;
}

// Benchmark of the triangulated blend export: meshing a level (lattice sampling, marching
// tetrahedra, vertex refinement on the exact field) and writing it as obj, stl and ply-mesh.
//   k10-bench-mesh MODEL.k10 [--levels 0,5] [--repeats 5] [--step H]
// Prints, per level, the mesh size and the median / best of the repeats, in milliseconds.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "k10/model/model_reader.hpp"
#include "k10/preprocess/export/blend_mesh.hpp"
#include "k10/preprocess/export/surface_mesh_io.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

using namespace k10;

namespace {

struct Figures {
    std::vector<double> ms;
    double median() {
        std::sort(ms.begin(), ms.end());
        return ms[ms.size() / 2];
    }
    double best() { return *std::min_element(ms.begin(), ms.end()); }
};

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"k10-bench-mesh: triangulated blend export"};
    std::string modelPath, levelList = "0";
    int repeats = 5;
    double step = 0;
    app.add_option("MODEL", modelPath, "model file")->required();
    app.add_option("--levels", levelList, "comma-separated levels")->capture_default_str();
    app.add_option("--repeats", repeats, "runs per figure")->check(CLI::Range(1, 1000));
    app.add_option("--step", step, "lattice step (0 = the model's voxel size)");
    CLI11_PARSE(app, argc, argv);
    setupLogging("k10-bench-mesh", false, std::getenv("K10_VERBOSE") != nullptr);
    try {
        const Model m = readModel(modelPath);
        const std::string tmp =
            (std::filesystem::temp_directory_path() / "k10-bench-mesh.out").string();
        std::printf("%s: %d threads, step %s\n", modelPath.c_str(), threadCount(),
                    step > 0 ? std::to_string(step).c_str() : "voxel size");
        std::printf("%6s %8s %10s %10s | %9s %9s | %9s %9s %9s (ms, median; best)\n", "level",
                    "balls", "vertices", "triangles", "mesh", "best", "obj", "stl", "ply-mesh");
        std::stringstream levels(levelList);
        std::string item;
        while (std::getline(levels, item, ',')) {
            const int level = std::stoi(item);
            if (level < 0 || level >= m.levelCount())
                throw InputError("--levels", "no level " + item);
            BlendMeshOptions o;
            o.step = step;
            Figures mesh, obj, stl, ply;
            SurfaceMesh last;
            for (int r = 0; r < repeats; ++r) {
                Timer t;
                last = meshBlendLevel(m, level, o);
                mesh.ms.push_back(t.elapsedMs());
                t.reset();
                writeMeshObj(last, "bench", tmp);
                obj.ms.push_back(t.elapsedMs());
                t.reset();
                writeMeshStl(last, "bench", tmp);
                stl.ms.push_back(t.elapsedMs());
                t.reset();
                writeMeshPly(last, "bench", tmp);
                ply.ms.push_back(t.elapsedMs());
            }
            std::filesystem::remove(tmp);
            std::printf("%6d %8u %10zu %10zu | %9.0f %9.0f | %9.0f %9.0f %9.0f\n", level,
                        m.levels[size_t(level)].stats.primitives, last.vertices.size(),
                        last.triangles.size(), mesh.median(), mesh.best(), obj.median(),
                        stl.median(), ply.median());
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "k10-bench-mesh: %s\n", e.what());
        return 2;
    }
    return 0;
}

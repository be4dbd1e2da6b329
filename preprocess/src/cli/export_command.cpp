// k10-preprocess export: one level of a model as balls (CSV, PLY), a volume (NRRD: the blend or
// the union), a triangulated blend surface (OBJ, STL, PLY) or a POV-Ray scene.
#include <cmath>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/preprocess/export/blend_mesh.hpp"
#include "k10/preprocess/export/model_export.hpp"
#include "k10/preprocess/export/pov_export.hpp"
#include "k10/preprocess/export/surface_mesh_io.hpp"
#include "k10/util/atomic_file.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/timer.hpp"
#include "k10/view/view_parse.hpp"

namespace k10 {

void ExportCommand::add(CLI::App& app) {
    command = app.add_subcommand("export", "export one level of a model");
    command->add_option("MODEL", model, "model file")->required();
    command->add_option("--level", level, "level of detail")->capture_default_str();
    command
        ->add_option("--format", format,
                     "balls-csv | ply (balls) | nrrd | pov | pov-mask | obj | stl | ply-mesh "
                     "(triangulated blend surface)")
        ->required()
        ->check(CLI::IsMember(
            {"balls-csv", "ply", "nrrd", "pov", "pov-mask", "obj", "stl", "ply-mesh"}));
    command
        ->add_option("--surface", surface,
                     "nrrd: blend (f >= eps at voxel centres, as rendered) | union (of balls)")
        ->check(CLI::IsMember({"blend", "union"}))
        ->capture_default_str();
    command->add_option("--mesh-resolution", meshResolution,
                        "obj, stl, ply-mesh: lattice step in model units (default: the model's "
                        "voxel size)");
    command->add_option("--size", size, "image size WxH (pov, pov-mask)")->capture_default_str();
    command->add_option("--view", view,
                        "AZ,EL,DIST[,PANX,PANY[,ROLL]] as in k10-render (pov, pov-mask; default "
                        "30,20,fit)");
    command->add_option("--up", up, "x|y|z|-x|-y|-z as in k10-render (default: the model's)");
    command->add_option("-o,--output", output, "file to write")->required();
}

int ExportCommand::run() const {
    if (meshResolution && !(*meshResolution > 0 && std::isfinite(*meshResolution)))
        throw InputError("--mesh-resolution",
                         fmt::format("{} is not a positive length", *meshResolution));
    checkOutputPath(output, "-o");
    const Model m = readModel(model);
    if (level < 0 || level >= m.levelCount())
        throw InputError("--level", fmt::format("{} is out of range: {} has levels 0 to {}", level,
                                                model, m.levelCount() - 1));
    if (format == "balls-csv")
        exportBallsCsv(m, level, output);
    else if (format == "ply")
        exportBallsPly(m, level, output);
    else if (format == "nrrd" && surface == "union")
        exportUnionNrrd(m, level, output);
    else if (format == "nrrd")
        exportBlendNrrd(m, level, output);
    else if (format == "obj" || format == "stl" || format == "ply-mesh") {
        BlendMeshOptions options;
        options.step = meshResolution.value_or(0.0);
        Timer t;
        const SurfaceMesh mesh = meshBlendLevel(m, level, options);
        spdlog::info("level {}: {} vertices, {} triangles in {:.0f} ms", level,
                     mesh.vertices.size(), mesh.triangles.size(), t.elapsedMs());
        const std::string comment = fmt::format("K10 blend surface f = {:.9g} of level {} of {}",
                                                m.levelKernel(level).threshold, level, m.source);
        if (format == "obj")
            writeMeshObj(mesh, comment, output);
        else if (format == "stl")
            writeMeshStl(mesh, comment, output);
        else
            writeMeshPly(mesh, comment, output);
    } else if (format == "pov" || format == "pov-mask") {
        FrameSettings frame;
        parseSize(size, frame.width, frame.height);
        frame.view = resolveView(parseViewRequest(view, up), UpAxis(m.upAxis), m.grid.boundsMin(),
                                 m.grid.boundsMax(), frame.width, frame.height);
        frame.level = level;
        frame.mask = format == "pov-mask";
        writePovScene(m, level, frame, output);
    } else
        throw InputError("--format", "unknown format '" + format + "'");
    spdlog::info("wrote {} ({}, level {})", output, format, level);
    return 0;
}

} // namespace k10

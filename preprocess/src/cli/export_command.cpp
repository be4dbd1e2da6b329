// k10-preprocess export: one level of a model as balls (CSV, PLY), a volume (NRRD) or a POV-Ray
// scene.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/preprocess/export/model_export.hpp"
#include "k10/preprocess/export/pov_export.hpp"
#include "k10/util/input_error.hpp"
#include "k10/view/view_parse.hpp"

namespace k10 {

void ExportCommand::add(CLI::App& app) {
    command = app.add_subcommand("export", "export one level of a model");
    command->add_option("MODEL", model, "model file")->required();
    command->add_option("--level", level, "level of detail")->capture_default_str();
    command->add_option("--format", format, "balls-csv | ply | nrrd | pov | pov-mask")
        ->required()
        ->check(CLI::IsMember({"balls-csv", "ply", "nrrd", "pov", "pov-mask"}));
    command->add_option("--size", size, "image size WxH (pov, pov-mask)")->capture_default_str();
    command->add_option("--view", view, "AZ,EL,DIST as in k10-render (pov, pov-mask)")
        ->capture_default_str();
    command->add_option("-o,--output", output, "file to write")->required();
}

int ExportCommand::run() const {
    const Model m = readModel(model);
    if (level < 0 || level >= m.levelCount())
        throw InputError("--level", fmt::format("{} is out of range: {} has levels 0 to {}", level,
                                                model, m.levelCount() - 1));
    if (format == "balls-csv")
        exportBallsCsv(m, level, output);
    else if (format == "ply")
        exportBallsPly(m, level, output);
    else if (format == "nrrd")
        exportUnionNrrd(m, level, output);
    else if (format == "pov" || format == "pov-mask") {
        FrameSettings frame;
        parseSize(size, frame.width, frame.height);
        frame.view = parseView(view);
        frame.level = level;
        frame.mask = format == "pov-mask";
        writePovScene(m, level, frame, output);
    } else
        throw InputError("--format", "unknown format '" + format + "'");
    spdlog::info("wrote {} ({}, level {})", output, format, level);
    return 0;
}

} // namespace k10

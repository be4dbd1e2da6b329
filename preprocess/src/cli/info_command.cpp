// k10-preprocess info: a model file, its kernel and its levels' figures.
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/model/up_axis.hpp"
#include "k10/preprocess/pyramid/level_figures.hpp"

namespace k10 {

void InfoCommand::add(CLI::App& app) {
    command = app.add_subcommand("info", "describe a model file and its levels");
    command->add_option("MODEL", model, "model file")->required();
    command->add_flag("--json", json, "print one JSON object");
}

int InfoCommand::run() const {
    const std::string& path = model;
    const Model m = readModel(path);
    const auto& g = m.grid;
    nlohmann::json info = {
        {"path", path},
        {"source", m.source},
        {"content_hash", m.contentHash},
        {"created_by", m.createdBy},
        {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
        {"spacing", {g.spacing[0], g.spacing[1], g.spacing[2]}},
        {"origin", {g.origin[0], g.origin[1], g.origin[2]}},
        {"voxels_inside", m.voxelsInside},
        {"up", upAxisName(UpAxis(m.upAxis))},
        {"topology", {{"b0", m.topology.b0}, {"b1", m.topology.b1}, {"b2", m.topology.b2}}},
        {"kernel",
         {{"type", "blob"},
          {"radius_factor", m.kernel.radiusFactor},
          {"threshold", m.kernel.threshold},
          {"fitted", m.kernel.fitted}}},
        {"balls", m.balls.size()},
        {"levels", levelFigures(m)}};
    if (json) {
        std::cout << info.dump(2) << "\n";
        return 0;
    }
    // Text for people: six significant digits (the JSON keeps every digit).
    std::cout << fmt::format("{}\n  source {}\n  hash {}\n  grid {}x{}x{}, spacing {:.6g} {:.6g} "
                             "{:.6g}, {} up\n"
                             "  object: {} voxels, b0={} b1={} b2={}\n"
                             "  kernel: blob, k={:.6g} eps={:.6g}{}\n  {} balls, {} level(s)\n",
                             path, m.source, m.contentHash, g.dims[0], g.dims[1], g.dims[2],
                             g.spacing[0], g.spacing[1], g.spacing[2], upAxisName(UpAxis(m.upAxis)),
                             m.voxelsInside, m.topology.b0, m.topology.b1, m.topology.b2,
                             m.kernel.radiusFactor, m.kernel.threshold,
                             m.kernel.fitted ? " (fitted)" : "", m.balls.size(), m.levelCount());
    for (int l = 0; l < m.levelCount(); ++l) {
        const LevelStats& s = m.levels[size_t(l)].stats;
        std::cout << fmt::format("  level {:3d}: {:7d} primitives", l, s.primitives);
        if (!m.levels[size_t(l)].kernel.empty())
            std::cout << fmt::format("  k={:.4g} eps={:.4g}", m.levelKernel(l).radiusFactor,
                                     m.levelKernel(l).threshold);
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

} // namespace k10

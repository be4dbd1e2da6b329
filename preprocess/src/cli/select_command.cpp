// k10-preprocess select: the coarsest level that meets an error bound.
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/preprocess/pyramid/level_select.hpp"

namespace k10 {

void SelectCommand::add(CLI::App& app) {
    command = app.add_subcommand("select", "print the coarsest level that meets a bound");
    command->add_option("MODEL", model, "model file")->required();
    command->add_option("--min-iou", minIou, "the level's IoU must be at least X (0..1)");
    command->add_option("--max-hausdorff-rel", maxHausdorffRel,
                        "the level's Hausdorff distance over the diagonal at most Y (0..1)");
    command->add_flag("--json", json, "print the level and its figures as one JSON object");
}

int SelectCommand::run() const {
    const Model m = readModel(model);
    const int level = selectLevel(m, minIou, maxHausdorffRel);
    if (level < 0) {
        std::cerr << "k10-preprocess: " << model
                  << ": no level meets the bound (see k10-preprocess info)\n";
        return 2;
    }
    const LevelStats& st = m.levels[size_t(level)].stats;
    if (json) {
        const nlohmann::json j = {{"level", level},
                                  {"primitives", st.primitives},
                                  {"iou", st.iou},
                                  {"coverage", st.coverage},
                                  {"hausdorff_vox", st.hausdorffVox},
                                  {"hausdorff_rel", st.hausdorffRel},
                                  {"b0", st.b0},
                                  {"b1", st.b1}};
        std::cout << j.dump() << "\n";
        return 0;
    }
    std::cout << fmt::format("level {} of {}: {} primitives, iou {:.4f}, hausdorff {:.2f} voxels "
                             "({:.4f} of the diagonal)\n",
                             level, m.levelCount() - 1, st.primitives, st.iou, st.hausdorffVox,
                             st.hausdorffRel);
    return 0;
}

} // namespace k10

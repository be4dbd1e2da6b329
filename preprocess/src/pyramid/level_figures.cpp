#include "k10/preprocess/pyramid/level_figures.hpp"

namespace k10 {

nlohmann::json levelFigures(const Model& model) {
    nlohmann::json levels = nlohmann::json::array();
    for (int l = 0; l < model.levelCount(); ++l) {
        const LevelStats& s = model.levels[size_t(l)].stats;
        nlohmann::json entry = {{"level", l}, {"primitives", s.primitives}};
        if (!model.levels[size_t(l)].kernel.empty()) {
            const BlendKernel k = model.levelKernel(l);
            entry.update({{"k", k.radiusFactor}, {"eps", k.threshold}});
        }
        if (s.measured)
            entry.update({{"coverage", s.coverage},
                          {"iou", s.iou},
                          {"hausdorff_vox", s.hausdorffVox},
                          {"hausdorff_rel", s.hausdorffRel},
                          {"b0", s.b0},
                          {"b1", s.b1},
                          {"iou_before_relax", s.iouBeforeRelax}});
        if (s.surfaceMeasured)
            entry.update(
                {{"ndev_mean", s.ndevMean}, {"ndev_p95", s.ndevP95}, {"area_ratio", s.areaRatio}});
        levels.push_back(entry);
    }
    return levels;
}

} // namespace k10

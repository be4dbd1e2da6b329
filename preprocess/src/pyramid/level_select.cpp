#include "k10/preprocess/pyramid/level_select.hpp"

#include "k10/util/input_error.hpp"

namespace k10 {

int selectLevel(const Model& model, std::optional<double> minIou,
                std::optional<double> maxHausdorffRel) {
    if (!minIou && !maxHausdorffRel)
        throw InputError("select", "give --min-iou or --max-hausdorff-rel");
    if (minIou && !(*minIou >= 0 && *minIou <= 1))
        throw InputError("--min-iou", "must lie in [0, 1]");
    if (maxHausdorffRel && !(*maxHausdorffRel >= 0 && *maxHausdorffRel <= 1))
        throw InputError("--max-hausdorff-rel", "must lie in [0, 1]");
    for (int l = model.levelCount() - 1; l >= 0; --l) {
        const LevelStats& s = model.levels[size_t(l)].stats;
        if (!s.measured)
            continue;
        if (minIou && s.iou < *minIou)
            continue;
        if (maxHausdorffRel && s.hausdorffRel > *maxHausdorffRel)
            continue;
        return l;
    }
    return -1;
}

} // namespace k10

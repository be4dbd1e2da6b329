#pragma once
// Quantitative level-of-detail control (the paper's future work): the coarsest level whose
// measured error meets the user's bound.
#include <optional>

#include "k10/model/model.hpp"

namespace k10 {

// Coarsest level with iou >= minIou and hausdorff_rel <= maxHausdorffRel (each bound optional,
// at least one required); -1 when no level meets them. Throws InputError for bounds outside
// [0, 1] or when neither bound is given.
int selectLevel(const Model& model, std::optional<double> minIou,
                std::optional<double> maxHausdorffRel);

} // namespace k10

#pragma once
// The `levels` array of the report and of `info --json`: each level's primitives and, once
// measured, its error figures (DESIGN.md field names). The plot reads the same array.
#include <nlohmann/json.hpp>

#include "k10/model/model.hpp"

namespace k10 {

nlohmann::json levelFigures(const Model& model);

} // namespace k10

#pragma once
// `k10-preprocess plot`: IoU and Hausdorff distance against the number of primitives, before and
// after relaxation, drawn by python3-matplotlib (a subprocess fed the figures as JSON).
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

// The figures of every level as a JSON object (also what the plot script reads).
std::string levelFiguresJson(const Model& model);

// Writes the plot to `out` (.png or .svg, atomically). Throws InputError for another extension
// and std::runtime_error when python3/matplotlib fails.
void plotErrors(const Model& model, const std::string& out);

} // namespace k10

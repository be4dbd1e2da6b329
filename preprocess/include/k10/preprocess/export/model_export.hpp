#pragma once
// Exports of one level of a model: its balls as CSV or as a PLY point cloud with radii, and the
// union of its balls revoxelized on the input grid as NRRD. All written atomically.
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

void exportBallsCsv(const Model& model, int level, const std::string& path);
void exportBallsPly(const Model& model, int level, const std::string& path);
void exportUnionNrrd(const Model& model, int level, const std::string& path);

} // namespace k10

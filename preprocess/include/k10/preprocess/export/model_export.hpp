#pragma once
// Exports of one level of a model: its balls as CSV or as a PLY point cloud with radii, and its
// surface revoxelized on the input grid as NRRD (the blend f >= eps at the voxel centres, as
// K10 renders it, or the union of its balls). All written atomically.
#include <string>

#include "k10/model/model.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

void exportBallsCsv(const Model& model, int level, const std::string& path);
void exportBallsPly(const Model& model, int level, const std::string& path);
void exportUnionNrrd(const Model& model, int level, const std::string& path);
void exportBlendNrrd(const Model& model, int level, const std::string& path);

// The blend f >= eps of a level at the voxel centres of the model's grid (threaded over slices;
// the same bits on any thread count).
BinaryVolume revoxelizeBlend(const Model& model, int level);

} // namespace k10

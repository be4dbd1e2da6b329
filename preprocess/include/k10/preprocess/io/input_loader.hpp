#pragma once
// Turns the INPUT of `k10-preprocess build` (a volume file, a mesh file or synth:NAME) into the
// binary object, and rejects objects the pipeline cannot use (empty, or filling the grid).
#include <string>

#include "k10/preprocess/io/volume_reader.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

struct InputOptions {
    int resolution = 128; // meshes and synth: voxels along the longest side
    VolumeSelection selection;
    RawVolumeSpec raw;
};

struct LoadedInput {
    BinaryVolume object;
    std::string kind; // "volume", "mesh" or "synth"
    double loadMs = 0, voxelizeMs = 0;
};

LoadedInput loadInput(const std::string& input, const InputOptions& options);

} // namespace k10

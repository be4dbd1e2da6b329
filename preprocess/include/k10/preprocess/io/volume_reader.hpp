#pragma once
// Reads a segmented medical volume (NRRD, NIfTI-1, INRIMAGE-4, MetaImage or headerless raw) and
// selects the object in it, giving a BinaryVolume with the file's grid, spacing and origin.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

// Which voxels are the object. label: value == label; threshold: value >= threshold;
// neither: value != 0. Giving both is an input error.
struct VolumeSelection {
    std::optional<double> label;
    std::optional<double> threshold;
};

// Layout of a headerless .raw file, which carries no description of its own.
struct RawVolumeSpec {
    std::optional<std::array<int64_t, 3>> dims;
    std::string
        type; // "uint8" | "int8" | "uint16" | "int16" | "uint32" | "int32" | "float32" | "float64"
    std::optional<std::array<double, 3>> spacing;
    bool bigEndian = false;
};

// True when the extension names a volume format: .nrrd .nhdr .nii .nii.gz .inr .inr.gz .mha .mhd
// .raw (case-insensitive).
bool isVolumePath(const std::string& path);

// Reads the volume and applies the selection. Throws k10::InputError ("<path>: <problem>") on every
// problem with the file: unknown extension, missing file, malformed header, unsupported type,
// truncated data or data of the wrong size, bad dimensions or spacing.
BinaryVolume readVolume(const std::string& path, const VolumeSelection& select,
                        const RawVolumeSpec& raw = {});

} // namespace k10

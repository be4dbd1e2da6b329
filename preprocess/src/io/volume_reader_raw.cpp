// Headerless raw volumes: the layout comes from the command line (--dims, --type, --spacing).
#include "volume_reader_detail.hpp"

namespace k10::volume_detail {

BinaryVolume readRaw(const std::string& path, const VolumeSelection& select,
                     const RawVolumeSpec& spec) {
    if (!spec.dims || spec.type.empty())
        throw InputError(path, "a headerless .raw volume needs --dims X,Y,Z and --type "
                               "uint8|int8|uint16|int16|uint32|int32|float32|float64");
    SampleLayout layout;
    const std::string t = toLower(spec.type);
    if (t == "uint8" || t == "uchar")
        layout.type = SampleType::UInt8;
    else if (t == "int8")
        layout.type = SampleType::Int8;
    else if (t == "uint16")
        layout.type = SampleType::UInt16;
    else if (t == "int16")
        layout.type = SampleType::Int16;
    else if (t == "uint32")
        layout.type = SampleType::UInt32;
    else if (t == "int32")
        layout.type = SampleType::Int32;
    else if (t == "float32" || t == "float")
        layout.type = SampleType::Float32;
    else if (t == "float64" || t == "double")
        layout.type = SampleType::Float64;
    else
        throw InputError(path, "unsupported voxel type '" + spec.type + "' for raw data");
    layout.grid.dims = *spec.dims;
    if (spec.spacing)
        layout.grid.spacing = *spec.spacing;
    layout.bigEndian = spec.bigEndian;
    validateGeometry(path, layout.grid);
    auto src = openFileSource(path, 0);
    return decodeSamples(path, "", layout, *src, select, true);
}

} // namespace k10::volume_detail

// Entry point of the volume readers: picks the format from the extension, checks the file and the
// selection, then hands over to the format's reader.
#include "k10/preprocess/io/volume_reader.hpp"

#include <filesystem>
#include <spdlog/spdlog.h>

#include "k10/util/timer.hpp"
#include "volume_reader_detail.hpp"

namespace k10 {

namespace {

enum class VolumeFormat { None, Nrrd, Nifti, Inr, Meta, Raw };

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

VolumeFormat formatOf(const std::string& path) {
    const std::string p = volume_detail::toLower(path);
    if (endsWith(p, ".nrrd") || endsWith(p, ".nhdr"))
        return VolumeFormat::Nrrd;
    if (endsWith(p, ".nii") || endsWith(p, ".nii.gz"))
        return VolumeFormat::Nifti;
    if (endsWith(p, ".inr") || endsWith(p, ".inr.gz"))
        return VolumeFormat::Inr;
    if (endsWith(p, ".mha") || endsWith(p, ".mhd"))
        return VolumeFormat::Meta;
    if (endsWith(p, ".raw"))
        return VolumeFormat::Raw;
    return VolumeFormat::None;
}

} // namespace

bool isVolumePath(const std::string& path) {
    return formatOf(path) != VolumeFormat::None;
}

BinaryVolume readVolume(const std::string& path, const VolumeSelection& select,
                        const RawVolumeSpec& raw) {
    using namespace volume_detail;
    const VolumeFormat format = formatOf(path);
    if (format == VolumeFormat::None)
        throw InputError(path, "unknown volume format (expected .nrrd, .nhdr, .nii, .nii.gz, "
                               ".inr, .inr.gz, .mha, .mhd or .raw)");
    if (select.label && select.threshold)
        throw InputError(path, "give either a label or a threshold, not both");
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
        throw InputError(path, "no such file");
    if (!std::filesystem::is_regular_file(status))
        throw InputError(path, "not a regular file");

    Timer timer;
    BinaryVolume vol;
    switch (format) {
    case VolumeFormat::Nrrd:
        vol = readNrrd(path, select);
        break;
    case VolumeFormat::Nifti:
        vol = readNifti(path, select);
        break;
    case VolumeFormat::Inr:
        vol = readInr(path, select);
        break;
    case VolumeFormat::Meta:
        vol = readMetaImage(path, select);
        break;
    case VolumeFormat::Raw:
        vol = readRaw(path, select, raw);
        break;
    case VolumeFormat::None:
        break;
    }
    const auto& g = vol.grid;
    spdlog::debug("read {}: {}x{}x{} voxels, spacing {},{},{}, origin {},{},{} in {:.1f} ms", path,
                  g.dims[0], g.dims[1], g.dims[2], g.spacing[0], g.spacing[1], g.spacing[2],
                  g.origin[0], g.origin[1], g.origin[2], timer.elapsedMs());
    return vol;
}

} // namespace k10

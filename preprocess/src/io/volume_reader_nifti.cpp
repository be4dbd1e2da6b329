// NIfTI-1 (.nii, .nii.gz): the header is read by Debian's libniftiio (it knows Analyze quirks and
// swaps a foreign-endian header); the samples go through the shared decoding loop so that
// truncation and size mismatches are reported like in every other format.
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>
#include <nifti1_io.h>

#include "volume_reader_detail.hpp"

namespace k10::volume_detail {

namespace {

struct NiftiFree {
    void operator()(nifti_image* nim) const { nifti_image_free(nim); }
};

SampleType niftiType(const std::string& path, int datatype) {
    switch (datatype) {
    case DT_UINT8:
        return SampleType::UInt8;
    case DT_INT8:
        return SampleType::Int8;
    case DT_UINT16:
        return SampleType::UInt16;
    case DT_INT16:
        return SampleType::Int16;
    case DT_UINT32:
        return SampleType::UInt32;
    case DT_INT32:
        return SampleType::Int32;
    case DT_UINT64:
        return SampleType::UInt64;
    case DT_INT64:
        return SampleType::Int64;
    case DT_FLOAT32:
        return SampleType::Float32;
    case DT_FLOAT64:
        return SampleType::Float64;
    default:
        throw InputError(path,
                         std::string("unsupported voxel type ") + nifti_datatype_string(datatype));
    }
}

// The fields we check before handing the file to the library: it prints to stderr on some bad
// headers whatever its debug level, and silently turns a zero or NaN pixdim into 1.
struct RawNiftiFields {
    int16_t ndim = 0;
    std::array<float, 3> pixdim{};
};

RawNiftiFields checkRawHeader(const std::string& path) {
    constexpr size_t headerBytes = 348;
    auto src = openGzipSource(path, 0);
    std::array<uint8_t, headerBytes> h{};
    if (src->read(h.data(), headerBytes) < headerBytes)
        throw InputError(path, "malformed header: shorter than the 348-byte NIfTI-1 header");
    int32_t sizeofHdr;
    std::memcpy(&sizeofHdr, h.data(), 4);
    bool swap = false;
    if (sizeofHdr != int32_t(headerBytes)) {
        swap = true;
        if (int32_t(__builtin_bswap32(uint32_t(sizeofHdr))) != int32_t(headerBytes))
            throw InputError(path, "malformed header: sizeof_hdr is not 348 (not NIfTI-1)");
    }
    if (std::memcmp(h.data() + 344, "n+1\0", 4) != 0 &&
        std::memcmp(h.data() + 344, "ni1\0", 4) != 0)
        throw InputError(path, "malformed header: no NIfTI-1 magic (n+1 / ni1)");
    RawNiftiFields f;
    uint16_t nd;
    std::memcpy(&nd, h.data() + 40, 2);
    f.ndim = int16_t(swap ? __builtin_bswap16(nd) : nd);
    if (f.ndim < 1 || f.ndim > 7)
        throw InputError(path, "malformed header: dim[0] = " + std::to_string(f.ndim));
    uint16_t dt;
    std::memcpy(&dt, h.data() + 70, 2);
    niftiType(path, int16_t(swap ? __builtin_bswap16(dt) : dt)); // throws when unsupported
    for (int a = 0; a < 3; ++a) {
        uint32_t u;
        std::memcpy(&u, h.data() + 80 + 4 * a, 4);
        f.pixdim[size_t(a)] = std::bit_cast<float>(swap ? __builtin_bswap32(u) : u);
    }
    return f;
}

} // namespace

BinaryVolume readNifti(const std::string& path, const VolumeSelection& select) {
    const RawNiftiFields raw = checkRawHeader(path);
    // The library prints its own diagnostics at level >= 1; ours are the InputErrors below.
    nifti_set_debug_level(0);
    std::unique_ptr<nifti_image, NiftiFree> nim(nifti_image_read(path.c_str(), 0));
    if (!nim)
        throw InputError(path, "malformed header: not a readable NIfTI-1 file");
    const int ndim = nim->dim[0];
    for (int a = 4; a <= ndim; ++a)
        if (nim->dim[a] != 1)
            throw InputError(path, "unsupported: " + std::to_string(ndim) +
                                       "-dimensional image (time series or multi-component)");
    SampleLayout layout;
    layout.type = niftiType(path, nim->datatype);
    for (int a = 0; a < 3; ++a) {
        layout.grid.dims[a] = a < ndim ? nim->dim[a + 1] : 1;
        layout.grid.spacing[a] = a < ndim ? double(raw.pixdim[size_t(a)]) : 1.0;
    }
    if (nim->qform_code > 0) {
        layout.grid.origin = {nim->qoffset_x, nim->qoffset_y, nim->qoffset_z};
    } else if (nim->sform_code > 0) {
        layout.grid.origin = {nim->sto_xyz.m[0][3], nim->sto_xyz.m[1][3], nim->sto_xyz.m[2][3]};
    }
    // scl_slope == 0 means "no scaling" in the NIfTI-1 standard.
    if (std::isfinite(nim->scl_slope) && nim->scl_slope != 0.0f && std::isfinite(nim->scl_inter)) {
        layout.slope = nim->scl_slope;
        layout.inter = nim->scl_inter;
    }
    // The library names the data's byte order relative to this CPU's (nifti_short_order()).
    const bool foreign = nim->byteorder != nifti_short_order();
    layout.bigEndian = foreign != (std::endian::native == std::endian::big);
    validateGeometry(path, layout.grid);

    const std::string dataPath = nim->iname ? nim->iname : path;
    const std::string dataNote = dataPath == path ? "" : "data file " + dataPath + ": ";
    const uint64_t offset = nim->iname_offset > 0 ? uint64_t(nim->iname_offset) : 0;
    // Errors in a detached data file still lead with the header the user named.
    const std::string shown = dataPath == path ? std::string() : path + ": data file " + dataPath;
    std::unique_ptr<ByteSource> src;
    if (nifti_is_gzfile(dataPath.c_str())) {
        src = openGzipSource(dataPath, 0, shown);
        src->skip(offset);
    } else {
        src = openFileSource(dataPath, offset, shown);
    }
    return decodeSamples(path, dataNote, layout, *src, select, true);
}

} // namespace k10::volume_detail

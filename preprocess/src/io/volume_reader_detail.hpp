#pragma once
// Shared machinery of the volume readers: the sample layout a header describes, byte sources
// (plain file, gzip, zlib), one decoding loop that turns samples into inside bytes, and strict
// header-text helpers. Format readers only parse headers and pick a source.
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "k10/preprocess/io/volume_reader.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"
#include "k10/util/input_error.hpp"

namespace k10::volume_detail {

enum class SampleType {
    UInt8,
    Int8,
    UInt16,
    Int16,
    UInt32,
    Int32,
    UInt64,
    Int64,
    Float32,
    Float64
};

size_t sampleSize(SampleType t);
const char* sampleTypeName(SampleType t);

// What a header says about the samples: grid, type, byte order and an optional linear rescale
// (value = raw * slope + inter, NIfTI's scl_slope / scl_inter).
struct SampleLayout {
    GridGeometry grid;
    SampleType type = SampleType::UInt8;
    bool bigEndian = false;
    double slope = 1.0;
    double inter = 0.0;

    size_t dataBytes() const { return grid.voxelCount() * sampleSize(type); }
};

// Rejects zero/negative dimensions, grids above 2^34 voxels, and NaN/zero/negative spacing, before
// anything is allocated. Throws InputError(path, ...).
void validateGeometry(const std::string& path, const GridGeometry& grid);

// A forward-only stream of data bytes. read() returns fewer bytes than asked only at the end of
// the data (a truncated compressed stream counts as its end); corrupt data throws InputError.
class ByteSource {
  public:
    virtual ~ByteSource() = default;
    virtual size_t read(void* dst, size_t n) = 0;
    // Bytes left when the source knows it (plain files), to refuse truncated files up front.
    virtual std::optional<uint64_t> remaining() const { return std::nullopt; }
    // True when a compressed stream stopped before its proper end (cut-off trailer included).
    virtual bool cutShort() const { return false; }
    void skip(uint64_t n);
};

// Plain file from byte offset onwards. Errors name `shownAs` (default: the path), so that a
// detached data file's problems still start with the header the user gave.
std::unique_ptr<ByteSource> openFileSource(const std::string& path, uint64_t offset,
                                           const std::string& shownAs = "");
// gzip stream starting at byte offset of the file (zlib reads a non-gzip file through as is).
std::unique_ptr<ByteSource> openGzipSource(const std::string& path, uint64_t offset,
                                           const std::string& shownAs = "");
// zlib or gzip stream held in memory (MetaImage CompressedData).
std::unique_ptr<ByteSource> makeInflateSource(const std::string& name, std::vector<uint8_t> bytes);

uint64_t fileSize(const std::string& path);
// Whole file or its first maxBytes bytes.
std::string readFilePrefix(const std::string& path, size_t maxBytes);

// Reads layout.dataBytes() from src and applies the selection. name prefixes error messages
// (the input path); dataNote says where the data lives when it is another file. When exactEnd,
// data left over after the voxels is a header/data size mismatch.
BinaryVolume decodeSamples(const std::string& name, const std::string& dataNote,
                           const SampleLayout& layout, ByteSource& src,
                           const VolumeSelection& select, bool exactEnd);

// Header text helpers; every failure is InputError(path, "malformed header: ...").
std::string_view trim(std::string_view s);
std::string toLower(std::string_view s);
std::vector<std::string> splitWords(std::string_view s, std::string_view separators = " \t");
int64_t parseInt(const std::string& path, std::string_view field, std::string_view text);
double parseReal(const std::string& path, std::string_view field, std::string_view text);
std::vector<double> parseReals(const std::string& path, std::string_view field,
                               std::string_view text);
std::vector<int64_t> parseInts(const std::string& path, std::string_view field,
                               std::string_view text);
// Directory part of path with a trailing '/', or "" (for data files named relative to a header).
std::string directoryOf(const std::string& path);
std::string resolveRelative(const std::string& headerPath, const std::string& dataFile);

BinaryVolume readNrrd(const std::string& path, const VolumeSelection& select);
BinaryVolume readNifti(const std::string& path, const VolumeSelection& select);
BinaryVolume readInr(const std::string& path, const VolumeSelection& select);
BinaryVolume readMetaImage(const std::string& path, const VolumeSelection& select);
BinaryVolume readRaw(const std::string& path, const VolumeSelection& select,
                     const RawVolumeSpec& spec);

} // namespace k10::volume_detail

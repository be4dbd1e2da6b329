// INRIMAGE-4 (.inr, .inr.gz): a text header of 256-byte blocks, "#INRIMAGE-4#{" ... "##}\n",
// then the samples. Read through zlib, which passes an uncompressed file through as is.
#include <cstring>
#include <map>

#include "volume_reader_detail.hpp"

namespace k10::volume_detail {

namespace {

constexpr size_t blockSize = 256;
constexpr size_t maxHeaderBlocks = 64; // headers beyond 16 KiB are corrupt, not long

SampleType inrType(const std::string& path, const std::string& type, int64_t bits) {
    const std::string t = toLower(type);
    if (t == "unsigned fixed") {
        if (bits == 8)
            return SampleType::UInt8;
        if (bits == 16)
            return SampleType::UInt16;
        if (bits == 32)
            return SampleType::UInt32;
        if (bits == 64)
            return SampleType::UInt64;
    } else if (t == "signed fixed") {
        if (bits == 8)
            return SampleType::Int8;
        if (bits == 16)
            return SampleType::Int16;
        if (bits == 32)
            return SampleType::Int32;
        if (bits == 64)
            return SampleType::Int64;
    } else if (t == "float") {
        if (bits == 32)
            return SampleType::Float32;
        if (bits == 64)
            return SampleType::Float64;
    }
    throw InputError(path, "unsupported voxel type TYPE=" + type +
                               " PIXSIZE=" + std::to_string(bits) + " bits");
}

} // namespace

BinaryVolume readInr(const std::string& path, const VolumeSelection& select) {
    auto src = openGzipSource(path, 0);
    std::string header;
    size_t end = std::string::npos;
    while (end == std::string::npos) {
        if (header.size() >= maxHeaderBlocks * blockSize)
            throw InputError(path, "malformed header: no '##}' end marker");
        std::string block(blockSize, '\0');
        size_t got = src->read(block.data(), blockSize);
        header.append(block.data(), got);
        if (header.size() < 13 || header.compare(0, 13, "#INRIMAGE-4#{") != 0)
            throw InputError(path, "malformed header: not an INRIMAGE-4 file");
        end = header.find("##}");
        if (end == std::string::npos && got < blockSize)
            throw InputError(path, "malformed header: file ends inside the header");
    }

    std::map<std::string, std::string> fields;
    size_t lineStart = header.find('\n') + 1;
    while (lineStart < end) {
        size_t lineEnd = header.find('\n', lineStart);
        if (lineEnd == std::string::npos || lineEnd > end)
            lineEnd = end;
        std::string_view line =
            trim(std::string_view(header).substr(lineStart, lineEnd - lineStart));
        lineStart = lineEnd + 1;
        if (line.empty() || line[0] == '#')
            continue;
        size_t eq = line.find('=');
        if (eq == std::string_view::npos)
            throw InputError(path, "malformed header: line '" + std::string(line) + "' has no '='");
        fields[std::string(trim(line.substr(0, eq)))] = std::string(trim(line.substr(eq + 1)));
    }
    auto field = [&](const char* key) -> const std::string* {
        auto it = fields.find(key);
        return it == fields.end() ? nullptr : &it->second;
    };
    auto required = [&](const char* key) -> const std::string& {
        const std::string* v = field(key);
        if (!v)
            throw InputError(path, std::string("malformed header: missing ") + key);
        return *v;
    };

    SampleLayout layout;
    layout.grid.dims = {parseInt(path, "XDIM", required("XDIM")),
                        parseInt(path, "YDIM", required("YDIM")),
                        parseInt(path, "ZDIM", required("ZDIM"))};
    if (const std::string* v = field("VDIM"); v && parseInt(path, "VDIM", *v) != 1)
        throw InputError(path, "unsupported: multi-component voxels (VDIM=" + *v + ")");
    // PIXSIZE reads "8 bits"; the unit word is optional in some writers.
    const auto pixWords = splitWords(required("PIXSIZE"));
    if (pixWords.empty() || (pixWords.size() > 1 && toLower(pixWords[1]) != "bits"))
        throw InputError(path, "malformed header: PIXSIZE '" + required("PIXSIZE") + "'");
    layout.type = inrType(path, required("TYPE"), parseInt(path, "PIXSIZE", pixWords[0]));
    const char* spacingKeys[3] = {"VX", "VY", "VZ"};
    const char* originKeys[3] = {"TX", "TY", "TZ"};
    for (int a = 0; a < 3; ++a) {
        if (const std::string* v = field(spacingKeys[a]))
            layout.grid.spacing[a] = parseReal(path, spacingKeys[a], *v);
        if (const std::string* v = field(originKeys[a]))
            layout.grid.origin[a] = parseReal(path, originKeys[a], *v);
    }
    if (const std::string* v = field("CPU")) {
        const std::string cpu = toLower(*v);
        if (cpu == "decm" || cpu == "alpha" || cpu == "pc")
            layout.bigEndian = false;
        else if (cpu == "sun" || cpu == "sgi")
            layout.bigEndian = true;
        else
            throw InputError(path, "malformed header: unknown CPU '" + *v + "'");
    }
    validateGeometry(path, layout.grid);

    // The header occupies whole 256-byte blocks, the last one ending with "##}\n".
    const size_t headerBytes = (end + 4 + blockSize - 1) / blockSize * blockSize;
    if (headerBytes > header.size()) {
        const size_t more = headerBytes - header.size();
        std::string rest(more, '\0');
        if (src->read(rest.data(), more) < more)
            throw InputError(path, "truncated data: file ends inside the header");
    }
    return decodeSamples(path, "", layout, *src, select, true);
}

} // namespace k10::volume_detail

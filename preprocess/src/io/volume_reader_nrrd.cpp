// NRRD (.nrrd with attached data, .nhdr with a detached data file): "NRRD000X" magic, "field:
// value" lines up to a blank line, then raw or gzip-compressed samples.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <spdlog/spdlog.h>

#include "volume_reader_detail.hpp"

namespace k10::volume_detail {

namespace {

constexpr size_t maxHeaderBytes = size_t(1) << 20;

SampleType nrrdType(const std::string& path, const std::string& text) {
    // Teem's spellings of each type, collapsed to one table.
    static const std::map<std::string, SampleType> names = {
        {"signed char", SampleType::Int8},
        {"int8", SampleType::Int8},
        {"int8_t", SampleType::Int8},
        {"uchar", SampleType::UInt8},
        {"unsigned char", SampleType::UInt8},
        {"uint8", SampleType::UInt8},
        {"uint8_t", SampleType::UInt8},
        {"short", SampleType::Int16},
        {"short int", SampleType::Int16},
        {"signed short", SampleType::Int16},
        {"signed short int", SampleType::Int16},
        {"int16", SampleType::Int16},
        {"int16_t", SampleType::Int16},
        {"ushort", SampleType::UInt16},
        {"unsigned short", SampleType::UInt16},
        {"unsigned short int", SampleType::UInt16},
        {"uint16", SampleType::UInt16},
        {"uint16_t", SampleType::UInt16},
        {"int", SampleType::Int32},
        {"signed int", SampleType::Int32},
        {"int32", SampleType::Int32},
        {"int32_t", SampleType::Int32},
        {"uint", SampleType::UInt32},
        {"unsigned int", SampleType::UInt32},
        {"uint32", SampleType::UInt32},
        {"uint32_t", SampleType::UInt32},
        {"longlong", SampleType::Int64},
        {"long long", SampleType::Int64},
        {"long long int", SampleType::Int64},
        {"signed long long", SampleType::Int64},
        {"signed long long int", SampleType::Int64},
        {"int64", SampleType::Int64},
        {"int64_t", SampleType::Int64},
        {"ulonglong", SampleType::UInt64},
        {"unsigned long long", SampleType::UInt64},
        {"unsigned long long int", SampleType::UInt64},
        {"uint64", SampleType::UInt64},
        {"uint64_t", SampleType::UInt64},
        {"float", SampleType::Float32},
        {"double", SampleType::Float64}};
    auto it = names.find(toLower(text));
    if (it == names.end())
        throw InputError(path, "unsupported voxel type '" + text + "'");
    return it->second;
}

// "(x,y,z)" -> numbers; "none" -> empty.
std::vector<double> parseVector(const std::string& path, std::string_view field,
                                std::string_view text) {
    std::string_view t = trim(text);
    if (toLower(t) == "none")
        return {};
    if (t.size() < 2 || t.front() != '(' || t.back() != ')')
        throw InputError(path, "malformed header: " + std::string(field) + " vector '" +
                                   std::string(t) + "' is not (x,y,z)");
    return parseReals(path, field, t.substr(1, t.size() - 2));
}

// The per-axis vectors of "space directions": "(1,0,0) (0,1,0) none ...".
std::vector<std::vector<double>> parseDirections(const std::string& path, std::string_view text) {
    std::vector<std::vector<double>> dirs;
    size_t i = 0;
    while (i < text.size()) {
        while (i < text.size() && (text[i] == ' ' || text[i] == '\t'))
            ++i;
        if (i >= text.size())
            break;
        size_t j = text[i] == '(' ? text.find(')', i) : text.find_first_of(" \t", i);
        if (j == std::string_view::npos)
            j = text.size() - 1;
        else if (text[i] != '(')
            --j;
        dirs.push_back(parseVector(path, "space directions", text.substr(i, j - i + 1)));
        i = j + 1;
    }
    return dirs;
}

uint64_t offsetAfterLines(const std::string& path, uint64_t offset, int64_t lines) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(offset));
    std::string line;
    for (int64_t n = 0; n < lines; ++n)
        if (!std::getline(in, line))
            throw InputError(path, "truncated data: line skip past the end");
    return uint64_t(in.tellg());
}

} // namespace

BinaryVolume readNrrd(const std::string& path, const VolumeSelection& select) {
    const uint64_t size = fileSize(path);
    const std::string text = readFilePrefix(path, maxHeaderBytes);
    if (text.size() < 8 || text.compare(0, 7, "NRRD000") != 0)
        throw InputError(path, "malformed header: not a NRRD file (no NRRD000X magic)");

    std::map<std::string, std::string> fields;
    uint64_t dataOffset = 0;
    bool headerEnded = false;
    size_t start = text.find('\n');
    start = start == std::string::npos ? text.size() : start + 1;
    while (start < text.size()) {
        size_t end = text.find('\n', start);
        size_t next = end + 1;
        if (end == std::string::npos) {
            if (text.size() < size)
                throw InputError(path, "malformed header: no end of header in the first MiB");
            end = next = text.size();
        }
        std::string_view line = std::string_view(text).substr(start, end - start);
        if (!line.empty() && line.back() == '\r')
            line.remove_suffix(1);
        start = next;
        if (line.empty()) {
            dataOffset = next;
            headerEnded = true;
            break;
        }
        if (line[0] == '#')
            continue;
        size_t colon = line.find(": ");
        size_t kv = line.find(":=");
        if (kv != std::string_view::npos && (colon == std::string_view::npos || kv < colon))
            continue; // key/value annotations carry nothing the grid needs
        if (colon == std::string_view::npos)
            throw InputError(path, "malformed header: line '" + std::string(line) +
                                       "' is not 'field: value'");
        fields[toLower(trim(line.substr(0, colon)))] = std::string(trim(line.substr(colon + 2)));
    }
    auto field = [&](const char* key) -> const std::string* {
        auto it = fields.find(key);
        return it == fields.end() ? nullptr : &it->second;
    };
    auto required = [&](const char* key) -> const std::string& {
        const std::string* v = field(key);
        if (!v)
            throw InputError(path, std::string("malformed header: missing '") + key + "'");
        return *v;
    };

    SampleLayout layout;
    layout.type = nrrdType(path, required("type"));
    const int64_t dimension = parseInt(path, "dimension", required("dimension"));
    std::vector<int64_t> sizes = parseInts(path, "sizes", required("sizes"));
    if (int64_t(sizes.size()) != dimension)
        throw InputError(path, "malformed header: 'sizes' has " + std::to_string(sizes.size()) +
                                   " entries for dimension " + std::to_string(dimension));
    // Spatial axes are the last three (a leading axis of size 1 is a trivial component axis).
    int firstSpatial = 0;
    if (dimension == 4) {
        if (sizes[0] != 1)
            throw InputError(path, "unsupported: multi-component voxels (first axis of size " +
                                       std::to_string(sizes[0]) + ")");
        firstSpatial = 1;
    } else if (dimension != 2 && dimension != 3) {
        throw InputError(path, "unsupported dimension " + std::to_string(dimension) +
                                   " (expected a 3D volume)");
    }
    const int spatialAxes = int(dimension) - firstSpatial;
    for (int a = 0; a < 3; ++a)
        layout.grid.dims[a] = a < spatialAxes ? sizes[size_t(firstSpatial + a)] : 1;

    if (const std::string* v = field("space directions")) {
        auto dirs = parseDirections(path, *v);
        if (int64_t(dirs.size()) != dimension)
            throw InputError(path, "malformed header: 'space directions' has " +
                                       std::to_string(dirs.size()) + " entries for dimension " +
                                       std::to_string(dimension));
        bool axisAligned = true;
        for (int a = 0; a < spatialAxes; ++a) {
            const auto& d = dirs[size_t(firstSpatial + a)];
            if (d.empty())
                throw InputError(path, "malformed header: spatial axis " + std::to_string(a) +
                                           " has no space direction");
            double sq = 0;
            for (size_t c = 0; c < d.size(); ++c) {
                sq += d[c] * d[c];
                if (d[c] != 0 && (int(c) != a || d[c] < 0))
                    axisAligned = false;
            }
            layout.grid.spacing[a] = std::isfinite(sq) ? std::sqrt(sq) : sq;
        }
        // The grid model is axis-aligned: a rotated or flipped frame keeps its voxel sizes only.
        if (!axisAligned)
            spdlog::warn("{}: space directions are not axis-aligned; only their lengths are kept",
                         path);
    } else if (const std::string* v = field("spacings")) {
        auto sp = parseReals(path, "spacings", *v);
        if (int64_t(sp.size()) != dimension)
            throw InputError(path, "malformed header: 'spacings' has " + std::to_string(sp.size()) +
                                       " entries for dimension " + std::to_string(dimension));
        for (int a = 0; a < spatialAxes; ++a)
            layout.grid.spacing[a] = sp[size_t(firstSpatial + a)];
    }
    if (const std::string* v = field("space origin")) {
        auto o = parseVector(path, "space origin", *v);
        if (o.size() < 2 || o.size() > 3)
            throw InputError(path, "malformed header: 'space origin' needs 2 or 3 coordinates");
        for (size_t c = 0; c < o.size(); ++c)
            layout.grid.origin[c] = o[c];
    }
    if (const std::string* v = field("endian")) {
        const std::string e = toLower(*v);
        if (e == "big")
            layout.bigEndian = true;
        else if (e != "little")
            throw InputError(path, "malformed header: endian '" + *v + "' is not little or big");
    }
    const std::string encoding = toLower(field("encoding") ? *field("encoding") : "");
    bool gzip = false;
    if (encoding == "gzip" || encoding == "gz")
        gzip = true;
    else if (encoding != "raw")
        throw InputError(path, "unsupported encoding '" + encoding + "' (raw and gzip are read)");
    validateGeometry(path, layout.grid);

    std::string dataPath = path;
    std::string dataNote;
    const std::string* dataFile = field("data file");
    if (!dataFile)
        dataFile = field("datafile");
    if (dataFile) {
        if (splitWords(*dataFile).size() != 1 || toLower(*dataFile) == "list")
            throw InputError(path,
                             "unsupported: data split over several files ('" + *dataFile + "')");
        dataPath = resolveRelative(path, *dataFile);
        dataNote = "data file " + dataPath + ": ";
        std::error_code ec;
        if (!std::filesystem::is_regular_file(dataPath, ec))
            throw InputError(path, dataNote + "no such file");
        dataOffset = 0;
    } else if (!headerEnded) {
        throw InputError(path,
                         "malformed header: no blank line before the data and no 'data file'");
    }
    int64_t lineSkip = 0, byteSkip = 0;
    if (const std::string* v = field("line skip") ? field("line skip") : field("lineskip"))
        lineSkip = parseInt(path, "line skip", *v);
    if (const std::string* v = field("byte skip") ? field("byte skip") : field("byteskip"))
        byteSkip = parseInt(path, "byte skip", *v);
    if (lineSkip < 0 || byteSkip < -1)
        throw InputError(path, "malformed header: negative line or byte skip");
    if (lineSkip > 0)
        dataOffset = offsetAfterLines(dataPath, dataOffset, lineSkip);

    // Errors in a detached data file still lead with the header the user named.
    const std::string shown = dataPath == path ? std::string() : path + ": data file " + dataPath;
    std::unique_ptr<ByteSource> src;
    if (gzip) {
        if (byteSkip == -1)
            throw InputError(path, "malformed header: byte skip -1 is meaningless for gzip data");
        src = openGzipSource(dataPath, dataOffset, shown);
        src->skip(uint64_t(byteSkip));
    } else {
        // byte skip -1: the samples are the last bytes of the file, whatever precedes them.
        uint64_t dataSize = dataPath == path ? size : fileSize(dataPath);
        if (byteSkip == -1) {
            uint64_t need = layout.dataBytes();
            if (need > dataSize - std::min(dataSize, dataOffset))
                throw InputError(path,
                                 dataNote + "truncated data: header describes " +
                                     std::to_string(need) + " bytes of voxels, only " +
                                     std::to_string(dataSize - std::min(dataSize, dataOffset)) +
                                     " present");
            dataOffset = dataSize - need;
        } else {
            dataOffset += uint64_t(byteSkip);
        }
        src = openFileSource(dataPath, dataOffset, shown);
    }
    return decodeSamples(path, dataNote, layout, *src, select, true);
}

} // namespace k10::volume_detail

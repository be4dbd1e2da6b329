// MetaImage (.mha with the data after the header, .mhd naming an ElementDataFile): "Key = Value"
// lines ending with ElementDataFile; samples raw or zlib-compressed (CompressedData = True).
#include <filesystem>
#include <map>
#include <spdlog/spdlog.h>

#include "volume_reader_detail.hpp"

namespace k10::volume_detail {

namespace {

constexpr size_t maxHeaderBytes = size_t(1) << 20;

SampleType metaType(const std::string& path, const std::string& text) {
    // MetaIO's sizes: MET_LONG is 4 bytes, MET_LONG_LONG 8.
    static const std::map<std::string, SampleType> names = {
        {"MET_CHAR", SampleType::Int8},       {"MET_UCHAR", SampleType::UInt8},
        {"MET_SHORT", SampleType::Int16},     {"MET_USHORT", SampleType::UInt16},
        {"MET_INT", SampleType::Int32},       {"MET_UINT", SampleType::UInt32},
        {"MET_LONG", SampleType::Int32},      {"MET_ULONG", SampleType::UInt32},
        {"MET_LONG_LONG", SampleType::Int64}, {"MET_ULONG_LONG", SampleType::UInt64},
        {"MET_FLOAT", SampleType::Float32},   {"MET_DOUBLE", SampleType::Float64}};
    auto it = names.find(text);
    if (it == names.end()) {
        if (text.find("_ARRAY") != std::string::npos)
            throw InputError(path, "unsupported: multi-component voxels (" + text + ")");
        throw InputError(path, "unsupported voxel type '" + text + "'");
    }
    return it->second;
}

bool parseBool(const std::string& path, const std::string& key, const std::string& value) {
    const std::string v = toLower(value);
    if (v == "true" || v == "1")
        return true;
    if (v == "false" || v == "0")
        return false;
    throw InputError(path, "malformed header: " + key + " '" + value + "' is not True or False");
}

} // namespace

BinaryVolume readMetaImage(const std::string& path, const VolumeSelection& select) {
    const uint64_t size = fileSize(path);
    const std::string text = readFilePrefix(path, maxHeaderBytes);
    // Keys are matched case-insensitively, as several writers vary the case.
    std::map<std::string, std::string> fields;
    uint64_t dataOffset = 0;
    bool sawDataFile = false;
    size_t start = 0;
    while (start < text.size() && !sawDataFile) {
        size_t end = text.find('\n', start);
        size_t next = end + 1;
        if (end == std::string::npos) {
            if (text.size() < size)
                throw InputError(path, "malformed header: no ElementDataFile in the first MiB");
            end = next = text.size();
        }
        std::string_view line = trim(std::string_view(text).substr(start, end - start));
        start = next;
        if (line.empty())
            continue;
        size_t eq = line.find('=');
        if (eq == std::string_view::npos)
            throw InputError(path, "malformed header: line '" + std::string(line.substr(0, 80)) +
                                       "' is not 'Key = Value'");
        std::string key = toLower(trim(line.substr(0, eq)));
        fields[key] = std::string(trim(line.substr(eq + 1)));
        if (key == "elementdatafile") {
            sawDataFile = true;
            dataOffset = next;
        }
    }
    if (!sawDataFile)
        throw InputError(path, "malformed header: no ElementDataFile");
    auto field = [&](const char* key) -> const std::string* {
        auto it = fields.find(key);
        return it == fields.end() ? nullptr : &it->second;
    };
    auto required = [&](const char* key, const char* shown) -> const std::string& {
        const std::string* v = field(key);
        if (!v)
            throw InputError(path, std::string("malformed header: missing ") + shown);
        return *v;
    };

    if (const std::string* v = field("objecttype"); v && toLower(*v) != "image")
        throw InputError(path, "unsupported: ObjectType " + *v + " (expected Image)");
    const int64_t ndims = parseInt(path, "NDims", required("ndims", "NDims"));
    if (ndims != 2 && ndims != 3)
        throw InputError(path, "unsupported: NDims " + std::to_string(ndims) + " (expected 3)");
    auto expectCount = [&](const char* name, size_t got) {
        if (int64_t(got) != ndims)
            throw InputError(path, std::string("malformed header: ") + name + " has " +
                                       std::to_string(got) + " values for NDims " +
                                       std::to_string(ndims));
    };
    SampleLayout layout;
    auto dims = parseInts(path, "DimSize", required("dimsize", "DimSize"));
    expectCount("DimSize", dims.size());
    for (int a = 0; a < 3; ++a)
        layout.grid.dims[a] = a < ndims ? dims[size_t(a)] : 1;
    if (const std::string* v = field("elementnumberofchannels");
        v && parseInt(path, "ElementNumberOfChannels", *v) != 1)
        throw InputError(path, "unsupported: multi-component voxels (ElementNumberOfChannels " +
                                   *v + ")");
    layout.type = metaType(path, required("elementtype", "ElementType"));
    const std::string* sp = field("elementspacing");
    if (!sp)
        sp = field("elementsize");
    if (sp) {
        auto s = parseReals(path, "ElementSpacing", *sp);
        expectCount("ElementSpacing", s.size());
        for (int a = 0; a < ndims; ++a)
            layout.grid.spacing[a] = s[size_t(a)];
    }
    const std::string* off = field("offset");
    if (!off)
        off = field("origin");
    if (!off)
        off = field("position");
    if (off) {
        auto o = parseReals(path, "Offset", *off);
        expectCount("Offset", o.size());
        for (int a = 0; a < ndims; ++a)
            layout.grid.origin[a] = o[size_t(a)];
    }
    const std::string* msb = field("binarydatabyteordermsb");
    if (!msb)
        msb = field("elementbyteordermsb");
    if (msb)
        layout.bigEndian = parseBool(path, "BinaryDataByteOrderMSB", *msb);
    if (const std::string* v = field("binarydata"); v && !parseBool(path, "BinaryData", *v))
        throw InputError(path, "unsupported: ASCII data (BinaryData = False)");
    const bool compressed =
        field("compresseddata") && parseBool(path, "CompressedData", *field("compresseddata"));
    if (const std::string* v = field("transformmatrix")) {
        auto m = parseReals(path, "TransformMatrix", *v);
        bool identity = int64_t(m.size()) == ndims * ndims;
        for (size_t i = 0; identity && i < m.size(); ++i)
            identity = m[i] == (i % size_t(ndims + 1) == 0 ? 1.0 : 0.0);
        // The grid model is axis-aligned: a rotated frame keeps its voxel sizes only.
        if (!identity)
            spdlog::warn("{}: TransformMatrix is not the identity; it is ignored", path);
    }
    validateGeometry(path, layout.grid);

    const std::string& dataFile = *field("elementdatafile");
    std::string dataPath = path;
    std::string dataNote;
    if (toLower(dataFile) != "local") {
        if (toLower(dataFile) == "list" || dataFile.find('%') != std::string::npos ||
            splitWords(dataFile).size() != 1)
            throw InputError(path,
                             "unsupported: data split over several files ('" + dataFile + "')");
        dataPath = resolveRelative(path, dataFile);
        dataNote = "data file " + dataPath + ": ";
        std::error_code ec;
        if (!std::filesystem::is_regular_file(dataPath, ec))
            throw InputError(path, dataNote + "no such file");
        dataOffset = 0;
        if (const std::string* v = field("headersize")) {
            int64_t skip = parseInt(path, "HeaderSize", *v);
            if (skip == -1) { // the samples are the last bytes of the file
                const uint64_t dataSize = fileSize(dataPath), need = layout.dataBytes();
                if (!compressed && need <= dataSize)
                    dataOffset = dataSize - need;
            } else if (skip < 0) {
                throw InputError(path, "malformed header: HeaderSize " + *v);
            } else {
                dataOffset = uint64_t(skip);
            }
        }
    }

    // Errors in a detached data file still lead with the header the user named.
    const std::string shown = dataPath == path ? std::string() : path + ": data file " + dataPath;
    std::unique_ptr<ByteSource> src;
    if (compressed) {
        const uint64_t dataSize = dataPath == path ? size : fileSize(dataPath);
        uint64_t available = dataSize - std::min(dataSize, dataOffset);
        uint64_t packed = available;
        if (const std::string* v = field("compresseddatasize")) {
            int64_t n = parseInt(path, "CompressedDataSize", *v);
            if (n < 0)
                throw InputError(path, "malformed header: CompressedDataSize " + *v);
            if (uint64_t(n) > available)
                throw InputError(path, dataNote + "truncated data: CompressedDataSize " + *v +
                                           " bytes, only " + std::to_string(available) +
                                           " present");
            packed = uint64_t(n);
        }
        std::vector<uint8_t> bytes(packed);
        auto file = openFileSource(dataPath, dataOffset, shown);
        if (file->read(bytes.data(), bytes.size()) < bytes.size())
            throw InputError(path, dataNote + "truncated compressed data");
        src = makeInflateSource(shown.empty() ? path : shown, std::move(bytes));
    } else {
        src = openFileSource(dataPath, dataOffset, shown);
    }
    return decodeSamples(path, dataNote, layout, *src, select, true);
}

} // namespace k10::volume_detail

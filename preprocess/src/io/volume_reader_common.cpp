// Byte sources, the sample decoding loop and header-text helpers shared by every volume format.
#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <type_traits>
#include <unistd.h>
#include <zlib.h>

#include "volume_reader_detail.hpp"

namespace k10::volume_detail {

size_t sampleSize(SampleType t) {
    switch (t) {
    case SampleType::UInt8:
    case SampleType::Int8:
        return 1;
    case SampleType::UInt16:
    case SampleType::Int16:
        return 2;
    case SampleType::UInt32:
    case SampleType::Int32:
    case SampleType::Float32:
        return 4;
    case SampleType::UInt64:
    case SampleType::Int64:
    case SampleType::Float64:
        return 8;
    }
    return 1;
}

const char* sampleTypeName(SampleType t) {
    switch (t) {
    case SampleType::UInt8:
        return "uint8";
    case SampleType::Int8:
        return "int8";
    case SampleType::UInt16:
        return "uint16";
    case SampleType::Int16:
        return "int16";
    case SampleType::UInt32:
        return "uint32";
    case SampleType::Int32:
        return "int32";
    case SampleType::UInt64:
        return "uint64";
    case SampleType::Int64:
        return "int64";
    case SampleType::Float32:
        return "float32";
    case SampleType::Float64:
        return "float64";
    }
    return "?";
}

void validateGeometry(const std::string& path, const GridGeometry& grid) {
    // 2^34 voxels (16 GiB of inside bytes) is far beyond any real scan; a larger product means a
    // corrupt or hostile header, refused before any allocation.
    constexpr uint64_t maxVoxels = uint64_t(1) << 34;
    const auto& d = grid.dims;
    const std::string dimText =
        std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
    for (int a = 0; a < 3; ++a)
        if (d[a] <= 0)
            throw InputError(path, "zero or negative dimension in " + dimText);
    uint64_t product = 1;
    for (int a = 0; a < 3; ++a) {
        if (uint64_t(d[a]) > maxVoxels || product * uint64_t(d[a]) > maxVoxels)
            throw InputError(path, "absurd dimensions " + dimText + " (more than 2^34 voxels)");
        product *= uint64_t(d[a]);
    }
    for (int a = 0; a < 3; ++a) {
        double s = grid.spacing[a];
        if (!std::isfinite(s) || s <= 0)
            throw InputError(path, "invalid spacing " + std::to_string(grid.spacing[0]) + "," +
                                       std::to_string(grid.spacing[1]) + "," +
                                       std::to_string(grid.spacing[2]) +
                                       " (must be finite and positive)");
        if (!std::isfinite(grid.origin[a]))
            throw InputError(path, "non-finite origin");
    }
}

void ByteSource::skip(uint64_t n) {
    std::vector<uint8_t> scratch(size_t(std::min<uint64_t>(n, 1 << 20)));
    while (n > 0) {
        size_t want = size_t(std::min<uint64_t>(n, scratch.size()));
        size_t got = read(scratch.data(), want);
        n -= got;
        if (got < want)
            break; // the caller's size check reports the shortfall
    }
}

uint64_t fileSize(const std::string& path) {
    std::error_code ec;
    auto size = std::filesystem::file_size(path, ec);
    if (ec)
        throw InputError(path, "cannot read file: " + ec.message());
    return size;
}

std::string readFilePrefix(const std::string& path, size_t maxBytes) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path, "cannot open file");
    std::string text(maxBytes, '\0');
    in.read(text.data(), std::streamsize(maxBytes));
    text.resize(size_t(in.gcount()));
    return text;
}

namespace {

class FileSource final : public ByteSource {
  public:
    FileSource(const std::string& path, uint64_t offset, const std::string& shownAs)
        : path_(shownAs.empty() ? path : shownAs) {
        uint64_t size = fileSize(path);
        file_ = std::fopen(path.c_str(), "rb");
        if (!file_)
            throw InputError(path_, "cannot open file: " + std::string(std::strerror(errno)));
        left_ = size > offset ? size - offset : 0;
        if (offset > 0 && fseeko(file_, off_t(offset), SEEK_SET) != 0)
            throw InputError(path_, "cannot seek to the data");
    }
    ~FileSource() override {
        if (file_)
            std::fclose(file_);
    }
    size_t read(void* dst, size_t n) override {
        size_t got = std::fread(dst, 1, n, file_);
        if (got < n && std::ferror(file_))
            throw InputError(path_, "read error: " + std::string(std::strerror(errno)));
        left_ -= std::min<uint64_t>(left_, got);
        return got;
    }
    std::optional<uint64_t> remaining() const override { return left_; }

  private:
    std::string path_;
    std::FILE* file_ = nullptr;
    uint64_t left_ = 0;
};

class GzipSource final : public ByteSource {
  public:
    GzipSource(const std::string& path, uint64_t offset, const std::string& shownAs)
        : path_(shownAs.empty() ? path : shownAs) {
        int fd = ::open(path.c_str(), O_RDONLY);
        if (fd < 0)
            throw InputError(path_, "cannot open file: " + std::string(std::strerror(errno)));
        if (offset > 0 && ::lseek(fd, off_t(offset), SEEK_SET) < 0) {
            ::close(fd);
            throw InputError(path_, "cannot seek to the data");
        }
        gz_ = gzdopen(fd, "rb");
        if (!gz_) {
            ::close(fd);
            throw InputError(path_, "cannot open gzip stream");
        }
        gzbuffer(gz_, 1 << 18);
    }
    ~GzipSource() override {
        if (gz_)
            gzclose(gz_);
    }
    size_t read(void* dst, size_t n) override {
        auto* out = static_cast<uint8_t*>(dst);
        size_t got = 0;
        while (got < n && !ended_) {
            unsigned want = unsigned(std::min<size_t>(n - got, size_t(1) << 30));
            int r = gzread(gz_, out + got, want);
            if (r < 0) {
                int err = Z_OK;
                const char* msg = gzerror(gz_, &err);
                // Z_BUF_ERROR is zlib's "unexpected end of file": a cut-off stream, which the
                // caller reports as truncated data.
                if (err == Z_BUF_ERROR) {
                    ended_ = cut_ = true;
                    break;
                }
                // zlib names the stream after its descriptor ("<fd:3>: incorrect data
                // check"); the user knows the file, so keep zlib's words only.
                std::string problem = msg ? msg : "unreadable stream";
                if (problem.rfind("<fd:", 0) == 0 && problem.find(": ") != std::string::npos)
                    problem = problem.substr(problem.find(": ") + 2);
                throw InputError(path_, "corrupt gzip data (" + problem + ")");
            }
            if (r == 0) {
                // gzread reports a cut-off stream as a plain end with Z_BUF_ERROR pending.
                int err = Z_OK;
                gzerror(gz_, &err);
                cut_ = err == Z_BUF_ERROR;
                ended_ = true;
            }
            got += size_t(r);
        }
        return got;
    }
    bool cutShort() const override { return cut_; }

  private:
    std::string path_;
    gzFile gz_ = nullptr;
    bool ended_ = false;
    bool cut_ = false;
};

class InflateSource final : public ByteSource {
  public:
    InflateSource(const std::string& name, std::vector<uint8_t> bytes)
        : name_(name), bytes_(std::move(bytes)) {
        // 15 + 32: accept both zlib and gzip wrappers (MetaImage writers use zlib).
        if (inflateInit2(&zs_, 15 + 32) != Z_OK)
            throw InputError(name, "cannot start zlib");
        zs_.next_in = bytes_.data();
        zs_.avail_in = uInt(std::min<size_t>(bytes_.size(), UINT32_MAX));
        consumed_ = zs_.avail_in;
    }
    ~InflateSource() override { inflateEnd(&zs_); }
    size_t read(void* dst, size_t n) override {
        auto* out = static_cast<uint8_t*>(dst);
        size_t got = 0;
        while (got < n && !ended_) {
            if (zs_.avail_in == 0 && consumed_ < bytes_.size()) {
                zs_.avail_in = uInt(std::min<size_t>(bytes_.size() - consumed_, UINT32_MAX));
                consumed_ += zs_.avail_in;
            }
            uInt want = uInt(std::min<size_t>(n - got, size_t(1) << 30));
            zs_.next_out = out + got;
            zs_.avail_out = want;
            int ret = inflate(&zs_, Z_NO_FLUSH);
            got += want - zs_.avail_out;
            if (ret == Z_STREAM_END) {
                ended_ = true;
            } else if (ret == Z_BUF_ERROR || (ret == Z_OK && zs_.avail_in == 0 &&
                                              consumed_ >= bytes_.size() && zs_.avail_out > 0)) {
                ended_ = cut_ = true; // input exhausted before the stream's end
            } else if (ret != Z_OK) {
                throw InputError(name_, "corrupt compressed data: " +
                                            std::string(zs_.msg ? zs_.msg : "zlib error"));
            }
        }
        return got;
    }
    bool cutShort() const override { return cut_; }

  private:
    std::string name_;
    std::vector<uint8_t> bytes_;
    z_stream zs_{};
    size_t consumed_ = 0;
    bool ended_ = false;
    bool cut_ = false;
};

enum class Test { NonZero, Equal, AtLeast };

template <typename T> T loadSample(const uint8_t* p, bool swap) {
    if constexpr (sizeof(T) == 1) {
        T v;
        std::memcpy(&v, p, 1);
        return v;
    } else {
        using U = std::conditional_t<sizeof(T) == 2, uint16_t,
                                     std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
        U u;
        std::memcpy(&u, p, sizeof(U));
        if (swap) {
            if constexpr (sizeof(U) == 2)
                u = __builtin_bswap16(u);
            if constexpr (sizeof(U) == 4)
                u = __builtin_bswap32(u);
            if constexpr (sizeof(U) == 8)
                u = __builtin_bswap64(u);
        }
        return std::bit_cast<T>(u);
    }
}

// The hot loop: one instantiation per (type, test, rescale, swap), no branching per sample
// beyond the comparison itself.
template <typename T, Test M, bool Scaled, bool Swap>
void classify(const uint8_t* src, size_t n, double slope, double inter, double ref, uint8_t* out) {
    for (size_t i = 0; i < n; ++i) {
        double v = double(loadSample<T>(src + i * sizeof(T), Swap));
        if constexpr (Scaled)
            v = v * slope + inter;
        if constexpr (M == Test::NonZero)
            out[i] = v != 0.0;
        if constexpr (M == Test::Equal)
            out[i] = v == ref;
        if constexpr (M == Test::AtLeast)
            out[i] = v >= ref;
    }
}

using ClassifyFn = void (*)(const uint8_t*, size_t, double, double, double, uint8_t*);

template <typename T> ClassifyFn pickForType(Test m, bool scaled, bool swap) {
    auto pick = [&]<Test M>() -> ClassifyFn {
        if (scaled)
            return swap ? classify<T, M, true, true> : classify<T, M, true, false>;
        return swap ? classify<T, M, false, true> : classify<T, M, false, false>;
    };
    switch (m) {
    case Test::NonZero:
        return pick.template operator()<Test::NonZero>();
    case Test::Equal:
        return pick.template operator()<Test::Equal>();
    case Test::AtLeast:
        return pick.template operator()<Test::AtLeast>();
    }
    return nullptr;
}

ClassifyFn pickClassifier(SampleType t, Test m, bool scaled, bool swap) {
    switch (t) {
    case SampleType::UInt8:
        return pickForType<uint8_t>(m, scaled, swap);
    case SampleType::Int8:
        return pickForType<int8_t>(m, scaled, swap);
    case SampleType::UInt16:
        return pickForType<uint16_t>(m, scaled, swap);
    case SampleType::Int16:
        return pickForType<int16_t>(m, scaled, swap);
    case SampleType::UInt32:
        return pickForType<uint32_t>(m, scaled, swap);
    case SampleType::Int32:
        return pickForType<int32_t>(m, scaled, swap);
    case SampleType::UInt64:
        return pickForType<uint64_t>(m, scaled, swap);
    case SampleType::Int64:
        return pickForType<int64_t>(m, scaled, swap);
    case SampleType::Float32:
        return pickForType<float>(m, scaled, swap);
    case SampleType::Float64:
        return pickForType<double>(m, scaled, swap);
    }
    return nullptr;
}

} // namespace

std::unique_ptr<ByteSource> openFileSource(const std::string& path, uint64_t offset,
                                           const std::string& shownAs) {
    return std::make_unique<FileSource>(path, offset, shownAs);
}

std::unique_ptr<ByteSource> openGzipSource(const std::string& path, uint64_t offset,
                                           const std::string& shownAs) {
    return std::make_unique<GzipSource>(path, offset, shownAs);
}

std::unique_ptr<ByteSource> makeInflateSource(const std::string& name, std::vector<uint8_t> bytes) {
    return std::make_unique<InflateSource>(name, std::move(bytes));
}

BinaryVolume decodeSamples(const std::string& name, const std::string& dataNote,
                           const SampleLayout& layout, ByteSource& src,
                           const VolumeSelection& select, bool exactEnd) {
    validateGeometry(name, layout.grid);
    const size_t ss = sampleSize(layout.type);
    const size_t total = layout.grid.voxelCount();
    const uint64_t bytes = uint64_t(total) * ss;
    const std::string expect = "header describes " + std::to_string(bytes) + " bytes of " +
                               sampleTypeName(layout.type) + " voxels";
    const auto known = src.remaining();
    if (known && *known < bytes)
        throw InputError(name, dataNote + "truncated data: " + expect + ", only " +
                                   std::to_string(*known) + " present");
    if (known && exactEnd && *known > bytes)
        throw InputError(name, dataNote + "header/data size mismatch: " + expect + ", file holds " +
                                   std::to_string(*known));

    Test test = Test::NonZero;
    double ref = 0;
    if (select.label) {
        test = Test::Equal;
        ref = *select.label;
    } else if (select.threshold) {
        test = Test::AtLeast;
        ref = *select.threshold;
    }
    const bool scaled = layout.slope != 1.0 || layout.inter != 0.0;
    // A label on float32 samples means the float nearest to it: --label 0.1 must match 0.1f.
    if (test == Test::Equal && layout.type == SampleType::Float32 && !scaled)
        ref = double(float(ref));
    const bool swap = ss > 1 && layout.bigEndian != (std::endian::native == std::endian::big);
    const ClassifyFn fn = pickClassifier(layout.type, test, scaled, swap);

    BinaryVolume vol;
    vol.grid = layout.grid;
    // With a size-checked plain file, allocate once; a compressed stream may still turn out
    // short, so its output grows with the data actually decoded.
    constexpr size_t firstAlloc = size_t(1) << 26;
    vol.inside.resize(known ? total : std::min(total, firstAlloc));
    constexpr size_t chunkVoxels = size_t(1) << 20;
    std::vector<uint8_t> buffer(std::min(total, chunkVoxels) * ss);
    size_t done = 0;
    while (done < total) {
        size_t count = std::min(chunkVoxels, total - done);
        size_t got = src.read(buffer.data(), count * ss);
        if (got < count * ss)
            throw InputError(name, dataNote + "truncated data: " + expect + ", only " +
                                       std::to_string(done * ss + got) + " present");
        if (done + count > vol.inside.size())
            vol.inside.resize(std::min(total, std::max(done + count, 2 * vol.inside.size())));
        fn(buffer.data(), count, layout.slope, layout.inter, ref, vol.inside.data() + done);
        done += count;
    }
    if (exactEnd && !known) {
        uint8_t extra;
        if (src.read(&extra, 1) == 1)
            throw InputError(name, dataNote + "header/data size mismatch: " + expect +
                                       ", but the data is longer");
    }
    // All voxels decoded but the stream's end (gzip CRC and length) is missing: the file was cut.
    if (src.cutShort())
        throw InputError(name, dataNote + "truncated data: the compressed stream is cut off");
    return vol;
}

std::string_view trim(std::string_view s) {
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b])))
        ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])))
        --e;
    return s.substr(b, e - b);
}

std::string toLower(std::string_view s) {
    std::string r(s);
    for (char& c : r)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return r;
}

std::vector<std::string> splitWords(std::string_view s, std::string_view separators) {
    std::vector<std::string> words;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && separators.find(s[i]) != std::string_view::npos)
            ++i;
        size_t j = i;
        while (j < s.size() && separators.find(s[j]) == std::string_view::npos)
            ++j;
        if (j > i)
            words.emplace_back(s.substr(i, j - i));
        i = j;
    }
    return words;
}

namespace {
[[noreturn]] void badField(const std::string& path, std::string_view field, std::string_view text,
                           const char* expected) {
    throw InputError(path, "malformed header: " + std::string(field) + " '" + std::string(text) +
                               "' is not " + expected);
}
} // namespace

int64_t parseInt(const std::string& path, std::string_view field, std::string_view text) {
    std::string_view t = trim(text);
    if (!t.empty() && t[0] == '+')
        t.remove_prefix(1);
    int64_t v = 0;
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size())
        badField(path, field, text, "an integer");
    return v;
}

double parseReal(const std::string& path, std::string_view field, std::string_view text) {
    std::string_view t = trim(text);
    if (!t.empty() && t[0] == '+')
        t.remove_prefix(1);
    double v = 0;
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size())
        badField(path, field, text, "a number");
    return v;
}

std::vector<double> parseReals(const std::string& path, std::string_view field,
                               std::string_view text) {
    std::vector<double> values;
    for (const auto& w : splitWords(text, " \t,"))
        values.push_back(parseReal(path, field, w));
    return values;
}

std::vector<int64_t> parseInts(const std::string& path, std::string_view field,
                               std::string_view text) {
    std::vector<int64_t> values;
    for (const auto& w : splitWords(text, " \t,"))
        values.push_back(parseInt(path, field, w));
    return values;
}

std::string directoryOf(const std::string& path) {
    size_t slash = path.rfind('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string resolveRelative(const std::string& headerPath, const std::string& dataFile) {
    if (!dataFile.empty() && dataFile[0] == '/')
        return dataFile;
    return directoryOf(headerPath) + dataFile;
}

} // namespace k10::volume_detail

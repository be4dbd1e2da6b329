#include "k10/net/tile_codec.hpp"

#include <algorithm>
#include <climits>
#include <cstring>
#include <lz4.h>

#include "k10/util/input_error.hpp"

namespace k10 {

const char* encodingName(TileEncoding encoding) {
    return encoding == TileEncoding::Lz4 ? "lz4" : "rgb8";
}

std::optional<TileEncoding> parseEncoding(std::string_view name) {
    if (name == "rgb8")
        return TileEncoding::Rgb8;
    if (name == "lz4")
        return TileEncoding::Lz4;
    return std::nullopt;
}

std::vector<TileEncoding> parseEncodingList(const std::string& text, const std::string& flag) {
    std::vector<TileEncoding> out;
    size_t p = 0;
    while (p <= text.size()) {
        size_t q = std::min(text.find(',', p), text.size());
        std::string name = text.substr(p, q - p);
        auto e = parseEncoding(name);
        if (!e)
            throw InputError(flag, "unknown tile encoding '" + name + "' (use lz4 or rgb8)");
        if (std::find(out.begin(), out.end(), *e) == out.end())
            out.push_back(*e);
        p = q + 1;
    }
    if (std::find(out.begin(), out.end(), TileEncoding::Rgb8) == out.end())
        out.push_back(TileEncoding::Rgb8);
    return out;
}

size_t maxEncodedBytes(TileEncoding encoding, int width, int height) {
    size_t raw = size_t(3) * size_t(width) * size_t(height);
    if (encoding == TileEncoding::Rgb8 || raw > size_t(LZ4_MAX_INPUT_SIZE))
        return raw;
    return size_t(LZ4_compressBound(int(raw)));
}

void encodeTile(TileEncoding encoding, const uint8_t* rgb, int width, int height,
                std::vector<uint8_t>& out) {
    size_t raw = size_t(3) * size_t(width) * size_t(height);
    if (encoding == TileEncoding::Rgb8) {
        out.assign(rgb, rgb + raw);
        return;
    }
    size_t bound = maxEncodedBytes(encoding, width, height);
    out.resize(bound); // no allocation once the caller's buffer has grown
    int n = LZ4_compress_default(reinterpret_cast<const char*>(rgb),
                                 reinterpret_cast<char*>(out.data()), int(raw), int(bound));
    out.resize(size_t(n > 0 ? n : 0)); // tiles are far below LZ4's input limit: n > 0
}

bool decodeTile(TileEncoding encoding, const uint8_t* data, size_t size, int width, int height,
                std::vector<uint8_t>& out, std::string& problem) {
    if (width <= 0 || height <= 0 || size_t(width) * size_t(height) > (size_t(1) << 24)) {
        problem =
            "tile size " + std::to_string(width) + "x" + std::to_string(height) + " out of range";
        return false;
    }
    size_t raw = size_t(3) * size_t(width) * size_t(height);
    if (encoding == TileEncoding::Rgb8) {
        if (size != raw) {
            problem = "rgb8 tile has " + std::to_string(size) + " bytes, its rectangle needs " +
                      std::to_string(raw);
            return false;
        }
        out.assign(data, data + size);
        return true;
    }
    if (encoding != TileEncoding::Lz4) {
        problem = "unknown pixel encoding " + std::to_string(unsigned(encoding));
        return false;
    }
    if (size == 0 || size > maxEncodedBytes(encoding, width, height)) {
        problem = "lz4 tile of " + std::to_string(size) + " bytes cannot hold " +
                  std::to_string(width) + "x" + std::to_string(height) + " pixels";
        return false;
    }
    out.resize(raw);
    // LZ4_decompress_safe never writes beyond the capacity nor reads beyond the input.
    int n = LZ4_decompress_safe(reinterpret_cast<const char*>(data),
                                reinterpret_cast<char*>(out.data()), int(size), int(raw));
    if (n < 0) {
        problem = "lz4 tile does not decompress";
        return false;
    }
    if (size_t(n) != raw) {
        problem = "lz4 tile decompresses to " + std::to_string(n) + " bytes, its rectangle needs " +
                  std::to_string(raw);
        return false;
    }
    return true;
}

} // namespace k10

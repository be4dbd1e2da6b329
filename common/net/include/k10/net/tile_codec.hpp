#pragma once
// How a tile's RGB8 pixels travel (proto PixelEncoding): raw, or as one LZ4 block. LZ4 was
// chosen over zstd by k10-bench-tile-codec on rendered bunny tiles: 1/9 of raw on orbit views and
// 1/3.8 on close-ups at 1-2 % of the tile's render time, where zstd -1 compressed 1.4-1.6x
// better but cost 4-9 % (a left-neighbour delta before LZ4 made it both larger and slower).
// Decoding is written for hostile input: it never reads or writes out of bounds and says
// in one line why a tile is refused (bad stream, wrong size for its rectangle).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace k10 {

enum class TileEncoding : uint8_t {
    Rgb8 = 0, // raw RGB8, rows top to bottom, stride 3 * width
    Lz4 = 1,  // one LZ4 block of the raw RGB8 rows
};

const char* encodingName(TileEncoding encoding);                  // "rgb8", "lz4"
std::optional<TileEncoding> parseEncoding(std::string_view name); // nullopt when unknown
// "lz4,rgb8" (preference order) for a flag; throws InputError naming the flag on an unknown name.
// rgb8 is appended when missing: every peer can take raw tiles.
std::vector<TileEncoding> parseEncodingList(const std::string& text, const std::string& flag);

// Largest encoded size of a width x height tile (raw size for Rgb8).
size_t maxEncodedBytes(TileEncoding encoding, int width, int height);

// Encodes a width x height RGB8 tile into out (resized to the encoded size).
void encodeTile(TileEncoding encoding, const uint8_t* rgb, int width, int height,
                std::vector<uint8_t>& out);

// Decodes an encoded width x height tile into out (resized to 3 * width * height). Returns false
// with problem set when the data does not decode to exactly that many bytes; out is then
// unspecified and must not be shown.
bool decodeTile(TileEncoding encoding, const uint8_t* data, size_t size, int width, int height,
                std::vector<uint8_t>& out, std::string& problem);

} // namespace k10

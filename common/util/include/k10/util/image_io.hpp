#pragma once
// Writing images: RGB8 PNG (libpng) and 8-bit binary PGM, both atomically; reading PGM/PPM back
// for tests and comparisons.
#include <cstdint>
#include <string>
#include <vector>

namespace k10 {

// rgb: 3 * width * height bytes, rows top to bottom.
void writePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);
// gray: width * height bytes, rows top to bottom.
void writePgm(const std::string& path, int width, int height, const std::vector<uint8_t>& gray);

struct GrayImage {
    int width = 0, height = 0;
    std::vector<uint8_t> pixels; // width * height
};
// Reads binary PGM (P5) or PPM (P6, converted to gray as the channel mean), maxval <= 255.
// Throws InputError naming the file when it is not such an image.
GrayImage readPnm(const std::string& path);

} // namespace k10

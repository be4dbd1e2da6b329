#include "k10/util/image_io.hpp"

#include <cctype>
#include <fstream>
#include <png.h>
#include <stdexcept>

#include "k10/util/atomic_file.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

void pngWrite(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::ostream*>(png_get_io_ptr(png));
    out->write(reinterpret_cast<const char*>(data), std::streamsize(length));
}
void pngFlush(png_structp png) {
    static_cast<std::ostream*>(png_get_io_ptr(png))->flush();
}

void checkSize(const std::string& path, int width, int height, size_t bytes, size_t channels) {
    if (width <= 0 || height <= 0 || bytes != size_t(width) * size_t(height) * channels)
        throw std::runtime_error(path + ": image buffer does not match its size");
}

} // namespace

void writePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
    checkSize(path, width, height, rgb.size(), 3);
    writeFileAtomically(path, [&](std::ostream& out) {
        png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
        if (!png)
            throw std::runtime_error(path + ": cannot initialise libpng");
        png_infop info = png_create_info_struct(png);
        if (!info || setjmp(png_jmpbuf(png))) {
            png_destroy_write_struct(&png, &info);
            throw std::runtime_error(path + ": PNG encoding failed");
        }
        png_set_write_fn(png, &out, pngWrite, pngFlush);
        png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
                     PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
        // Fast deflate: at the default level, writing a 1024^2 frame took longer than tracing it.
        png_set_compression_level(png, 1);
        png_write_info(png, info);
        for (int y = 0; y < height; ++y)
            png_write_row(png, const_cast<png_bytep>(rgb.data() + size_t(y) * size_t(width) * 3));
        png_write_end(png, nullptr);
        png_destroy_write_struct(&png, &info);
    });
}

void writePgm(const std::string& path, int width, int height, const std::vector<uint8_t>& gray) {
    checkSize(path, width, height, gray.size(), 1);
    writeFileAtomically(path, [&](std::ostream& out) {
        out << "P5\n" << width << " " << height << "\n255\n";
        out.write(reinterpret_cast<const char*>(gray.data()), std::streamsize(gray.size()));
    });
}

GrayImage readPnm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path, "cannot open image");
    auto token = [&]() {
        std::string t;
        int c;
        while ((c = in.get()) != EOF) {
            if (c == '#') {
                while ((c = in.get()) != EOF && c != '\n') {
                }
                continue;
            }
            if (std::isspace(c)) {
                if (!t.empty())
                    break;
                continue;
            }
            t.push_back(char(c));
        }
        return t;
    };
    const std::string magic = token();
    if (magic != "P5" && magic != "P6")
        throw InputError(path, "not a binary PGM/PPM image");
    GrayImage img;
    int maxval = 0;
    try {
        img.width = std::stoi(token());
        img.height = std::stoi(token());
        maxval = std::stoi(token());
    } catch (const std::exception&) {
        throw InputError(path, "bad PGM/PPM header");
    }
    if (img.width <= 0 || img.height <= 0 || maxval <= 0 || maxval > 255)
        throw InputError(path, "unsupported PGM/PPM size or maxval");
    const size_t channels = magic == "P6" ? 3 : 1;
    std::vector<uint8_t> raw(size_t(img.width) * size_t(img.height) * channels);
    in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size()));
    if (size_t(in.gcount()) != raw.size())
        throw InputError(path, "truncated image data");
    img.pixels.resize(size_t(img.width) * size_t(img.height));
    for (size_t i = 0; i < img.pixels.size(); ++i) {
        unsigned sum = 0;
        for (size_t c = 0; c < channels; ++c)
            sum += raw[i * channels + c];
        img.pixels[i] = uint8_t((sum + unsigned(channels) / 2) / unsigned(channels));
    }
    return img;
}

} // namespace k10

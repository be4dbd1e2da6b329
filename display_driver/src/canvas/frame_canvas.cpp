#include "k10/display/frame_canvas.hpp"

#include <cstring>

namespace k10 {

void FrameCanvas::start(int width, int height, uint32_t tiles) {
    if (width != width_ || height != height_) {
        std::vector<uint8_t> next(size_t(3) * width * height, 0);
        if (width_ > 0 && height_ > 0) {
            for (int y = 0; y < height; ++y) {
                int sy = int(int64_t(y) * height_ / height);
                for (int x = 0; x < width; ++x) {
                    int sx = int(int64_t(x) * width_ / width);
                    std::memcpy(&next[(size_t(y) * width + x) * 3],
                                &pixels_[(size_t(sy) * width_ + sx) * 3], 3);
                }
            }
        }
        pixels_.swap(next);
        width_ = width;
        height_ = height;
    }
    expected_ = tiles;
    received_ = 0;
}

bool FrameCanvas::paste(const TileRect& r, const uint8_t* rgb, size_t bytes) {
    if (r.width <= 0 || r.height <= 0 || r.x0 < 0 || r.y0 < 0 || r.x0 + r.width > width_ ||
        r.y0 + r.height > height_ || bytes != size_t(3) * r.width * r.height)
        return false;
    for (int y = 0; y < r.height; ++y)
        std::memcpy(&pixels_[(size_t(r.y0 + y) * width_ + r.x0) * 3], rgb + size_t(3) * r.width * y,
                    size_t(3) * r.width);
    ++received_;
    return true;
}

} // namespace k10

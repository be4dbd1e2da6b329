#include "k10/display/frame_canvas.hpp"

#include <cstring>

namespace k10 {

bool FrameCanvas::start(int width, int height, uint32_t tiles) {
    if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
        return false;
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
    passes_ = 1;
    return true;
}

bool FrameCanvas::startPass(int pass, uint32_t tiles) {
    if (pass < 1 || pass >= kMaxSamples || pass != passes_ || !complete())
        return false;
    if (pass == 1) {
        // Pass 0 is what the canvas shows now, every tile of it.
        if (!sums_ || sums_->width() != width_ || sums_->height() != height_)
            sums_.emplace(width_, height_);
        else
            sums_->clear();
        sums_->addFrame(pixels_);
    }
    passes_ = pass + 1;
    expected_ = tiles;
    received_ = 0;
    return true;
}

bool FrameCanvas::paste(const TileRect& r, const uint8_t* rgb, size_t bytes) {
    if (!r.fitsIn(width_, height_) || bytes != size_t(3) * size_t(r.width) * size_t(r.height))
        return false;
    if (passes_ > 1) {
        sums_->addTile(r, rgb);
        sums_->resolveInto(r, passes_, pixels_.data());
        ++received_;
        return true;
    }
    for (int y = 0; y < r.height; ++y)
        std::memcpy(&pixels_[(size_t(r.y0 + y) * width_ + r.x0) * 3], rgb + size_t(3) * r.width * y,
                    size_t(3) * r.width);
    ++received_;
    return true;
}

} // namespace k10

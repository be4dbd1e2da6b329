#pragma once
// An orbit written to a folder: frame_NNNN.png per view and frames.json describing each (view,
// level, mode, size, timings, bytes), plus an optional MP4 of the frames (--record). Shared by
// the headless mode and the window (--frames N --out DIR on a desktop).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "k10/display/display_link.hpp"

namespace k10 {

class VideoRecorder;

class OrbitLog {
  public:
    // recordPath: an MP4 of the frames too (empty: none); fps its frame rate.
    OrbitLog(const std::string& outDir, const std::string& recordPath, int fps);
    ~OrbitLog();
    // Writes frame i (the link's completed image, as frame_NNNN.png or `name`) and its entry;
    // returns the milliseconds spent writing the PNG (left out of the frame-budget figures).
    double add(int i, const FrameSettings& s, const FrameResult& r, const CompletedImage& image,
               const char* name = nullptr);
    // frames.json (atomically) with `summary`'s keys after the frames; closes the video.
    void finish(const nlohmann::json& summary);

  private:
    std::string outDir_, recordPath_;
    int fps_ = 30;
    std::FILE* entries_ = nullptr; // the entries, as they come (not a growing array in memory)
    size_t count_ = 0;
    std::unique_ptr<VideoRecorder> video_;
};

} // namespace k10

#pragma once
// A recording: RGB8 frames piped to Debian's ffmpeg, which encodes them as H.264 in an MP4. The
// file is written under a temporary name beside the target and renamed when ffmpeg has finished
// cleanly, so a failed recording leaves no half-written video.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace k10 {

class VideoRecorder {
  public:
    VideoRecorder() = default;
    VideoRecorder(const VideoRecorder&) = delete;
    VideoRecorder& operator=(const VideoRecorder&) = delete;
    ~VideoRecorder(); // stops (and keeps the video) if still recording

    // Why `path` cannot be recorded to (no ffmpeg on PATH, not *.mp4, folder missing or not
    // writable), or empty.
    // `comingFolder`: a folder the display creates before recording (--out), accepted as the
    // file's folder although it does not exist yet.
    static std::string problem(const std::string& path, const std::string& comingFolder = {});
    // Starts ffmpeg for width x height frames at fps frames per second. Throws InputError
    // naming `flag` and the path when problem() says so or ffmpeg cannot be started.
    void start(const std::string& path, int width, int height, int fps, const std::string& flag);
    bool recording() const { return pipe_ != nullptr; }
    int width() const { return width_; }
    int height() const { return height_; }
    const std::string& path() const { return path_; }
    uint64_t frames() const { return frames_; }
    // One frame, rows top to bottom; false (and the recording is abandoned) when ffmpeg is gone.
    bool add(const std::vector<uint8_t>& rgb);
    // Closes the pipe and waits for ffmpeg; returns what happened, for the log and the HUD.
    std::string stop();

  private:
    std::FILE* pipe_ = nullptr;
    std::string path_, tempPath_;
    int width_ = 0, height_ = 0;
    uint64_t frames_ = 0;
};

} // namespace k10

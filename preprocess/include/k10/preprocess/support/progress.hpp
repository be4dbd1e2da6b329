#pragma once
// Progress of a long stage: a bar on a terminal, a few plain log lines otherwise.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>

namespace k10 {

class Progress {
  public:
    Progress(std::string stage, size_t total, bool enabled = true);
    ~Progress();
    void advance(size_t n = 1); // thread-safe
    void finish();

  private:
    void draw(size_t done);
    std::string stage_;
    size_t total_;
    bool enabled_;
    bool terminal_;
    std::atomic<size_t> done_{0};
    std::atomic<int> lastShown_{-1};
    std::chrono::steady_clock::time_point start_;
    bool finished_ = false;
};

} // namespace k10

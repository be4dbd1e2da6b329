#pragma once
// Rate limit for the warnings a peer can provoke (hostile or broken messages): a flood of bad
// input must not turn into a flood of log lines. Allows a burst, then one line per interval,
// and says how many lines were held back when it lets the next one through.
#include <chrono>
#include <cstdint>

namespace k10 {

class LogLimiter {
  public:
    explicit LogLimiter(int burst = 10,
                        std::chrono::milliseconds interval = std::chrono::milliseconds(1000))
        : burst_(burst), interval_(interval) {}
    // True when this line may be logged; suppressed() then gives the lines dropped before it.
    bool allow() { return allow(std::chrono::steady_clock::now()); }
    bool allow(std::chrono::steady_clock::time_point now);
    uint64_t suppressed() const { return reported_; }

  private:
    int burst_;
    std::chrono::milliseconds interval_;
    int tokens_ = -1; // -1: not started (full burst)
    std::chrono::steady_clock::time_point refilled_;
    uint64_t dropped_ = 0, reported_ = 0;
};

} // namespace k10

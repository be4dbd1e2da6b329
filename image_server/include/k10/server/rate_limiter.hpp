#pragma once
// A token bucket: at most `burst` events at once and `perSecond` on average. The server puts
// its reject log lines and reject replies through one each, so a peer flooding it with bad
// messages costs a bounded amount of log and of outgoing traffic (one probe used to write
// 1.1 MB of log); what was held back is counted and reported.
#include <chrono>
#include <cstdint>

namespace k10 {

class RateLimiter {
  public:
    using Clock = std::chrono::steady_clock;
    RateLimiter(double perSecond, double burst);
    // True when the event may happen now (a token is taken); false counts it as suppressed.
    bool allow(Clock::time_point now);
    // Events suppressed since the last call (then reset).
    uint64_t takeSuppressed();
    uint64_t suppressedTotal() const { return suppressedTotal_; }

  private:
    double perSecond_, burst_, tokens_;
    Clock::time_point last_{};
    bool started_ = false;
    uint64_t suppressed_ = 0, suppressedTotal_ = 0;
};

} // namespace k10

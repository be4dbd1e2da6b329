#include "k10/parallel_for.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace k10 {
namespace {
std::atomic<int> configuredThreads{0};
}

int threadCount() {
    int n = configuredThreads.load();
    if (n > 0)
        return n;
    if (const char* env = std::getenv("K10_THREADS")) {
        int v = std::atoi(env);
        if (v > 0)
            return v;
    }
    return std::max(1u, std::thread::hardware_concurrency());
}

void setThreadCount(int n) {
    configuredThreads = n;
}

void parallelFor(size_t count, const std::function<void(size_t, size_t)>& body, size_t grain) {
    if (count == 0)
        return;
    grain = std::max<size_t>(1, grain);
    const size_t chunks = (count + grain - 1) / grain;
    const int workers = int(std::min<size_t>(size_t(threadCount()), chunks));
    if (workers <= 1) {
        body(0, count);
        return;
    }
    std::atomic<size_t> next{0};
    std::exception_ptr failure;
    std::mutex failureMutex;
    auto run = [&] {
        try {
            for (;;) {
                size_t c = next.fetch_add(1);
                if (c >= chunks)
                    break;
                size_t begin = c * grain;
                body(begin, std::min(count, begin + grain));
            }
        } catch (...) {
            std::lock_guard lock(failureMutex);
            if (!failure)
                failure = std::current_exception();
            next = chunks;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < workers; ++t)
        pool.emplace_back(run);
    run();
    for (auto& t : pool)
        t.join();
    if (failure)
        std::rethrow_exception(failure);
}

} // namespace k10

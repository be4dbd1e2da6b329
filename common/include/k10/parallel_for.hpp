#pragma once
// Splits [0, count) into contiguous chunks over a pool of worker threads that lives for the whole
// process (a nested call runs serially on its thread). Results must not depend on
// the thread count, so callers only write disjoint outputs.
#include <cstddef>
#include <functional>

namespace k10 {

// Number of worker threads to use: K10_THREADS / setThreadCount, else hardware concurrency.
int threadCount();
void setThreadCount(int n);

// Calls body(begin, end) on disjoint chunks; chunks are dynamically scheduled in blocks of grain.
void parallelFor(size_t count, const std::function<void(size_t begin, size_t end)>& body,
                 size_t grain = 1);

} // namespace k10

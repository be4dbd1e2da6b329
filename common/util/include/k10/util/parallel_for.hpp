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
// With one thread (or nested) the body may see the whole range at once.
void parallelFor(size_t count, const std::function<void(size_t begin, size_t end)>& body,
                 size_t grain = 1);

// Calls body(chunk, begin, end) exactly once for every grain-aligned chunk
// [chunk * grain, min(count, (chunk + 1) * grain)), whatever the thread count. Partial results
// kept per chunk and combined in chunk order are then the same bytes on one thread or many
// (floating-point sums round by how they are split).
void parallelForChunks(size_t count, size_t grain,
                       const std::function<void(size_t chunk, size_t begin, size_t end)>& body);

} // namespace k10

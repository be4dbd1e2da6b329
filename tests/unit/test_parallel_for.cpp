// parallelForChunks: one call per grain-aligned chunk on any thread count, so per-chunk partial
// sums combined in order are the same bits on one thread and on several.
#include <doctest/doctest.h>

#include <atomic>
#include <cstring>
#include <vector>

#include "k10/util/parallel_for.hpp"

using namespace k10;

namespace {

double chunkedSum(const std::vector<double>& values, size_t grain) {
    const size_t chunks = (values.size() + grain - 1) / grain;
    std::vector<double> partial(chunks, 0.0);
    std::vector<std::atomic<int>> calls(chunks);
    parallelForChunks(values.size(), grain, [&](size_t chunk, size_t begin, size_t end) {
        REQUIRE(begin == chunk * grain);
        REQUIRE(end == std::min(values.size(), begin + grain));
        ++calls[chunk];
        double s = 0;
        for (size_t i = begin; i < end; ++i)
            s += values[i];
        partial[chunk] = s;
    });
    for (auto& c : calls)
        CHECK(c.load() == 1);
    double total = 0;
    for (double p : partial)
        total += p;
    return total;
}

} // namespace

TEST_CASE("parallelForChunks: the same chunks and the same sum on 1 and 3 threads") {
    std::vector<double> values(100003);
    for (size_t i = 0; i < values.size(); ++i)
        values[i] = 1.0 / double(i + 1) * (i % 3 == 0 ? -1e8 : 1.0);
    setThreadCount(1);
    const double one = chunkedSum(values, 1000);
    setThreadCount(3);
    const double three = chunkedSum(values, 1000);
    setThreadCount(0);
    CHECK(std::memcmp(&one, &three, sizeof one) == 0);
}

TEST_CASE("parallelForChunks: empty ranges and a grain of 0") {
    int calls = 0;
    parallelForChunks(0, 10, [&](size_t, size_t, size_t) { ++calls; });
    CHECK(calls == 0);
    parallelForChunks(5, 0, [&](size_t, size_t b, size_t e) { calls += int(e - b); });
    CHECK(calls == 5);
}

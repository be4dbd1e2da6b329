#pragma once
// Real data for the data-gated tests: K10_DATA, else ../shared/data beside the source tree.
// When it is absent (a user's fresh clone) a test calls reportSkip, which prints the marker that
// tests/CMakeLists.txt gives ctest as SKIP_REGULAR_EXPRESSION, so the test shows as skipped
// rather than passed.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace k10::test {

inline std::string dataDir() {
    if (const char* e = std::getenv("K10_DATA"))
        return e;
    return K10_SOURCE_DIR "/../shared/data";
}

inline void reportSkip(const std::string& why) {
    std::printf("K10_TEST_SKIPPED: %s\n", why.c_str());
    std::fflush(stdout);
}

} // namespace k10::test

#pragma once
// Checked invariants. K10_CHECK is always on: when an invariant K10 relies on fails, the program
// stops with exit code 1 and one line naming the condition, the file and line and what the caller
// adds, rather than computing on with a silently wrong state. K10_DCHECK is the same in debug
// builds and compiles to nothing (its arguments unevaluated) in release builds, for hot loops.
//
//   K10_CHECK(stackSize < kMaxDepth, "BVH deeper than {} levels", kMaxDepth);
#include <fmt/format.h>
#include <string>

namespace k10::detail {

[[noreturn]] void checkFailed(const char* condition, const char* file, int line,
                              const std::string& message);

} // namespace k10::detail

#define K10_CHECK(condition, ...)                                                                  \
    do {                                                                                           \
        if (!(condition)) [[unlikely]]                                                             \
            ::k10::detail::checkFailed(#condition, __FILE__, __LINE__,                             \
                                       ::fmt::format("" __VA_ARGS__));                             \
    } while (false)

#ifdef NDEBUG
#define K10_DCHECK(condition, ...)                                                                 \
    do {                                                                                           \
        if (false && (condition)) {                                                                \
        }                                                                                          \
    } while (false)
#else
#define K10_DCHECK(condition, ...) K10_CHECK(condition, __VA_ARGS__)
#endif

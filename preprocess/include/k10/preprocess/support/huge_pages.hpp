#pragma once
// Large work buffers backed by transparent huge pages where the kernel allows it (THP "madvise"
// mode). Fresh buffers of tens of megabytes are otherwise paid for by one page fault per 4 KiB on
// first touch, which in a virtual machine cost more than the passes that fill them.
#include <cstddef>
#include <cstdint>
#include <sys/mman.h>
#include <vector>

namespace k10 {

// Hint for the whole 2 MiB pages inside [data, data + bytes); harmless if refused.
inline void adviseHugePages(void* data, size_t bytes) {
    constexpr uintptr_t huge = uintptr_t(2) << 20;
    const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + huge - 1) & ~(huge - 1);
    const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(huge - 1);
    if (end > begin)
        madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

// n copies of value, in a buffer advised before its first touch.
template <class T> std::vector<T> hugePageVector(size_t n, const T& value = T()) {
    std::vector<T> v;
    v.reserve(n);
    adviseHugePages(v.data(), n * sizeof(T));
    v.resize(n, value);
    return v;
}

} // namespace k10

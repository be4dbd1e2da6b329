#include "k10/preprocess/pipeline/build_preflight.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include "k10/util/input_error.hpp"

namespace k10 {
namespace {
std::atomic<uint64_t> g_budget{0}; // 0: the default
}

uint64_t estimateBuildBytes(const GridGeometry& grid) {
    // In floating point: a hostile header's product may not fit 64 bits.
    const long double voxels =
        (long double)(grid.dims[0]) * (long double)(grid.dims[1]) * (long double)(grid.dims[2]);
    const long double bytes = voxels * kBuildBytesPerVoxel + kBuildFixedBytes;
    return bytes >= 1.8e19L ? UINT64_MAX : uint64_t(bytes);
}

uint64_t defaultMemoryBudget() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    uint64_t limit =
        pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : uint64_t(4) << 30;
    struct rlimit as {};
    if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
        limit = std::min<uint64_t>(limit, uint64_t(as.rlim_cur));
    return limit / 4 * 3;
}

void setMemoryBudget(uint64_t bytes) {
    g_budget = bytes;
}

uint64_t memoryBudget() {
    const uint64_t b = g_budget;
    return b ? b : defaultMemoryBudget();
}

void preflightBuildGrid(const std::string& name, const GridGeometry& grid) {
    for (int a = 0; a < 3; ++a) {
        const double s = grid.spacing[a];
        const double reach = std::fabs(grid.origin[a]) + double(grid.dims[a]) * s;
        // 1e15 keeps squared distances (1e30) inside float32; 2^22 voxels keep a quarter of a
        // voxel above float32's rounding step at the far end.
        if (!(s > 0) || !(reach <= 1e15) || reach / s > double(1 << 22))
            throw InputError(name, fmt::format("grid coordinates reach {:.3g} along axis {} with a "
                                               "voxel size of {:.3g}: too large to be kept in "
                                               "the model's float32 coordinates",
                                               reach, a, s));
    }
    const uint64_t need = estimateBuildBytes(grid), budget = memoryBudget();
    if (need <= budget)
        return;
    throw InputError(name, fmt::format("a {}x{}x{} grid needs about {} MiB to build, more than "
                                       "the {} MiB allowed (--max-memory)",
                                       grid.dims[0], grid.dims[1], grid.dims[2],
                                       need == UINT64_MAX ? std::string("unbounded")
                                                          : std::to_string(need >> 20),
                                       budget >> 20));
}

} // namespace k10

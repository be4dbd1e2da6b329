#include "k10/preprocess/medial_axis.hpp"

#include <algorithm>
#include <limits>

#include "k10/parallel_for.hpp"
#include "k10/preprocess/distance_transform.hpp"

namespace k10 {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBlock = 16;
} // namespace

MedialBalls reducedMedialAxis(const GridGeometry& g, const std::vector<float>& dt) {
    const int nx = int(g.dims[0]), ny = int(g.dims[1]), nz = int(g.dims[2]);
    const size_t count = g.voxelCount();
    // power[q] = min over sites p of |q - p|^2 - DT(p) (negative where q is covered), label[q] =
    // voxel index of the minimising site; computed axis by axis, carrying labels along.
    std::vector<float> power(count);
    std::vector<uint32_t> label(count);
    constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

    auto pass = [&](int axis) {
        const int n = axis == 0 ? nx : (axis == 1 ? ny : nz);
        const double w = g.spacing[size_t(axis)];
        const size_t stride = axis == 0 ? 1 : (axis == 1 ? size_t(nx) : size_t(nx) * size_t(ny));
        // Lines along `axis` are addressed by a base voxel; group x-neighbouring lines in blocks
        // for the strided passes.
        const int block = axis == 0 ? 1 : kBlock;
        const size_t lines = count / size_t(n);
        const int xBlocks = axis == 0 ? 1 : (nx + kBlock - 1) / kBlock;
        const size_t tasks = axis == 0 ? lines : (lines / size_t(nx)) * size_t(xBlocks);
        parallelFor(
            tasks,
            [&](size_t begin, size_t end) {
                std::vector<double> f(static_cast<size_t>(n)), out(static_cast<size_t>(n)),
                    z(static_cast<size_t>(n) + 1);
                std::vector<int> arg(static_cast<size_t>(n)), v(static_cast<size_t>(n));
                std::vector<uint32_t> lab(static_cast<size_t>(n));
                for (size_t task = begin; task < end; ++task) {
                    size_t base;
                    int bw;
                    if (axis == 0) {
                        base = task * size_t(nx);
                        bw = 1;
                    } else {
                        const size_t outer = task / size_t(xBlocks);
                        const int x0 = int(task % size_t(xBlocks)) * kBlock;
                        bw = std::min(block, nx - x0);
                        base = axis == 1 ? outer * size_t(nx) * size_t(ny) + size_t(x0)
                                         : outer * size_t(nx) + size_t(x0);
                    }
                    for (int b = 0; b < bw; ++b) {
                        const size_t lineBase = base + size_t(b);
                        for (int t = 0; t < n; ++t) {
                            const size_t q = lineBase + size_t(t) * stride;
                            if (axis == 0) {
                                const float d = dt[q];
                                f[size_t(t)] = d > 0 ? -double(d) : kInf;
                            } else {
                                f[size_t(t)] = label[q] == kNone ? kInf : double(power[q]);
                            }
                            if (axis != 0)
                                lab[size_t(t)] = label[q];
                        }
                        lowerEnvelope(f.data(), n, w, out.data(), arg.data(), v.data(), z.data());
                        for (int t = 0; t < n; ++t) {
                            const size_t q = lineBase + size_t(t) * stride;
                            const int a = arg[size_t(t)];
                            if (a < 0) {
                                power[q] = std::numeric_limits<float>::infinity();
                                label[q] = kNone;
                                continue;
                            }
                            power[q] = float(out[size_t(t)]);
                            label[q] = axis == 0 ? uint32_t(lineBase + size_t(a)) : lab[size_t(a)];
                        }
                    }
                }
            },
            axis == 0 ? 64 : 4);
    };
    pass(0);
    pass(1);
    pass(2);

    // The labels of object voxels are the reduced medial axis. Counting the voxels each site
    // labels (its power cell) gives them sorted and free of duplicates without a sort, and the
    // cell sizes order the minimality filter. The power buffer is free by now.
    power = {};
    std::vector<uint32_t> cell(count, 0);
    for (size_t q = 0; q < count; ++q)
        if (dt[q] > 0 && label[q] != kNone)
            ++cell[label[q]];
    MedialBalls balls;
    for (size_t p = 0; p < count; ++p)
        if (cell[p]) {
            balls.centre.push_back(uint32_t(p));
            balls.squaredRadius.push_back(dt[p]);
            balls.cellVoxels.push_back(cell[p]);
        }
    return balls;
}

} // namespace k10

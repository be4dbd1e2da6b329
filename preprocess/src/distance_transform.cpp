#include "k10/preprocess/distance_transform.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "k10/parallel_for.hpp"

namespace k10 {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kBlock = 16; // columns gathered together so strided passes use whole cache lines
} // namespace

void lowerEnvelope(const double* f, int n, double w, double* out, int* arg, int* v, double* z) {
    const double w2 = w * w;
    int k = -1;
    for (int q = 0; q < n; ++q) {
        if (f[q] == kInf)
            continue;
        const double fq = f[q] + w2 * double(q) * double(q);
        double s = -kInf;
        while (k >= 0) {
            const int p = v[k];
            const double fp = f[p] + w2 * double(p) * double(p);
            // Abscissa where the parabolas of p and q meet, in grid units.
            s = (fq - fp) / (2.0 * w2 * double(q - p));
            if (s > z[k])
                break;
            --k;
        }
        ++k;
        v[k] = q;
        z[k] = (k == 0) ? -kInf : s;
    }
    if (k < 0) {
        for (int i = 0; i < n; ++i) {
            out[i] = kInf;
            arg[i] = -1;
        }
        return;
    }
    z[k + 1] = kInf;
    int j = 0;
    for (int i = 0; i < n; ++i) {
        while (z[j + 1] < double(i))
            ++j;
        const int p = v[j];
        const double d = double(i - p) * w;
        out[i] = f[p] + d * d;
        arg[i] = p;
    }
}

std::vector<float> squaredDistanceTransform(const BinaryVolume& vol) {
    const auto& g = vol.grid;
    const int nx = int(g.dims[0]), ny = int(g.dims[1]), nz = int(g.dims[2]);
    const double sx = g.spacing[0], sy = g.spacing[1], sz = g.spacing[2];
    // Intermediate passes stay in double so the result is the correctly rounded minimum; the
    // final value is rounded towards zero, so a ball {q : |q-p|^2 < DT(p)} never reaches a
    // background voxel centre.
    std::vector<double> work(g.voxelCount());
    std::vector<float> dt(g.voxelCount());

    // Pass 1, along x: distance to the nearest background voxel of the row (two scans).
    parallelFor(
        size_t(ny) * size_t(nz),
        [&](size_t begin, size_t end) {
            for (size_t row = begin; row < end; ++row) {
                const uint8_t* in = vol.inside.data() + row * size_t(nx);
                double* out = work.data() + row * size_t(nx);
                int last = -1; // virtual background just before the row
                std::vector<int> dist(static_cast<size_t>(nx));
                for (int i = 0; i < nx; ++i) {
                    if (!in[i])
                        last = i;
                    dist[size_t(i)] = i - last;
                }
                last = nx; // virtual background just after the row
                for (int i = nx - 1; i >= 0; --i) {
                    if (!in[i])
                        last = i;
                    const int d = std::min(dist[size_t(i)], last - i);
                    const double p = double(d) * sx;
                    out[i] = in[i] ? p * p : 0.0;
                }
            }
        },
        64);

    // Passes 2 and 3, along y then z: lower envelopes of columns gathered in blocks of x.
    auto columnPass = [&](int axis) {
        const int n = axis == 1 ? ny : nz;
        const double w = axis == 1 ? sy : sz;
        const size_t stride = axis == 1 ? size_t(nx) : size_t(nx) * size_t(ny);
        const int outer = axis == 1 ? nz : ny; // the other axis
        const size_t outerStride = axis == 1 ? size_t(nx) * size_t(ny) : size_t(nx);
        const int xBlocks = (nx + kBlock - 1) / kBlock;
        parallelFor(
            size_t(outer) * size_t(xBlocks),
            [&](size_t begin, size_t end) {
                std::vector<double> f(static_cast<size_t>(n) * kBlock), out(static_cast<size_t>(n)),
                    z(static_cast<size_t>(n) + 1);
                std::vector<int> arg(static_cast<size_t>(n)), v(static_cast<size_t>(n));
                for (size_t task = begin; task < end; ++task) {
                    const int o = int(task / size_t(xBlocks));
                    const int x0 = int(task % size_t(xBlocks)) * kBlock;
                    const int bw = std::min(kBlock, nx - x0);
                    const size_t offset = size_t(o) * outerStride + size_t(x0);
                    double* base = work.data() + offset;
                    float* final = dt.data() + offset;
                    for (int t = 0; t < n; ++t) {
                        const double* src = base + size_t(t) * stride;
                        // Every voxel of the column is a site (background ones with value 0).
                        for (int b = 0; b < bw; ++b)
                            f[size_t(b) * size_t(n) + size_t(t)] = src[b];
                    }
                    for (int b = 0; b < bw; ++b) {
                        double* col = f.data() + size_t(b) * size_t(n);
                        lowerEnvelope(col, n, w, out.data(), arg.data(), v.data(), z.data());
                        for (int t = 0; t < n; ++t) {
                            // The planes just outside the grid are background too.
                            const double border = double(std::min(t + 1, n - t)) * w;
                            const double d = std::min(out[size_t(t)], border * border);
                            const size_t at = size_t(t) * stride + size_t(b);
                            if (axis == 1) {
                                base[at] = d;
                            } else {
                                float r = float(d);
                                if (double(r) > d)
                                    r = std::nextafter(r, 0.0f);
                                final[at] = r;
                            }
                        }
                    }
                }
            },
            4);
    };
    if (ny > 0 && nz > 0 && nx > 0) {
        columnPass(1);
        columnPass(2);
    }
    return dt;
}

} // namespace k10

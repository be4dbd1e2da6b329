#pragma once
// Small voxel shapes for the graph / pyramid / relaxation tests, and the skeleton stage run on
// them (EDT -> reduced medial axis -> minimal cover), so the tests see realistic minimal balls.
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/skeleton/distance_transform.hpp"
#include "k10/preprocess/skeleton/medial_axis.hpp"
#include "k10/preprocess/skeleton/minimal_ball_cover.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10::testshapes {

inline BinaryVolume fromPredicate(int nx, int ny, int nz,
                                  const std::function<bool(double, double, double)>& in) {
    GridGeometry g;
    g.dims = {nx, ny, nz};
    BinaryVolume v(g);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                v.at(i, j, k) = in(i, j, k) ? 1 : 0;
    return v;
}

inline double torusDist(double x, double y, double z, double cx, double cy, double cz, double R) {
    const double q = std::sqrt((x - cx) * (x - cx) + (y - cy) * (y - cy)) - R;
    return std::sqrt(q * q + (z - cz) * (z - cz));
}

inline BinaryVolume torus(double scale = 1.0) {
    const int n = int(40 * scale), h = int(18 * scale);
    const double c = (n - 1) / 2.0, cz = (h - 1) / 2.0;
    return fromPredicate(n, n, h, [&](double x, double y, double z) {
        return torusDist(x, y, z, c, c, cz, 12 * scale) < 5 * scale;
    });
}

inline BinaryVolume genus2() {
    return fromPredicate(64, 36, 18, [](double x, double y, double z) {
        return torusDist(x, y, z, 19, 17.5, 8.5, 11) < 4.5 ||
               torusDist(x, y, z, 44, 17.5, 8.5, 11) < 4.5;
    });
}

inline BinaryVolume sphere() {
    return fromPredicate(30, 30, 30, [](double x, double y, double z) {
        return (x - 14.5) * (x - 14.5) + (y - 14.5) * (y - 14.5) + (z - 14.5) * (z - 14.5) <
               12.0 * 12.0;
    });
}

inline BinaryVolume hollow() {
    return fromPredicate(34, 34, 34, [](double x, double y, double z) {
        const double d2 =
            (x - 16.5) * (x - 16.5) + (y - 16.5) * (y - 16.5) + (z - 16.5) * (z - 16.5);
        return d2 < 14.0 * 14.0 && d2 >= 7.0 * 7.0;
    });
}

// A random union of closed tubes (rings with random centre, orientation and size), kept at least
// 3 voxels apart, so b0 = b1 = number of rings. (Tubes that cross at grazing angles make
// sub-voxel pockets and tunnels on the grid that no union of balls reproduces, so they are not
// used here.)
inline BinaryVolume randomRings(unsigned seed, int rings) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    struct Ring {
        double c[3], n[3], R, r;
    };
    std::vector<Ring> placed;
    const int size = 64;
    auto ringDist = [](const Ring& g, double x, double y, double z) {
        const double p[3] = {x - g.c[0], y - g.c[1], z - g.c[2]};
        const double h = p[0] * g.n[0] + p[1] * g.n[1] + p[2] * g.n[2];
        const double q[3] = {p[0] - h * g.n[0], p[1] - h * g.n[1], p[2] - h * g.n[2]};
        const double rho = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) - g.R;
        return std::sqrt(rho * rho + h * h) - g.r;
    };
    for (int attempt = 0; attempt < 2000 && int(placed.size()) < rings; ++attempt) {
        Ring g;
        g.R = 7 + 5 * u(rng);
        g.r = 3 + 1.5 * u(rng);
        for (int a = 0; a < 3; ++a)
            g.c[a] = g.R + g.r + 2 + u(rng) * (size - 2 * (g.R + g.r + 2));
        double n2 = 0;
        for (int a = 0; a < 3; ++a) {
            g.n[a] = u(rng) - 0.5;
            n2 += g.n[a] * g.n[a];
        }
        for (int a = 0; a < 3; ++a)
            g.n[a] /= std::sqrt(n2);
        bool clear = true;
        // Sample the new ring's core circle against the surfaces of the placed ones.
        for (const Ring& o : placed)
            for (int s = 0; s < 64 && clear; ++s) {
                const double t = 6.283185307 * s / 64;
                double e1[3] = {g.n[1], -g.n[0], 0};
                if (std::abs(g.n[2]) > 0.9) {
                    e1[0] = 0;
                    e1[1] = g.n[2];
                    e1[2] = -g.n[1];
                }
                const double l = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
                for (double& v : e1)
                    v /= l;
                const double e2[3] = {g.n[1] * e1[2] - g.n[2] * e1[1],
                                      g.n[2] * e1[0] - g.n[0] * e1[2],
                                      g.n[0] * e1[1] - g.n[1] * e1[0]};
                const double x = g.c[0] + g.R * (std::cos(t) * e1[0] + std::sin(t) * e2[0]);
                const double y = g.c[1] + g.R * (std::cos(t) * e1[1] + std::sin(t) * e2[1]);
                const double z = g.c[2] + g.R * (std::cos(t) * e1[2] + std::sin(t) * e2[2]);
                if (ringDist(o, x, y, z) < g.r + 3)
                    clear = false;
            }
        if (clear)
            placed.push_back(g);
    }
    return fromPredicate(size, size, size, [&](double x, double y, double z) {
        for (const Ring& g : placed)
            if (ringDist(g, x, y, z) < 0)
                return true;
        return false;
    });
}

// The minimal balls of a volume (what the skeleton stage hands to the pyramid).
inline BallSet minimalBalls(const BinaryVolume& v) {
    const std::vector<float> dt = squaredDistanceTransform(v);
    const MedialBalls mb = reducedMedialAxis(v.grid, dt);
    const std::vector<uint32_t> keep = minimalBallCover(v.grid, mb);
    BallSet balls;
    const auto& d = v.grid.dims;
    for (uint32_t s : keep) {
        const uint32_t idx = mb.centre[s];
        const int64_t i = idx % d[0], j = (idx / d[0]) % d[1], k = idx / (d[0] * d[1]);
        const Vec3 c = v.grid.voxelCentre(i, j, k);
        balls.push(float(c.x), float(c.y), float(c.z), std::sqrt(mb.squaredRadius[s]));
    }
    return balls;
}

} // namespace k10::testshapes

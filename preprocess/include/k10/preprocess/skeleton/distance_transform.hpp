#pragma once
// Exact squared Euclidean distance transform (Saito-Toriwaki / Meijster separable scheme): one
// linear-time lower-envelope pass per axis, physical (anisotropic) spacing, threaded over rows.
// Everything outside the grid counts as background, so balls never leave the grid.
#include <vector>

#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

// For every object voxel, the squared physical distance to the nearest background voxel centre
// (0 on background): the exact minimum of the double expressions ((dx sx)^2 + (dy sy)^2) +
// (dz sz)^2, rounded towards zero to float. Peak memory: the output plus a few per-thread rows.
std::vector<float> squaredDistanceTransform(const BinaryVolume& volume);

// Lower envelope of the parabolas f[i] + ((u - pos[i]) * w)^2 over `count` sites at increasing
// positions pos[i] (all finite), evaluated at u = 0 .. n-1: best[u] = the index of the minimising
// site (of the two envelope neighbours around u, the smaller exact value). Linear time. Scratch v
// and z must hold count and count + 1 entries.
void lowerEnvelopeOfSites(const int* pos, const double* f, int count, double w2, int n, int* v,
                          double* z, int* best);

} // namespace k10

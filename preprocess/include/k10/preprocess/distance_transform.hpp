#pragma once
// Exact squared Euclidean distance transform (Saito-Toriwaki / Meijster separable scheme): one
// linear-time lower-envelope pass per axis, physical (anisotropic) spacing, threaded over rows.
// Everything outside the grid counts as background, so balls never leave the grid.
#include <vector>

#include "k10/binary_volume.hpp"

namespace k10 {

// For every object voxel, the squared physical distance to the nearest background voxel centre
// (0 on background). Values are computed in double and stored as float.
std::vector<float> squaredDistanceTransform(const BinaryVolume& volume);

// Lower envelope of the parabolas f[s] + ((i - s) * w)^2 over the sites s with f[s] < +inf:
// out[i] = min over s, arg[i] = the minimising s (-1 if there is no site). Linear time.
// Scratch buffers v (int) and z (double) must hold n and n + 1 entries.
void lowerEnvelope(const double* f, int n, double w, double* out, int* arg, int* v, double* z);

} // namespace k10

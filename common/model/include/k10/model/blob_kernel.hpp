#pragma once
// The compact blend kernel of DESIGN.md (POV-Ray's `blob` field):
//   f_i(p) = s_i (1 - d^2 / R_i^2)^2  for d < R_i, 0 beyond, with R_i = k r_i;
// the surface is f = sum_i f_i = epsilon. Along a ray each term is a quartic polynomial in t.
#include <cmath>

namespace k10 {

inline double blobKernel(double d2, double R2, double strength) {
    if (d2 >= R2)
        return 0.0;
    const double u = 1.0 - d2 / R2;
    return strength * u * u;
}

// Radius of the surface of one isolated ball (support R, strength s) at iso-value eps; 0 when the
// ball alone never reaches eps.
inline double isolatedBlobRadius(double R, double strength, double eps) {
    if (!(strength > eps))
        return 0.0;
    return R * std::sqrt(1.0 - std::sqrt(eps / strength));
}

} // namespace k10

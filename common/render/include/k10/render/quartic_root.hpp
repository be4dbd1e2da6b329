#pragma once
// Exact isolation of the first root of a quartic on an interval, used by the ray tracer on each
// span where the set of active kernels is constant. Bernstein form + subdivision: the control
// polygon bounds the polynomial (convex hull), and a polygon with one sign change brackets
// exactly one root, which is then polished by safeguarded Newton. Nothing is sampled, so thin
// parts cannot be stepped over.

namespace k10 {

// p(tau) = c[0] + c[1] tau + ... + c[4] tau^4 on [0, width]. Returns true and the smallest
// tau in [0, width] with p(tau) >= 0 crossing from below (p(0) <= 0 is the caller's case;
// p(0) >= 0 returns 0). `tolerance` is the absolute precision wanted on tau.
bool firstQuarticRoot(const double c[5], double width, double tolerance, double& root);

} // namespace k10

#pragma once
// Per-ball strengths for a wide blend (issue 14 item 2). With one strength for every ball, a
// kernel whose supports reach well past the balls swells where many overlap and the IoU falls;
// the near-union kernel that keeps the IoU shows every ball as a bead. Fitting the strengths
// lets a wide kernel follow the object: the blend field should equal eps on the reference
// surface, so the strengths s solve the regularised linear least squares
//   min  sum_j w_j (sum_i s_i phi_i(p_j) - eps)^2 + lambda^2 sum_i (s_i - 1)^2
// over area-weighted points p_j of the reference (phi_i the unit-strength kernel of ball i), by
// conjugate gradients on the normal equations; s is then kept in [minStrength, maxStrength].
// The regulariser pulls a ball no surface point sees back to strength 1.
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"

namespace k10 {

struct StrengthFitOptions {
    size_t maxPoints = 120000;    // reference points used (area-weighted triangle centroids)
    double regularisation = 0.03; // lambda^2 as a share of the mean diagonal of A^T A
    int iterations = 30;
    int rounds = 3; // active-set rounds for the bounds
    float minStrength = 0.002f, maxStrength = 20.0f;
};

// Points on the reference with their weights (triangle centroids, weight = area), at most
// maxPoints by a fixed stride: computed once per build.
struct SurfacePoints {
    std::vector<Vec3> p;
    std::vector<double> w;
};
SurfacePoints surfacePointsOf(const ReferenceSurface& reference, size_t maxPoints);

// The balls with fitted strengths (centres and radii unchanged).
BallSet fitStrengths(const BallSet& balls, double radiusFactor, double threshold,
                     const SurfacePoints& points, const StrengthFitOptions& options = {});

} // namespace k10

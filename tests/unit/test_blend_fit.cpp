// Blend fit: the fitted (k, eps) beats the defaults and reaches a high IoU; the threshold search
// finds the exact optimum of a known field.
#include <doctest/doctest.h>

#include "k10/preprocess/pyramid/blend_fit.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

TEST_CASE("best threshold of a radial field") {
    // Field = 1 - r/20 around the centre of a sphere of radius 10: eps = 0.5 gives IoU 1.
    const BinaryVolume obj =
        testshapes::fromPredicate(32, 32, 32, [](double x, double y, double z) {
            return (x - 16) * (x - 16) + (y - 16) * (y - 16) + (z - 16) * (z - 16) < 100.0;
        });
    std::vector<float> field(obj.inside.size());
    for (int k = 0; k < 32; ++k)
        for (int j = 0; j < 32; ++j)
            for (int i = 0; i < 32; ++i) {
                const double r = std::sqrt(
                    double((i - 16) * (i - 16) + (j - 16) * (j - 16) + (k - 16) * (k - 16)));
                field[obj.grid.index(i, j, k)] = float(std::max(0.0, 1.0 - r / 20.0));
            }
    double eps = 0;
    const double iou = bestThreshold(obj, field, &eps);
    CHECK(iou == 1.0);
    CHECK(eps > 0.49);
    CHECK(eps < 0.52);
}

TEST_CASE("fitted blend beats the default kernel") {
    const BinaryVolume v = testshapes::torus();
    const BallSet balls = testshapes::minimalBalls(v);
    const BlendFit fit = fitBlend(v, balls);
    CHECK(fit.kernel.fitted);
    PotentialGrid def(v, 1.85, 0.5);
    def.build(balls);
    PotentialGrid fitted(v, fit.kernel.radiusFactor, fit.kernel.threshold);
    fitted.build(balls);
    CHECK(fitted.iou() == doctest::Approx(fit.iou).epsilon(1e-3));
    CHECK(fitted.iou() > def.iou());
    CHECK(fitted.iou() > 0.95);
}

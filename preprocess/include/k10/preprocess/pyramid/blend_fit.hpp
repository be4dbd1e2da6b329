#pragma once
// Fit of the blend parameters (k, epsilon) of DESIGN.md's kernel to the object by measured IoU.
// For a given k the field is computed once; the best epsilon then follows exactly from the
// cumulative histograms of the field over object and background voxels (IoU(eps) =
// TP(eps) / (|object| + FP(eps))). k itself is searched by a coarse scan and a golden-section
// refinement, as IoU(k) is unimodal in practice.
#include "k10/model/ball_set.hpp"
#include "k10/model/model.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

struct BlendFit {
    BlendKernel kernel;
    double iou = 0;
    int evaluations = 0;
};

BlendFit fitBlend(const BinaryVolume& object, const BallSet& balls, double kMin = 1.0,
                  double kMax = 2.0);

// The IoU of a ball set's blend as a function of (k, eps), on the same voxel samples fitBlend
// uses: one field evaluation per k gives the IoU of every eps in [0.05, 0.95] (binned).
class BlendSampler {
  public:
    explicit BlendSampler(const BinaryVolume& object);
    ~BlendSampler();
    BlendSampler(const BlendSampler&) = delete;
    BlendSampler& operator=(const BlendSampler&) = delete;

    struct Curve {
        std::vector<double> tp, fp; // weighted samples with field >= the bin's lower edge
        double objTotal = 0;
        double bestEps = 0.5, bestIou = 0;
        double iouAt(double eps) const;
    };
    Curve sample(const BallSet& balls, double k) const;

  private:
    struct Samples;
    const BinaryVolume& object_;
    Samples* samples_;
};

// Best epsilon in [0.05, 0.95] for a sampled field; returns the IoU it reaches.
double bestThreshold(const BinaryVolume& object, const std::vector<float>& field, double* eps);

} // namespace k10

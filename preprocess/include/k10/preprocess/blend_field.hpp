#pragma once
// The exact blend field of one level, f(p) = sum_i s_i (1 - d_i^2 / R_i^2)^2 with R_i = k r_i
// (DESIGN.md's kernel, as the renderer evaluates it), for the outputs that sample or mesh the
// blend surface f = eps: whole lattice slices by splatting, and point values and analytic
// gradients from a bounding volume hierarchy over the supports. A slice sums the balls in index
// order, so a sample gets the same bits as a brute-force loop over all balls in that order.
#include <cstdint>
#include <vector>

#include "k10/ball_bvh.hpp"
#include "k10/ball_set.hpp"
#include "k10/vec3.hpp"

namespace k10 {

class BlendField {
  public:
    BlendField(const BallSet& balls, double radiusFactor, double threshold);

    double threshold() const { return eps_; }
    size_t size() const { return cx_.size(); }
    // Box of all supports (empty box when there are no balls).
    Vec3 supportMin() const { return lo_; }
    Vec3 supportMax() const { return hi_; }

    // Adds to out[i + nx * j] the field at (x0 + i * sx, y0 + j * sy, z) (out starts at 0).
    void sampleSlice(double z, double x0, double y0, double sx, double sy, int64_t nx, int64_t ny,
                     double* out) const;
    // Signs only, for meshing: g = f - eps, except 1 where the sample lies in some ball's core
    // (where that ball alone reaches eps), which is not summed. core: nx * ny scratch bytes.
    void sampleSliceSigns(double z, double x0, double y0, double sx, double sy, int64_t nx,
                          int64_t ny, double* g, uint8_t* core) const;
    // Balls whose support meets the box [lo, hi], in the hierarchy's (fixed) order.
    void ballsNear(const Vec3& lo, const Vec3& hi, std::vector<uint32_t>& ids) const;
    // The balls of `ids` whose support meets the box [lo, hi], in the same order.
    void keepNear(const std::vector<uint32_t>& ids, const Vec3& lo, const Vec3& hi,
                  std::vector<uint32_t>& kept) const;
    // Field and its gradient at p from the balls `ids` (which must hold every support around p).
    double valueOf(const Vec3& p, const std::vector<uint32_t>& ids) const;
    Vec3 gradientOf(const Vec3& p, const std::vector<uint32_t>& ids) const;
    // The same from all balls (a query of the hierarchy).
    double value(const Vec3& p) const;
    Vec3 gradient(const Vec3& p) const;

    // One ball's term at p (the expression every sum above uses).
    double term(size_t i, const Vec3& p) const;

  private:
    bool meets(uint32_t ball, const Vec3& lo, const Vec3& hi) const; // support vs box
    std::vector<double> cx_, cy_, cz_, r2_, s_, core2_;
    double eps_;
    Vec3 lo_, hi_;
    BallBvh bvh_;
};

} // namespace k10

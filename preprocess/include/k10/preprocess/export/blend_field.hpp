#pragma once
// The exact blend field of one level, f(p) = sum_i s_i (1 - d_i^2 / R_i^2)^2 with R_i = k r_i
// (DESIGN.md's kernel, as the renderer evaluates it), for the outputs that sample or mesh the
// blend surface f = eps: whole lattice slices by splatting, and point values and analytic
// gradients from a uniform grid of cells over the supports. A slice sums the balls in index
// order, so a sample gets the same bits as a brute-force loop over all balls in that order.
#include <array>
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/util/vec3.hpp"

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
    // Ball i's centre, squared support radius R^2 and strength.
    Vec3 centre(size_t i) const { return {cx_[i], cy_[i], cz_[i]}; }
    double support2(size_t i) const { return r2_[i]; }
    double strength(size_t i) const { return s_[i]; }

  private:
    bool meets(uint32_t ball, const Vec3& lo, const Vec3& hi) const; // support vs box
    std::vector<double> cx_, cy_, cz_, r2_, s_, core2_;
    double eps_;
    Vec3 lo_, hi_;
    // Cells of size cell_ from lo_; CSR lists of the balls whose support box meets each cell.
    double cell_ = 1;
    std::array<int64_t, 3> cells_{1, 1, 1};
    std::vector<uint32_t> cellStart_, cellBalls_;
    std::vector<int64_t> ballCellLo_; // per ball, its support box's lowest cell per axis
    int64_t cellOf(int axis, double v) const;
    template <class Fn> void forEachCell(const int64_t* lo, const int64_t* hi, Fn&& fn) const {
        for (int64_t z = lo[2]; z <= hi[2]; ++z)
            for (int64_t y = lo[1]; y <= hi[1]; ++y)
                for (int64_t x = lo[0]; x <= hi[0]; ++x)
                    fn(size_t(x + cells_[0] * (y + cells_[1] * z)));
    }
};

} // namespace k10

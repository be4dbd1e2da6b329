#pragma once
// Turning a hit into a pixel: Blinn-Phong with a key and a fill light (by default both fixed to
// the camera, so every view is lit the same way; the key may be a headlight or come from a world
// direction), a plain or gradient background, sRGB-like gamma. Pure function of its
// inputs, so images are the same bytes whatever thread renders them.
#include <cstdint>

#include "k10/render/ray_tracer.hpp"
#include "k10/view/camera.hpp"
#include "k10/view/palette.hpp"

namespace k10 {

// The lights and colours of one frame (LookSpec), set up once per tile.
class Lighting {
  public:
    // reference: the field look.colourBy == LevelError colours by (else unused; may be null then).
    Lighting(const Camera& cam, const LookSpec& look, const ReferenceDistance* reference = nullptr);
    // Colour of a hit seen along unit direction `dir`.
    Rgb8 shade(const Vec3& dir, const RayHit& hit) const;
    // Colour of a missed ray in row y of the frame (a plain colour or a vertical gradient).
    Rgb8 background(int y) const;

  private:
    LookSpec look_;
    Vec3 key_, fill_; // unit, from the surface towards the lights
    bool headlight_ = false;
    double albedo_[3];
    int height_ = 1;
    const ReferenceDistance* reference_ = nullptr; // colouring by level error when set
    Vec3 eye_;
    double voxel_ = 1; // the finest spacing of the model, the ramp's unit
};

// Colour of a hit seen along unit direction `dir` from camera `cam`, in the default look.
Rgb8 shadeHit(const Camera& cam, const Vec3& dir, const RayHit& hit);

// A linear intensity as a byte, gamma 2.2: round(255 * clamp(v, 0, 1)^(1/2.2)). encodeGamma
// gives exactly encodeGammaByPow's bytes from a table.
uint8_t encodeGamma(double linear);
uint8_t encodeGammaByPow(double linear);

} // namespace k10

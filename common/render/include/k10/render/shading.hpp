#pragma once
// Turning a hit into a pixel: Blinn-Phong with a key and a fill light fixed to the camera (so
// every view is lit the same way), a plain background, sRGB-like gamma. Pure function of its
// inputs, so images are the same bytes whatever thread renders them.
#include <cstdint>

#include "k10/render/ray_tracer.hpp"
#include "k10/view/camera.hpp"
#include "k10/view/palette.hpp"

namespace k10 {

// Colour of a hit seen along unit direction `dir` from camera `cam`.
Rgb8 shadeHit(const Camera& cam, const Vec3& dir, const RayHit& hit);

// A linear intensity as a byte, gamma 2.2: round(255 * clamp(v, 0, 1)^(1/2.2)). encodeGamma
// gives exactly encodeGammaByPow's bytes from a table.
uint8_t encodeGamma(double linear);
uint8_t encodeGammaByPow(double linear);

} // namespace k10

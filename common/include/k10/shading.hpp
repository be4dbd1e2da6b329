#pragma once
// Turning a hit into a pixel: Blinn-Phong with a key and a fill light fixed to the camera (so
// every view is lit the same way), a plain background, sRGB-like gamma. Pure function of its
// inputs, so images are the same bytes whatever thread renders them.
#include <array>
#include <cstdint>

#include "k10/camera.hpp"
#include "k10/ray_tracer.hpp"

namespace k10 {

using Rgb8 = std::array<uint8_t, 3>;

inline constexpr Rgb8 kBackground{41, 44, 52};

// Colour of a hit seen along unit direction `dir` from camera `cam`.
Rgb8 shadeHit(const Camera& cam, const Vec3& dir, const RayHit& hit);

// A linear intensity as a byte, gamma 2.2: round(255 * clamp(v, 0, 1)^(1/2.2)). encodeGamma
// gives exactly encodeGammaByPow's bytes from a table.
uint8_t encodeGamma(double linear);
uint8_t encodeGammaByPow(double linear);

} // namespace k10

#pragma once
// The colours every renderer of a K10 scene agrees on (the ray tracer's shading and the POV-Ray
// export), kept apart from the ray tracer so that exporters need not link it.
#include <array>
#include <cstdint>

namespace k10 {

using Rgb8 = std::array<uint8_t, 3>;

// Background of a shaded image, gamma-encoded.
inline constexpr Rgb8 kBackground{41, 44, 52};

} // namespace k10

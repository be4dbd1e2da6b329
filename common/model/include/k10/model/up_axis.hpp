#pragma once
// Which world axis is "up" for an object: the convention of its input (meshes such as the bunny
// are y-up; volumes and the built-in shapes are z-up). The model records it (Model::upAxis, as
// its code), the cameras orbit around it (k10/view/camera.hpp), --up overrides it.
#include <cstdint>
#include <string>

namespace k10 {

enum class UpAxis : uint8_t { Z = 0, Y = 1, X = 2, NegZ = 3, NegY = 4, NegX = 5 };
inline constexpr uint8_t kUpAxisCount = 6;

// "z", "y", "x", "-z", "-y", "-x".
const char* upAxisName(UpAxis axis);
// The inverse of upAxisName; false for any other text.
bool upAxisFromName(const std::string& text, UpAxis& axis);
// Throws InputError naming `what` for a code outside 0..5.
UpAxis upAxisFromCode(unsigned code, const std::string& what);

} // namespace k10

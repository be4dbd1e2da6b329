#pragma once
// An indexed triangle mesh in the mesh's own units. Readers fan-triangulate polygons.
#include <array>
#include <cstdint>
#include <vector>

#include "k10/util/vec3.hpp"

namespace k10 {

struct TriangleMesh {
    std::vector<Vec3> vertices;
    std::vector<std::array<uint32_t, 3>> triangles;
};

} // namespace k10

#pragma once
// Closed triangulated iso-surfaces of a sampled scalar field by marching tetrahedra: every lattice
// cube is cut into the six tetrahedra of its main diagonal (Kuhn's triangulation, which agrees on
// shared faces), so there is no ambiguous case and the result is a watertight, consistently
// oriented 2-manifold whenever the field is negative on the lattice's boundary. Samples with
// g >= 0 are inside. One vertex per crossed lattice edge (welded by the edge), numbered in edge
// order, so the mesh is the same on any thread count.
#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "k10/util/vec3.hpp"

namespace k10 {

struct SampleLattice {
    Vec3 origin;
    std::array<double, 3> step{1, 1, 1};
    std::array<int64_t, 3> dims{0, 0, 0};
    Vec3 point(int64_t i, int64_t j, int64_t k) const {
        return {origin.x + double(i) * step[0], origin.y + double(j) * step[1],
                origin.z + double(k) * step[2]};
    }
};

struct SurfaceMesh {
    std::vector<Vec3> vertices, normals;            // normals: unit, outward
    std::vector<std::array<uint32_t, 3>> triangles; // counter-clockwise seen from outside
    double area() const;
};

struct IsoSurfaceSource {
    // Fills g at the dims[0] x dims[1] samples of slice k (x fastest); g >= 0 is inside.
    std::function<void(int64_t k, double* g)> sample;
    // Places the vertex of a crossed edge from `in` (g >= 0) to `out` (g < 0), with its outward
    // unit normal. Called concurrently for different edges.
    std::function<void(const Vec3& in, const Vec3& out, Vec3& position, Vec3& normal)> place;
};

// Thrown when the mesh would exceed maxTriangles (nothing else is left allocated).
struct MeshTooLarge : std::runtime_error {
    using std::runtime_error::runtime_error;
};

SurfaceMesh extractIsoSurface(const SampleLattice& lattice, const IsoSurfaceSource& source,
                              size_t maxTriangles);

} // namespace k10

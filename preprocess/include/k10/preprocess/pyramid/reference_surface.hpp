#pragma once
// The surface a level's blend is compared with (DESIGN.md ndev_*, area_ratio): the input mesh for
// mesh inputs, else the iso-surface 0.5 of the object smoothed by a Gaussian of sigma = 1 voxel
// (per axis, in voxels). Indexed by a bounding-box hierarchy for exact nearest-point queries.
#include <cstdint>
#include <vector>

#include "k10/preprocess/io/triangle_mesh.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

class ReferenceSurface {
  public:
    static ReferenceSurface fromMesh(const TriangleMesh& mesh);
    static ReferenceSurface fromVolume(const BinaryVolume& object);

    double area() const { return area_; }
    size_t triangleCount() const { return tris_.size(); }
    const TriangleMesh& mesh() const { return mesh_; }

    // The nearest point of the surface to p: its triangle and the squared distance.
    struct Nearest {
        uint32_t triangle = 0;
        double distance2 = 0;
        Vec3 point;
    };
    Nearest nearest(const Vec3& p) const;
    // The same answer, the search bounded from the start by a triangle that is likely near (the
    // answer of a query close by): faster for coherent queries.
    Nearest nearest(const Vec3& p, uint32_t hint) const;
    // Unit normal of a triangle (as the mesh orients it).
    Vec3 normal(uint32_t triangle) const { return normals_[triangle]; }

  private:
    explicit ReferenceSurface(TriangleMesh mesh);
    TriangleMesh mesh_;
    std::vector<std::array<uint32_t, 3>> tris_; // non-degenerate triangles
    std::vector<Vec3> normals_;
    double area_ = 0;
    // Bounding-box hierarchy over tris_: a node is a leaf of triangles order_[first, first +
    // count) when count > 0, else its children are nodes first and first + 1.
    struct Node {
        Vec3 lo, hi;
        uint32_t first = 0, count = 0;
    };
    std::vector<Node> nodes_;
    std::vector<uint32_t> order_;
};

} // namespace k10

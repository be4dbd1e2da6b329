#pragma once
// Fast generalized winding numbers (Barill et al. 2018): a BVH over the triangles whose nodes carry
// a second-order far-field expansion of their solid angle; near triangles are summed exactly with
// the Van Oosterom-Strackee formula. Queries are thread-safe.
#include <cstdint>
#include <vector>

#include "k10/preprocess/io/triangle_mesh.hpp"

namespace k10 {

// Exact winding number contribution of one triangle (solid angle / 4 pi) seen from q.
double triangleWindingNumber(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& q);

class WindingNumberTree {
  public:
    // beta: a node is expanded when its distance exceeds beta times its radius (accuracy knob).
    explicit WindingNumberTree(const TriangleMesh& mesh, double beta = 2.0);
    double evaluate(const Vec3& q) const;
    size_t nodeCount() const { return nodes_.size(); }

  private:
    // Traversal data is kept apart from the expansion coefficients, which are read only for the
    // nodes a query accepts: the hot array stays small in cache.
    struct Node {
        double centre[3];      // area-weighted centroid, expansion point
        double radius2;        // (beta * radius)^2: expand beyond this squared distance
        uint32_t first, count; // triangle range covered by the node
        uint32_t right;        // second child (the first is the next node); 0 for leaves
    };
    struct Expansion {
        double area[3]; // order 0: sum of vector areas
        double m[9];    // order 1: sum of n_i * int (x - centre)_j dA, row-major
        double traceM;
        double u[3], v[3]; // order 2 contractions: u_k = C_iik, v_i = C_ijj
        double c[18];      // order 2: C_ijk = n_i int (x-p)_j (x-p)_k dA, jk symmetric (6 per i)
    };
    uint32_t build(uint32_t first, uint32_t count, std::vector<double>& centroids);
    void computeExpansion(Node& node, Expansion& e) const;

    double beta_;
    std::vector<Node> nodes_;
    std::vector<Expansion> expansions_;
    // Triangles in BVH order, as SoA of their vertex coordinates.
    std::vector<double> ax_, ay_, az_, bx_, by_, bz_, cx_, cy_, cz_;
    std::vector<uint32_t> order_;
};

} // namespace k10

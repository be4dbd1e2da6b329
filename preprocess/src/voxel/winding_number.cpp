#include "k10/preprocess/voxel/winding_number.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace k10 {

namespace {
constexpr uint32_t kLeafSize = 8;
constexpr double kInv4Pi = 0.25 / std::numbers::pi;
constexpr double kInv2Pi = 0.5 / std::numbers::pi;

// Van Oosterom & Strackee (1983): tan(Omega / 2) = a.(b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b|
// + (b.c)|a|), with a, b, c the corners relative to the query point. Returns Omega / (4 pi).
inline double solidAngleOver4Pi(double ax, double ay, double az, double bx, double by, double bz,
                                double cx, double cy, double cz) {
    const double la = std::sqrt(ax * ax + ay * ay + az * az);
    const double lb = std::sqrt(bx * bx + by * by + bz * bz);
    const double lc = std::sqrt(cx * cx + cy * cy + cz * cz);
    const double det =
        ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
    const double den = la * lb * lc + (ax * bx + ay * by + az * bz) * lc +
                       (ax * cx + ay * cy + az * cz) * lb + (bx * cx + by * cy + bz * cz) * la;
    return std::atan2(det, den) * kInv2Pi;
}
} // namespace

double triangleWindingNumber(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& q) {
    return solidAngleOver4Pi(a.x - q.x, a.y - q.y, a.z - q.z, b.x - q.x, b.y - q.y, b.z - q.z,
                             c.x - q.x, c.y - q.y, c.z - q.z);
}

WindingNumberTree::WindingNumberTree(const TriangleMesh& mesh, double beta) : beta_(beta) {
    const size_t n = mesh.triangles.size();
    std::vector<double> centroids(3 * n);
    for (size_t t = 0; t < n; ++t) {
        const auto& tri = mesh.triangles[t];
        const Vec3 c =
            (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
        centroids[3 * t] = c.x;
        centroids[3 * t + 1] = c.y;
        centroids[3 * t + 2] = c.z;
    }
    order_.resize(n);
    for (size_t t = 0; t < n; ++t)
        order_[t] = uint32_t(t);
    nodes_.reserve(2 * (n / kLeafSize + 1));
    if (n > 0)
        build(0, uint32_t(n), centroids);

    for (auto* v : {&ax_, &ay_, &az_, &bx_, &by_, &bz_, &cx_, &cy_, &cz_})
        v->resize(n);
    for (size_t i = 0; i < n; ++i) {
        const auto& tri = mesh.triangles[order_[i]];
        const Vec3 &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]],
                   &c = mesh.vertices[tri[2]];
        ax_[i] = a.x, ay_[i] = a.y, az_[i] = a.z;
        bx_[i] = b.x, by_[i] = b.y, bz_[i] = b.z;
        cx_[i] = c.x, cy_[i] = c.y, cz_[i] = c.z;
    }
    expansions_.resize(nodes_.size());
    for (size_t i = 0; i < nodes_.size(); ++i)
        computeExpansion(nodes_[i], expansions_[i]);
}

uint32_t WindingNumberTree::build(uint32_t first, uint32_t count, std::vector<double>& centroids) {
    const uint32_t index = uint32_t(nodes_.size());
    nodes_.push_back(Node{});
    nodes_[index].first = first;
    nodes_[index].count = count;
    if (count <= kLeafSize)
        return index;
    // Median split of the centroids along the widest axis of their bounding box.
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t i = first; i < first + count; ++i)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], centroids[3 * order_[i] + a]);
            hi[a] = std::max(hi[a], centroids[3 * order_[i] + a]);
        }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (hi[a] - lo[a] > hi[axis] - lo[axis])
            axis = a;
    const uint32_t half = count / 2;
    auto begin = order_.begin() + first;
    std::nth_element(begin, begin + half, begin + count, [&](uint32_t p, uint32_t q) {
        const double cp = centroids[3 * p + axis], cq = centroids[3 * q + axis];
        return cp < cq || (cp == cq && p < q); // total order: the tree is deterministic
    });
    build(first, half, centroids);
    const uint32_t right = build(first + half, count - half, centroids);
    nodes_[index].right = right;
    return index;
}

void WindingNumberTree::computeExpansion(Node& node, Expansion& e) const {
    const uint32_t first = node.first, count = node.count;
    // Expansion centre: area-weighted centroid (plain centroid when all triangles are degenerate).
    double p[3] = {0, 0, 0}, plain[3] = {0, 0, 0}, wsum = 0;
    for (uint32_t i = first; i < first + count; ++i) {
        const double c[3] = {(ax_[i] + bx_[i] + cx_[i]) / 3, (ay_[i] + by_[i] + cy_[i]) / 3,
                             (az_[i] + bz_[i] + cz_[i]) / 3};
        const Vec3 n = cross(Vec3(bx_[i] - ax_[i], by_[i] - ay_[i], bz_[i] - az_[i]),
                             Vec3(cx_[i] - ax_[i], cy_[i] - ay_[i], cz_[i] - az_[i]));
        const double area = 0.5 * length(n);
        for (int a = 0; a < 3; ++a) {
            p[a] += area * c[a];
            plain[a] += c[a];
        }
        wsum += area;
    }
    for (int a = 0; a < 3; ++a)
        p[a] = wsum > 0 ? p[a] / wsum : plain[a] / double(count);
    std::fill(std::begin(e.area), std::end(e.area), 0.0);
    std::fill(std::begin(e.m), std::end(e.m), 0.0);
    std::fill(std::begin(e.c), std::end(e.c), 0.0);
    double r2 = 0;
    for (uint32_t i = first; i < first + count; ++i) {
        const double v[3][3] = {{ax_[i] - p[0], ay_[i] - p[1], az_[i] - p[2]},
                                {bx_[i] - p[0], by_[i] - p[1], bz_[i] - p[2]},
                                {cx_[i] - p[0], cy_[i] - p[1], cz_[i] - p[2]}};
        double s[3];
        for (int a = 0; a < 3; ++a)
            s[a] = v[0][a] + v[1][a] + v[2][a];
        for (const auto& w : v)
            r2 = std::max(r2, w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        // Vector area (area times unit normal).
        const Vec3 nv = cross(Vec3(v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]),
                              Vec3(v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2])) *
                        0.5;
        const double an[3] = {nv.x, nv.y, nv.z};
        // Second moment about p: int (x-p)(x-p)^T dA = area/12 (sum v v^T + s s^T).
        double sec[6];
        const int jk[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
        for (int q = 0; q < 6; ++q) {
            const int j = jk[q][0], k = jk[q][1];
            sec[q] =
                (v[0][j] * v[0][k] + v[1][j] * v[1][k] + v[2][j] * v[2][k] + s[j] * s[k]) / 12.0;
        }
        for (int a = 0; a < 3; ++a) {
            e.area[a] += an[a];
            for (int j = 0; j < 3; ++j)
                e.m[3 * a + j] += an[a] * s[j] / 3.0;
            for (int q = 0; q < 6; ++q)
                e.c[6 * a + q] += an[a] * sec[q];
        }
    }
    for (int a = 0; a < 3; ++a)
        node.centre[a] = p[a];
    e.traceM = e.m[0] + e.m[4] + e.m[8];
    // u_k = sum_i C_iik ; v_i = sum_j C_ijj (jk index: xx 0, xy 1, xz 2, yy 3, yz 4, zz 5).
    const int sym[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
    for (int k = 0; k < 3; ++k) {
        e.u[k] = e.c[6 * 0 + sym[0][k]] + e.c[6 * 1 + sym[1][k]] + e.c[6 * 2 + sym[2][k]];
        e.v[k] = e.c[6 * k + 0] + e.c[6 * k + 3] + e.c[6 * k + 5];
    }
    node.radius2 = beta_ * beta_ * r2;
}

double WindingNumberTree::evaluate(const Vec3& q) const {
    if (nodes_.empty())
        return 0.0;
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    double far = 0, exact = 0;
    while (top > 0) {
        const uint32_t index = stack[--top];
        const Node& n = nodes_[index];
        const double dx = n.centre[0] - q.x, dy = n.centre[1] - q.y, dz = n.centre[2] - q.z;
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > n.radius2) {
            // Taylor expansion of (x - q) / |x - q|^3 about the node centre, up to second order.
            const Expansion& e = expansions_[index];
            const double inv = 1.0 / std::sqrt(d2);
            const double inv2 = inv * inv, inv3 = inv2 * inv, inv5 = inv3 * inv2,
                         inv7 = inv5 * inv2;
            const double d[3] = {dx, dy, dz};
            const double t0 = (e.area[0] * dx + e.area[1] * dy + e.area[2] * dz) * inv3;
            double dMd = 0;
            for (int i = 0; i < 3; ++i)
                dMd += d[i] * (e.m[3 * i] * dx + e.m[3 * i + 1] * dy + e.m[3 * i + 2] * dz);
            const double t1 = e.traceM * inv3 - 3.0 * dMd * inv5;
            double cubic = 0;
            for (int i = 0; i < 3; ++i) {
                const double* c = e.c + 6 * i;
                const double quad = c[0] * dx * dx + c[3] * dy * dy + c[5] * dz * dz +
                                    2.0 * (c[1] * dx * dy + c[2] * dx * dz + c[4] * dy * dz);
                cubic += d[i] * quad;
            }
            const double ud = e.u[0] * dx + e.u[1] * dy + e.u[2] * dz;
            const double vd = e.v[0] * dx + e.v[1] * dy + e.v[2] * dz;
            const double t2 = 0.5 * (-3.0 * (2.0 * ud + vd) * inv5 + 15.0 * cubic * inv7);
            far += t0 + t1 + t2;
        } else if (n.right == 0) {
            for (uint32_t i = n.first; i < n.first + n.count; ++i)
                exact += solidAngleOver4Pi(ax_[i] - q.x, ay_[i] - q.y, az_[i] - q.z, bx_[i] - q.x,
                                           by_[i] - q.y, bz_[i] - q.z, cx_[i] - q.x, cy_[i] - q.y,
                                           cz_[i] - q.z);
        } else {
            stack[top++] = n.right;
            stack[top++] = index + 1;
        }
    }
    return exact + far * kInv4Pi;
}

} // namespace k10

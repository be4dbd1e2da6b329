#include "k10/preprocess/export/surface_mesh_io.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fmt/format.h>
#include <ostream>

#include "k10/util/atomic_file.hpp"

namespace k10 {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the binary writers assume a little-endian host");

template <class T> void put(std::string& buf, T v) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    buf.append(bytes, sizeof(T));
}

std::string oneLine(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    std::replace(s.begin(), s.end(), '\r', ' ');
    return s;
}

} // namespace

void writeMeshObj(const SurfaceMesh& m, const std::string& comment, const std::string& path) {
    writeFileAtomically(path, [&](std::ostream& out) {
        std::string buf = "# " + oneLine(comment) + "\n";
        buf.reserve(m.vertices.size() * 96 + m.triangles.size() * 48);
        for (const Vec3& v : m.vertices)
            fmt::format_to(std::back_inserter(buf), "v {:.9g} {:.9g} {:.9g}\n", v.x, v.y, v.z);
        for (const Vec3& n : m.normals)
            fmt::format_to(std::back_inserter(buf), "vn {:.6f} {:.6f} {:.6f}\n", n.x, n.y, n.z);
        for (const auto& t : m.triangles)
            fmt::format_to(std::back_inserter(buf), "f {0}//{0} {1}//{1} {2}//{2}\n", t[0] + 1,
                           t[1] + 1, t[2] + 1);
        out.write(buf.data(), std::streamsize(buf.size()));
    });
}

void writeMeshStl(const SurfaceMesh& m, const std::string& comment, const std::string& path) {
    writeFileAtomically(path, [&](std::ostream& out) {
        std::string buf(80, ' ');
        const std::string head = oneLine(comment).substr(0, 80);
        // An STL header must not start with "solid" (readers would take it for ascii).
        std::copy(head.begin(), head.end(), buf.begin());
        if (buf.compare(0, 5, "solid") == 0)
            buf[0] = 'S';
        buf.reserve(84 + m.triangles.size() * 50);
        put(buf, uint32_t(m.triangles.size()));
        for (const auto& t : m.triangles) {
            const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
            Vec3 n = cross(b - a, c - a);
            // A degenerate facet takes the mean of its vertices' analytic normals.
            n = length(n) > 0 ? normalize(n)
                              : normalize(m.normals[t[0]] + m.normals[t[1]] + m.normals[t[2]]);
            for (const Vec3& v : {n, a, b, c}) {
                put(buf, float(v.x));
                put(buf, float(v.y));
                put(buf, float(v.z));
            }
            put(buf, uint16_t(0));
        }
        out.write(buf.data(), std::streamsize(buf.size()));
    });
}

void writeMeshPly(const SurfaceMesh& m, const std::string& comment, const std::string& path) {
    writeFileAtomically(path, [&](std::ostream& out) {
        std::string buf =
            fmt::format("ply\nformat binary_little_endian 1.0\ncomment {}\nelement vertex {}\n"
                        "property float x\nproperty float y\nproperty float z\nproperty float nx\n"
                        "property float ny\nproperty float nz\nelement face {}\n"
                        "property list uchar int vertex_indices\nend_header\n",
                        oneLine(comment), m.vertices.size(), m.triangles.size());
        buf.reserve(buf.size() + m.vertices.size() * 24 + m.triangles.size() * 13);
        for (size_t i = 0; i < m.vertices.size(); ++i)
            for (const Vec3& v : {m.vertices[i], m.normals[i]}) {
                put(buf, float(v.x));
                put(buf, float(v.y));
                put(buf, float(v.z));
            }
        for (const auto& t : m.triangles) {
            put(buf, uint8_t(3));
            for (uint32_t v : t)
                put(buf, int32_t(v));
        }
        out.write(buf.data(), std::streamsize(buf.size()));
    });
}

} // namespace k10

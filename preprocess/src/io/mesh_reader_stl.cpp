// STL, binary (80-byte header, uint32 count, 50 bytes per triangle, little endian) and ascii
// ("solid", "facet normal", "outer loop", "vertex x y z" ..., "endloop", "endfacet", "endsolid").
// A file is binary when its size is exactly 84 + 50 n for the count n it declares, since binary
// files often start with "solid" too. STL repeats the corners of every triangle, so identical
// positions are welded: the voxelizer needs shared edges to tell open boundaries from closed ones.
#include <bit>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "mesh_reader_formats.hpp"

namespace k10::mesh_format {

namespace {

struct VertexKey {
    double x, y, z;
    bool operator==(const VertexKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VertexKeyHash {
    size_t operator()(const VertexKey& k) const {
        auto h = [](double d) {
            uint64_t b;
            d = d == 0.0 ? 0.0 : d; // -0 and +0 weld together
            std::memcpy(&b, &d, 8);
            return b * 0x9E3779B97F4A7C15ull;
        };
        return size_t(h(k.x) ^ (h(k.y) >> 1) ^ (h(k.z) << 1));
    }
};

class Welder {
  public:
    explicit Welder(TriangleMesh& mesh) : mesh_(mesh) {}
    uint32_t add(double x, double y, double z) {
        auto [it, inserted] = ids_.try_emplace(VertexKey{x, y, z}, uint32_t(mesh_.vertices.size()));
        if (inserted)
            mesh_.vertices.push_back({x, y, z});
        return it->second;
    }

  private:
    TriangleMesh& mesh_;
    std::unordered_map<VertexKey, uint32_t, VertexKeyHash> ids_;
};

float readFloatLE(const char* p) {
    uint32_t b;
    std::memcpy(&b, p, 4);
    if constexpr (std::endian::native == std::endian::big)
        b = __builtin_bswap32(b);
    float f;
    std::memcpy(&f, &b, 4);
    return f;
}

TriangleMesh readBinary(std::string_view data, uint32_t n) {
    TriangleMesh mesh;
    Welder weld(mesh);
    mesh.triangles.reserve(n);
    for (uint32_t t = 0; t < n; ++t) {
        const char* rec = data.data() + 84 + size_t(t) * 50 + 12; // skip the normal
        uint32_t idx[3];
        for (int c = 0; c < 3; ++c)
            idx[c] = weld.add(readFloatLE(rec + 12 * c), readFloatLE(rec + 12 * c + 4),
                              readFloatLE(rec + 12 * c + 8));
        mesh.triangles.push_back({idx[0], idx[1], idx[2]});
    }
    return mesh;
}

TriangleMesh readAscii(const std::string& path, std::string_view data) {
    TriangleMesh mesh;
    Welder weld(mesh);
    std::string_view rest = data, tok;
    nextToken(rest, tok); // "solid"
    std::vector<uint32_t> loop;
    bool inLoop = false, ended = false;
    size_t facets = 0;
    while (nextToken(rest, tok)) {
        if (tok == "outer") {
            loop.clear();
            inLoop = true;
        } else if (tok == "vertex") {
            if (!inLoop)
                throw InputError(path, "STL vertex outside a facet loop");
            double c[3];
            for (double& x : c)
                if (!nextToken(rest, tok) || !parseDouble(tok, x))
                    throw InputError(path, "STL facet " + std::to_string(facets) +
                                               ": vertex needs three numbers");
            loop.push_back(weld.add(c[0], c[1], c[2]));
        } else if (tok == "endloop") {
            if (loop.size() < 3)
                throw InputError(path, "STL facet " + std::to_string(facets) +
                                           " has fewer than 3 vertices");
            addPolygon(mesh, loop.data(), loop.size());
            inLoop = false;
            ++facets;
        } else if (tok == "endsolid") {
            ended = true;
            break;
        }
    }
    if (inLoop || !ended)
        throw InputError(path, "file ends inside the ascii STL (truncated, no endsolid)");
    return mesh;
}

} // namespace

TriangleMesh readStl(const std::string& path, std::string_view data) {
    if (data.size() >= 84) {
        uint32_t n;
        std::memcpy(&n, data.data() + 80, 4);
        if constexpr (std::endian::native == std::endian::big)
            n = __builtin_bswap32(n);
        if (data.size() == 84 + uint64_t(n) * 50)
            return readBinary(data, n);
    }
    std::string_view probe = data, tok;
    if (nextToken(probe, tok) && tok == "solid") {
        // "solid" followed by facets is ascii; otherwise a mis-sized binary file that happens to
        // begin with "solid" in its header.
        if (probe.find("facet") != std::string_view::npos ||
            probe.find("endsolid") != std::string_view::npos)
            return readAscii(path, data);
    }
    if (data.size() < 84)
        throw InputError(path, "file too short for a binary STL (truncated)");
    uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if constexpr (std::endian::native == std::endian::big)
        n = __builtin_bswap32(n);
    throw InputError(path, "binary STL declares " + std::to_string(n) + " triangles, needing " +
                               std::to_string(84 + uint64_t(n) * 50) + " bytes, but the file has " +
                               std::to_string(data.size()) + " (truncated or corrupt)");
}

} // namespace k10::mesh_format

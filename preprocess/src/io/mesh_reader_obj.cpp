// Wavefront OBJ: "v x y z [w]" and "f" with "i", "i/t", "i//n" or "i/t/n" corners; negative
// indices count back from the latest vertex. Everything else (vt, vn, groups, materials) is
// skipped.
#include <vector>

#include "mesh_reader_formats.hpp"

namespace k10::mesh_format {

TriangleMesh readObj(const std::string& path, std::string_view data) {
    TriangleMesh mesh;
    std::string_view rest = data, line, tok;
    std::vector<uint32_t> poly;
    size_t lineNo = 0;
    auto where = [&] { return "line " + std::to_string(lineNo) + ": "; };
    while (nextLine(rest, line)) {
        ++lineNo;
        line = stripComment(line);
        if (!nextToken(line, tok))
            continue;
        if (tok == "v") {
            double c[3];
            for (double& x : c)
                if (!nextToken(line, tok) || !parseDouble(tok, x))
                    throw InputError(path, where() + "vertex needs three numbers");
            mesh.vertices.push_back({c[0], c[1], c[2]});
        } else if (tok == "f") {
            poly.clear();
            const int64_t nv = int64_t(mesh.vertices.size());
            while (nextToken(line, tok)) {
                int64_t v = 0;
                if (!parseInt(tok.substr(0, tok.find('/')), v) || v == 0)
                    throw InputError(path, where() + "bad face corner " + quoted(tok));
                const int64_t index = v > 0 ? v - 1 : nv + v;
                if (index < 0 || index >= nv)
                    throw InputError(path, where() + "face refers to vertex " + std::to_string(v) +
                                               " but only " + std::to_string(nv) +
                                               " vertices are defined");
                poly.push_back(uint32_t(index));
            }
            if (poly.size() < 3)
                throw InputError(path, where() + "face has fewer than 3 vertices");
            addPolygon(mesh, poly.data(), poly.size());
        }
    }
    return mesh;
}

} // namespace k10::mesh_format

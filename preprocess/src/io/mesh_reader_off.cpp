// OFF: "[ST][C][N]OFF", then "V F E", V vertex lines (x y z, then per-variant extras such as
// normals, colours or texture coordinates, which are ignored), F face lines "n i0 .. in-1
// [colour]". '#' starts a comment. Parsed line by line because colour counts vary per line.
#include <vector>

#include "mesh_reader_formats.hpp"

namespace k10::mesh_format {

namespace {

// Next line with content once comments are removed; false at the end of the file.
bool nextContentLine(std::string_view& rest, std::string_view& line) {
    std::string_view raw;
    while (nextLine(rest, raw)) {
        line = stripComment(raw);
        std::string_view probe = line, tok;
        if (nextToken(probe, tok))
            return true;
    }
    return false;
}

} // namespace

TriangleMesh readOff(const std::string& path, std::string_view data) {
    std::string_view rest = data, line, tok;
    if (!nextContentLine(rest, line) || !nextToken(line, tok))
        throw InputError(path, "no OFF header");
    // The keyword is OFF with optional ST / C / N prefixes; 4OFF and nOFF are other dimensions.
    if (tok.size() < 3 || tok.substr(tok.size() - 3) != "OFF")
        throw InputError(path, "not an OFF file (header " + quoted(tok) + ")");
    const std::string_view prefix = tok.substr(0, tok.size() - 3);
    if (prefix.find_first_of("4n") != std::string_view::npos)
        throw InputError(path, "unsupported OFF variant " + quoted(tok) + " (only 3-D is read)");
    if (prefix.find_first_not_of("STCN") != std::string_view::npos)
        throw InputError(path, "not an OFF file (header " + quoted(tok) + ")");

    // The counts may follow the keyword on the same line.
    std::string_view counts = line;
    {
        std::string_view probe = counts, t;
        if (nextToken(probe, t)) {
            if (t == "BINARY")
                throw InputError(path, "binary OFF is not supported");
        } else if (!nextContentLine(rest, counts)) {
            throw InputError(path, "file ends before the vertex and face counts");
        }
    }
    int64_t nv = -1, nf = -1;
    std::string_view t1, t2;
    if (!nextToken(counts, t1) || !nextToken(counts, t2) || !parseInt(t1, nv) ||
        !parseInt(t2, nf) || nv < 0 || nf < 0)
        throw InputError(path, "bad vertex and face counts");
    // Every vertex line needs at least 6 bytes: a huge count on a small file is corrupt.
    if (nv > int64_t(data.size() / 6) + 1 || nf > int64_t(data.size() / 6) + 1)
        throw InputError(path, "vertex or face count larger than the file can hold");

    TriangleMesh mesh;
    mesh.vertices.reserve(size_t(nv));
    mesh.triangles.reserve(size_t(nf));
    for (int64_t i = 0; i < nv; ++i) {
        if (!nextContentLine(rest, line))
            throw InputError(path, "file ends after " + std::to_string(i) + " of " +
                                       std::to_string(nv) + " vertices (truncated)");
        double c[3];
        for (double& x : c) {
            if (!nextToken(line, tok) || !parseDouble(tok, x))
                throw InputError(path, "vertex " + std::to_string(i) +
                                           (rest.empty() ? ": file ends inside it (truncated)"
                                                         : " does not start with three numbers"));
        }
        mesh.vertices.push_back({c[0], c[1], c[2]});
    }
    std::vector<uint32_t> poly;
    for (int64_t f = 0; f < nf; ++f) {
        if (!nextContentLine(rest, line))
            throw InputError(path, "file ends after " + std::to_string(f) + " of " +
                                       std::to_string(nf) + " faces (truncated)");
        int64_t n = 0;
        if (!nextToken(line, tok) || !parseInt(tok, n) || n < 0)
            throw InputError(path, "face " + std::to_string(f) + " has a bad vertex count");
        if (n < 3)
            throw InputError(path, "face " + std::to_string(f) + " has " + std::to_string(n) +
                                       " vertices (at least 3 needed)");
        poly.clear();
        for (int64_t k = 0; k < n; ++k) {
            int64_t v = 0;
            if (!nextToken(line, tok) || !parseInt(tok, v))
                throw InputError(
                    path, "face " + std::to_string(f) +
                              (rest.empty()
                                   ? ": file ends inside it (truncated)"
                                   : " lists fewer than " + std::to_string(n) + " vertex indices"));
            if (v < 0 || v >= nv)
                throw InputError(path, "face " + std::to_string(f) + " refers to vertex " +
                                           std::to_string(v) + " but the mesh has " +
                                           std::to_string(nv) + " vertices");
            poly.push_back(uint32_t(v));
        }
        addPolygon(mesh, poly.data(), poly.size());
    }
    return mesh;
}

} // namespace k10::mesh_format
